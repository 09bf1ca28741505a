"""gridrl.evaluate gives `gridrl evaluate --json`'s dict; Python policies run through it."""

import json
import subprocess

import numpy as np
import pytest

import gridrl
from conftest import shared_path


def cli_evaluate(cli, *args):
    out = subprocess.run([cli, "evaluate", "--json", *args], check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def assert_same_figures(expected, got):
    expected, got = dict(expected), dict(got)
    expected.pop("wall_s"), got.pop("wall_s")  # the only field that is a measurement
    assert got == expected


@pytest.mark.parametrize("controller", gridrl.baseline_names())
def test_baselines_match_cli(gridrl_cli, controller):
    expected = cli_evaluate(gridrl_cli, "--controller", controller, "--episodes", "3",
                            "--seed", "2")
    assert_same_figures(expected, gridrl.evaluate({}, controller, episodes=3, seed=2))


def test_the_oracle_matches_cli(gridrl_cli):
    args = dict(pv_scale=4, delta=0.02, agents=12, episode_steps=20)
    expected = cli_evaluate(gridrl_cli, "--controller", "oracle", "--episodes", "2",
                            "--pv-scale", "4", "--delta", "0.02", "--agents", "12",
                            "--episode-steps", "20")
    got = gridrl.evaluate(args, "oracle", episodes=2)
    # Its cost is a measurement too; the rest, its figures and its search, must agree.
    assert got.pop("oracle")["lp_steps_per_episode"] == expected.pop("oracle")["lp_steps_per_episode"]
    assert_same_figures(expected, got)


def test_settings_and_priority_match_cli(gridrl_cli):
    expected = cli_evaluate(gridrl_cli, "--controller", "voltvar-voltwatt", "--episodes", "2",
                            "--delta", "0.02", "--pv-scale", "4", "--mu", "0.3", "--scenario",
                            "solar", "--priority", "active", "--agents", "16", "--hours", "test",
                            "--episode-steps", "30")
    got = gridrl.evaluate(dict(delta=0.02, pv_scale=4, mu=0.3, scenario="solar", agents=16,
                               hours="test", episode_steps=30),
                          "voltvar-voltwatt", episodes=2, priority="active")
    assert_same_figures(expected, got)


def test_iowa240_matches_cli(gridrl_cli):
    model = shared_path("data/iowa240/opendss/Master.dss")
    loads = shared_path("data/iowa240/loads/csv/load_index.csv")
    expected = cli_evaluate(gridrl_cli, "--model", model, "--loads", loads, "--controller",
                            "voltvar-integral", "--episodes", "2")
    got = gridrl.evaluate(dict(model=model, loads=loads), "voltvar-integral", episodes=2)
    assert_same_figures(expected, got)


def test_zero_action_policy_is_mppt():
    """Zero increments keep P at p_env and Q at 0: exactly the MPPT baseline's figures."""
    class Hold:
        name = "hold"
        resets = 0

        def reset(self):
            Hold.resets += 1

        def act(self, obs):
            assert obs.shape[0] == 1 and obs.shape[2] == 2
            return np.zeros_like(obs)

    mppt = gridrl.evaluate({}, "none", episodes=3, seed=4)
    hold = gridrl.evaluate({}, Hold(), episodes=3, seed=4)
    assert hold.pop("controller") == "hold" and Hold.resets == 3
    mppt.pop("controller")
    assert_same_figures(mppt, hold)


def test_a_policy_that_absorbs_reactive_power_lowers_voltages():
    absorb = gridrl.evaluate({}, lambda obs: np.stack([np.zeros(obs.shape[:2]),
                                                       -np.ones(obs.shape[:2])], axis=-1),
                             episodes=2)
    mppt = gridrl.evaluate({}, "none", episodes=2)
    assert absorb["mean_q_over_s"] < 0 and absorb["v_max_pu"] < mppt["v_max_pu"]


def test_bad_controllers_raise():
    with pytest.raises(gridrl.Error, match="unknown controller 'voltvarr'"):
        gridrl.evaluate({}, "voltvarr", episodes=1)
    with pytest.raises(TypeError, match="act"):
        gridrl.evaluate({}, 42, episodes=1)
    with pytest.raises(ValueError, match="shape"):
        gridrl.evaluate({}, lambda obs: np.zeros(3), episodes=1)
    with pytest.raises(ValueError, match=r"the controller's actions hold a non-finite value: "
                       r"agent 0 \(load '[^']+'\), action component P is NaN"):
        gridrl.evaluate({}, lambda obs: np.full(obs.shape, np.nan), episodes=1)

    def broken(obs):
        raise KeyError("from the policy")

    with pytest.raises(KeyError, match="from the policy"):
        gridrl.evaluate({}, broken, episodes=1)
    with pytest.raises(ValueError, match="episodes"):
        gridrl.evaluate({}, "none", episodes=0)


def run_baseline_episodes(env, baseline, episodes, seed):
    """evaluate()'s loop on a one-env VectorEnv: episode e starts with reset(seed + e)."""
    totals, violations = [], []
    for e in range(episodes):
        env.reset(seed=seed + e)
        total, done = 0.0, False
        while not done:
            _, reward, terminated, truncated, info = env.step_setpoints(*baseline.act(env))
            total += reward[0]
            violations.append(info["violation"][0])
            done = terminated[0] or truncated[0]
        totals.append(total)
    return np.mean(totals), np.mean(violations)


@pytest.mark.parametrize("name", ["voltvar", "voltvar-integral", "voltvar-voltwatt"])
def test_baseline_objects_on_the_vector_env_give_evaluates_figures(name):
    settings = dict(pv_scale=4, delta=0.02, episode_steps=20)
    env = gridrl.VectorEnv(num_envs=1, **settings)
    reward, violations = run_baseline_episodes(env, gridrl.Baseline(name), 3, seed=5)
    d = gridrl.evaluate(settings, name, episodes=3, seed=5)
    assert reward == pytest.approx(d["mean_episode_reward"], rel=1e-12, abs=1e-12)
    assert violations == pytest.approx(d["violation_fraction"], rel=1e-12, abs=1e-12)


def test_baseline_setpoints_batched_and_checked():
    env = gridrl.VectorEnv(num_envs=3, pv_scale=4, delta=0.02)
    env.reset(seed=1)
    p, q = gridrl.Baseline("voltvar-integral", priority="active").act(env)
    assert p.shape == q.shape == (3, env.n_agents)
    _, _, _, _, info = env.step_setpoints(p, q)
    assert np.all(info["q_kvar"] <= 0) and np.any(info["q_kvar"] < 0)  # absorbing: V is high
    with pytest.raises(ValueError, match="p_kw must have shape"):
        env.step_setpoints(p[:2], q)
    with pytest.raises(ValueError, match="unknown baseline"):
        gridrl.Baseline("volt-var")
    with pytest.raises(ValueError, match="priority"):
        gridrl.Baseline("voltvar", priority="both")


def test_compare_gives_the_clis_gaps(gridrl_cli):
    """gridrl.compare: every controller on the same episodes, with `gridrl compare --json`'s
    optimality gap and energy share; MPPT and the oracle run for the figures when not listed."""
    args = dict(pv_scale=4, delta=0.02, agents=8, episode_steps=20)
    out = subprocess.run([gridrl_cli, "compare", "--json", "--controllers",
                          "none,voltvar-integral,oracle", "--episodes", "2", "--pv-scale", "4",
                          "--delta", "0.02", "--agents", "8", "--episode-steps", "20"],
                         check=True, capture_output=True, text=True).stdout
    expected = json.loads(out.strip().splitlines()[-1])["controllers"]
    got = gridrl.compare(args, ["none", "voltvar-integral", "oracle"], episodes=2)
    assert [r["controller"] for r in got] == ["none", "voltvar-integral", "oracle"]
    for e, g in zip(expected, got):
        assert g["optimality_gap"] == e["optimality_gap"], e["controller"]
        assert g["energy_vs_oracle"] == e["energy_vs_oracle"]
        assert g["mean_episode_reward"] == e["mean_episode_reward"]
    assert got[0]["optimality_gap"] == 1.0 and got[2]["optimality_gap"] == 0.0
    alone = gridrl.compare(args, ["voltvar-integral"], episodes=2)
    assert len(alone) == 1 and alone[0]["optimality_gap"] == got[1]["optimality_gap"]
    assert gridrl._core.optimality_gap(1.0, 2.0, 2.0) is None  # MPPT already optimal
