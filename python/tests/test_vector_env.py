"""gridrl.VectorEnv: the library's vector env in Gymnasium 1.x's vector conventions."""

import json

import numpy as np
import pytest

import gridrl
from conftest import shared_path

SMALL = dict(episode_steps=5)  # short episodes, so that a few steps cross several resets


def random_actions(rng, steps, num_envs, n):
    # Beyond [-1, 1] on purpose: the environment clips, and must clip the same on both paths.
    return rng.uniform(-1.3, 1.3, size=(steps, num_envs, n, 2))


def python_rollout(env, actions, seed):
    obs0, _ = env.reset(seed=seed)
    steps = [env.step(a) for a in actions]
    return obs0, steps


def check_against_single_envs(env, actions, seed, **settings):
    """Each env k of the vector env against a vector env of one environment seeded seed + k,
    fed env k's actions: the same trajectory bit for bit, every autoreset step included (reward
    0, both flags false, the new episode's first observation, the step's action ignored)."""
    obs0, steps = python_rollout(env, actions, seed)
    n = env.n_agents
    resets = 0
    for k in range(env.num_envs):
        single = gridrl.VectorEnv(num_envs=1, seed=seed + k, **settings)
        first, alone = python_rollout(single, actions[:, k:k + 1], seed + k)
        assert np.array_equal(first[0], obs0[k])
        for t, ((o, r, term, trunc, info), (o1, r1, term1, trunc1, info1)) in enumerate(
                zip(steps, alone)):
            assert np.array_equal(o[k], o1[0]), f"env {k} step {t}"
            assert r[k] == r1[0] and term[k] == term1[0] and trunc[k] == trunc1[0]
            assert np.array_equal(info["v_pu"][k], info1["v_pu"][0])
            if not info["_agent_rewards"][k]:  # an autoreset step
                resets += 1
                assert r[k] == 0 and not term[k] and not trunc[k]
                assert t > 0 and (steps[t - 1][2][k] or steps[t - 1][3][k])
        assert o.shape[1:] == (n, 2)
    assert resets > 0, "the steps should cross an episode's end"


def test_each_env_is_the_env_of_its_seed_bit_for_bit():
    env = gridrl.VectorEnv(num_envs=3, seed=11, **SMALL)
    actions = random_actions(np.random.default_rng(5), 20, 3, env.n_agents)
    check_against_single_envs(env, actions, 11, **SMALL)


def test_each_env_is_the_env_of_its_seed_q_only_solar():
    settings = dict(q_only=True, scenario="solar", pv_scale=4, delta=0.02, mu=0.3, **SMALL)
    env = gridrl.VectorEnv(num_envs=2, seed=2, **settings)
    actions = random_actions(np.random.default_rng(6), 13, 2, env.n_agents)
    check_against_single_envs(env, actions, 2, **settings)


def test_threads_do_not_change_results():
    actions = random_actions(np.random.default_rng(7), 12, 4, 150)
    a = python_rollout(gridrl.VectorEnv(num_envs=4, threads=1, **SMALL), actions, 3)
    b = python_rollout(gridrl.VectorEnv(num_envs=4, threads=2, **SMALL), actions, 3)
    assert np.array_equal(a[0], b[0])
    for sa, sb in zip(a[1], b[1]):
        for xa, xb in zip(sa[:4], sb[:4]):
            assert np.array_equal(xa, xb)
        assert np.array_equal(sa[4]["v_pu"], sb[4]["v_pu"])


def test_float32_actions_are_accepted():
    actions = random_actions(np.random.default_rng(8), 3, 1, 150).astype(np.float32)
    a = python_rollout(gridrl.VectorEnv(), actions, 1)
    b = python_rollout(gridrl.VectorEnv(), actions.astype(np.float64), 1)
    for sa, sb in zip(a[1], b[1]):
        assert np.array_equal(sa[0], sb[0]) and np.array_equal(sa[1], sb[1])


