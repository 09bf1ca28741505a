"""The peers' own checkers on gridrl's environments: Gymnasium's check_env on gridrl.Env (also
made through gymnasium.make), PettingZoo's parallel_api_test on gridrl.parallel_env, and
reset options accepted as those APIs pass them. The checkers skip, saying why, where gymnasium
or pettingzoo is not installed (scripts/setup installs them)."""

import warnings

import numpy as np
import pytest

import gridrl

SMALL = dict(agents=6, episode_steps=5)


def test_env_passes_gymnasiums_check_env():
    gym = pytest.importorskip("gymnasium", reason="gymnasium is not installed (scripts/setup)")
    from gymnasium.utils.env_checker import check_env
    env = gridrl.Env(**SMALL)
    assert isinstance(env, gym.Env)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any warning but the two below fails the test
        warnings.filterwarnings("ignore", message=".*infinity.*")  # s_V is unbounded
        warnings.filterwarnings("ignore", message=".*not having a spec.*")
        check_env(env)


def test_gymnasium_make_builds_a_checked_env():
    gym = pytest.importorskip("gymnasium", reason="gymnasium is not installed (scripts/setup)")
    from gymnasium.utils.env_checker import check_env
    env = gym.make(gridrl.ENV_ID, **SMALL)
    assert env.unwrapped.n_agents == 6
    check_env(env.unwrapped)
    obs, _ = env.reset(seed=4)
    assert obs.shape == (6, 2)
    env.action_space.seed(4)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert isinstance(reward, float) and info["v_pu"].shape == (6,)


def test_parallel_env_passes_pettingzoos_parallel_api_test():
    pytest.importorskip("pettingzoo", reason="pettingzoo is not installed (scripts/setup)")
    from pettingzoo.test import parallel_api_test
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the test passes options={"options": 1}: warned about
        parallel_api_test(gridrl.parallel_env(**SMALL), num_cycles=12)


def test_reset_options_are_warned_about_never_an_error():
    vec = gridrl.VectorEnv(**SMALL)
    with pytest.warns(UserWarning, match="no reset options; ignoring"):
        obs, _ = vec.reset(seed=1, options={"hour": 3})
    quiet = gridrl.VectorEnv(**SMALL)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        same, _ = quiet.reset(seed=1, options={})
    assert np.array_equal(obs, same)
    env = gridrl.Env(**SMALL)
    with pytest.warns(UserWarning):
        env.reset(options={"x": 1})


def test_env_is_the_vector_env_of_one_environment():
    """gridrl.Env steps exactly as VectorEnv(num_envs=1); after an episode's end it asks for a
    reset instead of resetting by itself, and the next reset continues the stream as the vector
    env's autoreset does."""
    env = gridrl.Env(seed=7, **SMALL)
    vec = gridrl.VectorEnv(num_envs=1, seed=7, **SMALL)
    obs, info = env.reset()
    vobs, vinfo = vec.reset()
    assert np.array_equal(obs, vobs[0]) and info["hour"] == vinfo["hour"][0]
    rng = np.random.default_rng(2)
    for episode in range(2):
        for t in range(SMALL["episode_steps"]):
            a = rng.uniform(-1, 1, size=(6, 2))
            obs, r, term, trunc, info = env.step(a)
            vobs, vr, vterm, vtrunc, vinfo = vec.step(a[None])
            assert np.array_equal(obs, vobs[0]) and r == vr[0]
            assert (term, trunc) == (bool(vterm[0]), bool(vtrunc[0]))
            assert np.array_equal(info["agent_rewards"], vinfo["agent_rewards"][0])
        assert trunc
        with pytest.raises(RuntimeError, match="reset"):
            env.step(a)
        obs, _ = env.reset()
        vobs, _, _, _, _ = vec.step(np.zeros((1, 6, 2)))  # the vector env's autoreset step
        assert np.array_equal(obs, vobs[0])


def test_env_rejects_a_misshapen_action():
    env = gridrl.Env(**SMALL)
    env.reset(seed=1)
    with pytest.raises(ValueError, match=r"shape \(6, 2\)"):
        env.step(np.zeros(12))
