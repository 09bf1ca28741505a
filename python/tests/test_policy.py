"""gridrl.Policy: a policy `gridrl train` wrote, as a Python controller giving `gridrl evaluate
--controller policy:DIR --json`'s dict."""

import importlib.util
import json
import subprocess

import numpy as np
import pytest

import gridrl
from test_evaluate import assert_same_figures, cli_evaluate

HAVE_POLICY = importlib.util.find_spec("gridrl._policy") is not None
needs_torch = pytest.mark.skipif(not HAVE_POLICY,
                                 reason="gridrl._policy is built only with GRIDRL_WITH_TORCH=ON")


@pytest.fixture(scope="module")
def policy_dir(gridrl_cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("policy") / "run"
    subprocess.run([gridrl_cli, "train", "--iterations", "1", "--agents", "6",
                    "--steps-per-update", "64", "--num-envs", "1", "--minibatch-size", "16",
                    "--epochs", "1", "--episode-steps", "8", "--out", str(out)],
                   check=True, capture_output=True, text=True)
    return str(out)


@needs_torch
def test_policy_evaluates_as_the_cli(gridrl_cli, policy_dir):
    expected = cli_evaluate(gridrl_cli, "--controller", f"policy:{policy_dir}", "--episodes",
                            "3", "--seed", "2")
    got = gridrl.evaluate({}, gridrl.Policy(policy_dir), episodes=3, seed=2)
    assert got["controller"] == f"policy:{policy_dir}" and got["agents"] == 6
    assert_same_figures(expected, got)


@needs_torch
def test_policy_with_overridden_settings_evaluates_as_the_cli(gridrl_cli, policy_dir):
    expected = cli_evaluate(gridrl_cli, "--controller", f"policy:{policy_dir}", "--episodes",
                            "2", "--pv-scale", "4", "--episode-steps", "12", "--hours", "test")
    got = gridrl.evaluate(dict(pv_scale=4, episode_steps=12, hours="test"),
                          gridrl.Policy(policy_dir), episodes=2)
    assert_same_figures(expected, got)


@needs_torch
def test_policy_acts_on_batches_as_one_env_at_a_time(policy_dir):
    policy = gridrl.Policy(policy_dir)
    saved = json.load(open(f"{policy_dir}/policy.json"))["problem"]
    assert policy.problem == saved and policy.n_agents == 6
    env = gridrl.VectorEnv(num_envs=3, **policy.problem)
    assert env.agent_names == policy.load_names
    obs, _ = env.reset(seed=1)
    for _ in range(3):
        actions = policy.act(obs)
        assert actions.shape == obs.shape and actions.dtype == np.float64
        for e in range(env.num_envs):
            np.testing.assert_array_equal(actions[e:e + 1], policy.act(obs[e:e + 1]))
        np.testing.assert_array_equal(policy.act(obs.astype(np.float32)),
                                      policy.act(obs.astype(np.float32).astype(np.float64)))
        obs, *_ = env.step(actions)


@needs_torch
def test_policy_bad_input_raises(policy_dir, tmp_path):
    policy = gridrl.Policy(policy_dir)
    with pytest.raises(ValueError, match=r"shape \(num_envs, 6, 2\).*not \(1, 5, 2\)"):
        policy.act(np.zeros((1, 5, 2)))
    with pytest.raises(TypeError, match="float"):
        policy.act(np.zeros((1, 6, 2), dtype=np.int64))
    with pytest.raises(TypeError, match="NumPy array"):
        policy.act([[0.0, 0.0]] * 6)
    with pytest.raises(ValueError, match="non-finite"):
        policy.act(np.full((1, 6, 2), np.nan))
    with pytest.raises(gridrl.Error, match="policy.json"):
        gridrl.Policy(str(tmp_path))
    with pytest.raises(ValueError, match="shape"):  # a policy for 6 agents on the full feeder
        gridrl.evaluate({"agents": "all"}, policy, episodes=1)


@pytest.mark.skipif(HAVE_POLICY, reason="this gridrl has gridrl._policy")
def test_without_torch_policy_says_why(tmp_path):
    with pytest.raises(ImportError, match="GRIDRL_WITH_TORCH=ON"):
        gridrl.Policy(str(tmp_path))