def check_vector_env(env, steps=12):
    """In the spirit of gymnasium's check_env, for the vector API and next-step autoreset."""
    E, n = env.num_envs, env.n_agents
    so, sa = env.single_observation_space, env.single_action_space
    assert so.shape == (n, 2) and sa.shape == (n, 2)
    assert so.dtype == np.float64 and sa.dtype == np.float64
    assert np.all(sa.low == -1) and np.all(sa.high == 1)
    assert env.observation_space.shape == (E, n, 2) and env.action_space.shape == (E, n, 2)
    assert str(env.metadata["autoreset_mode"]).lower().replace("_", "").endswith("nextstep")
    obs, info = env.reset(seed=0)
    assert isinstance(info, dict)
    assert obs.shape == (E, n, 2) and obs.dtype == np.float64
    assert all(so.contains(o) for o in obs)
    ended = np.zeros(E, dtype=bool)
    sa.seed(0)  # the same actions on every run
    for _ in range(steps):
        action = np.stack([sa.sample() for _ in range(E)])
        obs, reward, terminated, truncated, info = env.step(action)
        assert obs.shape == (E, n, 2) and obs.dtype == np.float64 and np.all(np.isfinite(obs))
        assert reward.shape == (E,) and reward.dtype == np.float64
        assert terminated.shape == (E,) and terminated.dtype == np.bool_
        assert truncated.shape == (E,) and truncated.dtype == np.bool_
        for key in ("agent_rewards", "v_pu", "p_kw", "q_kvar", "p_env_kw", "violation"):
            assert info[key].shape == (E, n), key
            assert info["_" + key].shape == (E,) and info["_" + key].dtype == np.bool_
        assert np.array_equal(info["_agent_rewards"], ~ended)  # reset steps carry no reward
        assert np.all(reward[ended] == 0)
        assert not np.any(terminated[ended] | truncated[ended])
        stepped = ~ended
        assert np.allclose(info["agent_rewards"][stepped].mean(axis=1), reward[stepped],
                           rtol=0, atol=1e-12)
        ended = terminated | truncated


def test_conventions():
    check_vector_env(gridrl.VectorEnv(num_envs=3, seed=4, **SMALL))


def test_reward_mean_and_violation_flags():
    env = gridrl.VectorEnv(num_envs=2, delta=0.001)
    env.reset(seed=1)
    _, reward, _, _, info = env.step(np.zeros((2, env.n_agents, 2)))
    expected = np.abs(1 - info["v_pu"]) > 0.001
    assert np.array_equal(info["violation"], expected) and expected.any()
    assert np.all(info["p_kw"] <= info["p_env_kw"] + 1e-9)
    assert info["hour"].dtype == np.int64 and not info["powerflow_failed"].any()


def test_reset_seeds():
    env = gridrl.VectorEnv(num_envs=2, seed=9)
    first, _ = env.reset()  # the constructor's seed
    again, _ = env.reset(seed=9)
    assert np.array_equal(first, again)
    other, _ = env.reset()  # continues each env's stream: another hour, another p_env
    assert not np.array_equal(other, again)
    # env k is seeded seed + k: env 1 of seed 9 is env 0 of seed 10.
    single = gridrl.VectorEnv(num_envs=1)
    o, _ = single.reset(seed=10)
    assert np.array_equal(o[0], again[1])


def test_bad_actions_raise():
    env = gridrl.VectorEnv(num_envs=2)
    n = env.n_agents
    with pytest.raises(gridrl.Error, match="reset"):
        env.step(np.zeros((2, n, 2)))
    env.reset(seed=1)
    with pytest.raises(ValueError, match=r"shape \(2, %d, 2\), got shape \(2, %d\)" % (n, 2 * n)):
        env.step(np.zeros((2, 2 * n)))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros((1, n, 2)))
    with pytest.raises(TypeError, match="floating dtype"):
        env.step(np.zeros((2, n, 2), dtype=np.int32))
    with pytest.raises(TypeError):
        env.step("not an array")
    a = np.zeros((2, n, 2))
    a[1, 3, 0] = np.nan
    where = r"environment 1, agent 3 \(load '[^']+'\), action component P is "
    with pytest.raises(ValueError, match="non-finite value: " + where + "NaN"):
        env.step(a)
    a[1, 3, 0] = np.inf
    with pytest.raises(ValueError, match=where + "inf"):
        env.step(a)
    env.step(np.zeros((2, n, 2)))  # still usable after the refusals


