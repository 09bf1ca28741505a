"""gridrl.parallel_env: PettingZoo's parallel API over one environment; its dicts round-trip."""

import re

import numpy as np
import pytest

import gridrl


def test_dicts_round_trip_against_the_vector_env():
    pz = gridrl.parallel_env(seed=3, episode_steps=4)
    vec = gridrl.VectorEnv(num_envs=1, seed=3, episode_steps=4)
    names = pz.possible_agents
    assert names == vec.agent_names and len(set(names)) == len(names)
    obs, infos = pz.reset(seed=3)
    vobs, vinfo = vec.reset(seed=3)
    assert list(obs) == names == pz.agents and list(infos) == names
    assert np.array_equal(np.stack([obs[a] for a in names]), vobs[0])
    rng = np.random.default_rng(0)
    for t in range(4):
        a = rng.uniform(-1, 1, size=(len(names), 2))
        obs, rewards, terms, truncs, infos = pz.step({n: a[i] for i, n in enumerate(names)})
        vobs, vrew, vterm, vtrunc, vinfo = vec.step(a[None])
        assert np.array_equal(np.stack([obs[n] for n in names]), vobs[0])
        assert np.array_equal(np.array([rewards[n] for n in names]), vinfo["agent_rewards"][0])
        assert np.array_equal(np.array([infos[n]["v_pu"] for n in names]), vinfo["v_pu"][0])
        assert infos[names[0]]["global_reward"] == vrew[0]
        assert all(truncs[n] == bool(vtrunc[0]) for n in names)
        assert not any(terms.values())
    assert pz.agents == []  # the episode ended at its 4th step
    with pytest.raises(RuntimeError, match="reset"):
        pz.step({n: np.zeros(2) for n in names})
    obs, _ = pz.reset()
    assert pz.agents == names


def test_spaces_and_global_reward():
    pz = gridrl.parallel_env(reward="global", agents=16)
    assert pz.max_num_agents == 16
    a = pz.possible_agents[0]
    assert pz.observation_space(a).shape == (2,) and pz.action_space(a).shape == (2,)
    assert np.all(pz.action_space(a).low == -1) and np.all(pz.action_space(a).high == 1)
    pz.reset(seed=1)
    _, rewards, _, _, infos = pz.step({n: np.zeros(2) for n in pz.agents})
    assert len(set(rewards.values())) == 1
    assert rewards[a] == infos[a]["global_reward"]


def test_bad_actions_raise():
    pz = gridrl.parallel_env()
    pz.reset(seed=1)
    names = pz.possible_agents
    with pytest.raises(KeyError, match="missing"):
        pz.step({n: np.zeros(2) for n in names[1:]})
    with pytest.raises(KeyError, match="unknown"):
        pz.step({**{n: np.zeros(2) for n in names}, "intruder": np.zeros(2)})
    with pytest.raises(ValueError, match="2 numbers"):
        pz.step({n: np.zeros(3) for n in names})
    bad = {n: np.zeros(2) for n in names}
    bad[names[2]] = np.array([np.nan, 0.0])
    with pytest.raises(ValueError, match=r"environment 0, agent 2 \(load '%s'\), action "
                       "component P is NaN" % re.escape(names[2])):
        pz.step(bad)
    with pytest.raises(ValueError, match="reward"):
        gridrl.parallel_env(reward="local")