def test_bad_settings_raise(tmp_path):
    with pytest.raises(gridrl.Error, match="i.csv: load index not found"):
        gridrl.VectorEnv(model=str(tmp_path / "missing.dss"), loads=str(tmp_path / "i.csv"))
    # A model alone is fine (its load data are synthesized); a missing one is named.
    with pytest.raises(gridrl.Error, match="x.dss"):
        gridrl.VectorEnv(model=str(tmp_path / "x.dss"))
    with pytest.raises(gridrl.Error, match="load-profiles needs --model"):
        gridrl.VectorEnv(load_profiles="builtin")
    with pytest.raises(gridrl.Error, match="load-profiles nowhere:x: unknown source"):
        gridrl.VectorEnv(model=str(tmp_path / "x.dss"), load_profiles="nowhere:x")
    with pytest.raises(gridrl.Error, match="no_such_load"):
        gridrl.VectorEnv(agents="no_such_load")
    with pytest.raises(gridrl.Error, match="scenario"):
        gridrl.VectorEnv(scenario="cloudy")
    with pytest.raises(gridrl.Error):
        gridrl.VectorEnv(delta=-1)
    with pytest.raises(ValueError, match="num_envs"):
        gridrl.VectorEnv(num_envs=0)
    with pytest.raises(TypeError, match="unknown environment setting.*did you mean 'pv_scale'"):
        gridrl.VectorEnv(pv_sacle=3)
    with pytest.raises(gridrl.Error, match="inverter-ratio"):
        gridrl.VectorEnv(inverter_ratio=0.9)


def test_inverter_ratio_sizes_s_from_the_rated_power():
    default = gridrl.VectorEnv(**SMALL)
    sized = gridrl.VectorEnv(inverter_ratio=1.05, **SMALL)
    assert json.loads(sized._env.settings_json)["inverter_ratio"] == 1.05
    assert np.allclose(sized.p_rated_kw, default.p_rated_kw, rtol=1e-15)
    assert np.array_equal(sized.s_kva, 1.05 * sized.p_rated_kw)
    assert np.allclose(default.s_kva, default.p_rated_kw / 0.9, rtol=1e-15)


def test_iowa240_all_agents():
    model = shared_path("data/iowa240/opendss/Master.dss")
    loads = shared_path("data/iowa240/loads/csv/load_index.csv")
    settings = dict(model=model, loads=loads, episode_steps=3)
    env = gridrl.VectorEnv(num_envs=2, seed=1, **settings)
    assert env.n_agents == 193 and len(env.agent_names) == 193
    check_vector_env(env, steps=5)
    actions = random_actions(np.random.default_rng(1), 6, 2, env.n_agents)
    check_against_single_envs(env, actions, 1, **settings)


def test_missing_model_file_raises(tmp_path):
    loads = shared_path("data/iowa240/loads/csv/load_index.csv")
    with pytest.raises(gridrl.Error, match="missing.dss"):
        gridrl.VectorEnv(model=str(tmp_path / "missing.dss"), loads=loads)


def test_settings_and_defaults_are_the_librarys():
    """gridrl.SETTINGS is the library's one declaration (problem/problem.h): its defaults are
    what a VectorEnv built without settings reports, key for key."""
    built = json.loads(gridrl.VectorEnv()._env.settings_json)
    for key, value in built.items():
        assert gridrl.SETTINGS[key] == value, key
    assert set(gridrl.SETTINGS) - set(built) <= {"load_profiles", "profile_seed"}
    s = gridrl.env.problem_settings(agents=16, episode_steps=5.0, q_only=1)
    assert s["agents"] == "16" and s["episode_steps"] == 5 and s["q_only"] is True
