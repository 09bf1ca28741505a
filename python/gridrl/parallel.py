"""gridrl.parallel_env: one environment in PettingZoo's parallel API (a pure-Python adapter).

Agents are the inverters, named by their load. Usable with PettingZoo when it is installed
(the class then derives from pettingzoo.ParallelEnv), without requiring it.
"""

import numpy as np

from .env import VectorEnv
from .spaces import Box

try:  # pragma: no cover - depends on the machine
    from pettingzoo import ParallelEnv as _Base
except ImportError:  # pragma: no cover
    _Base = object


class GridParallelEnv(_Base):
    """reset(seed=) -> (observations, infos); step(actions) -> (observations, rewards,
    terminations, truncations, infos), each a dict keyed by agent name; per agent an
    observation (s_P, s_V) and an action (a_P, a_Q). When the episode ends, agents becomes
    empty until the next reset() (PettingZoo's convention; nothing resets by itself).

    reward="agent" (default): each agent's own R_V,i + mu_i R_P,i, which the environment
    computes; "global": every agent gets the system reward, their mean (the paper's).
    """

    metadata = {"name": "gridrl_pv_v0", "render_modes": [], "is_parallelizable": True}
    render_mode = None

    def __init__(self, reward="agent", seed=1, **env_kwargs):
        if reward not in ("agent", "global"):
            raise ValueError(f"reward must be 'agent' or 'global', not {reward!r}")
        self._reward = reward
        self._env = VectorEnv(num_envs=1, threads=1, seed=seed, **env_kwargs)
        self.possible_agents = list(self._env.agent_names)
        self.agents = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self._obs_space = Box(-np.inf, np.inf, (2,), np.float64)
        self._act_space = Box(-1.0, 1.0, (2,), np.float64)
        self.observation_spaces = {a: self._obs_space for a in self.possible_agents}
        self.action_spaces = {a: self._act_space for a in self.possible_agents}

    def observation_space(self, agent):
        return self.observation_spaces[agent]

    def action_space(self, agent):
        return self.action_spaces[agent]

    @property
    def num_agents(self):
        return len(self.agents)

    @property
    def max_num_agents(self):
        return len(self.possible_agents)

    def reset(self, seed=None, options=None):
        obs, info = self._env.reset(seed=seed, options=options)
        self.agents = list(self.possible_agents)
        return self._split(obs[0]), self._infos(info, None)

    def step(self, actions):
        if not self.agents:
            raise RuntimeError("the episode has ended: call reset() before step()")
        obs, reward, terminated, truncated, info = self._env.step(self._stack(actions)[None])
        rewards = info["agent_rewards"][0] if self._reward == "agent" else \
            np.full(len(self.agents), reward[0])
        names = self.agents
        out = (self._split(obs[0]),
               {a: float(rewards[i]) for i, a in enumerate(names)},
               {a: bool(terminated[0]) for a in names},
               {a: bool(truncated[0]) for a in names},
               self._infos(info, float(reward[0])))
        if terminated[0] or truncated[0]:
            self.agents = []
        return out

    def close(self):
        self._env.close()

    def _stack(self, actions):
        """The dict's actions as one (n, 2) array in the order of possible_agents."""
        missing = [a for a in self.possible_agents if a not in actions]
        unknown = [a for a in actions if a not in self._index]
        if missing or unknown:
            raise KeyError(f"actions need exactly the agents' names: missing {missing[:5]}"
                           f"{'...' if len(missing) > 5 else ''}, unknown {unknown[:5]}")
        try:
            return np.stack([np.asarray(actions[a]).reshape(2) for a in self.possible_agents])
        except ValueError as e:
            raise ValueError(f"each agent's action must be 2 numbers (a_P, a_Q): {e}") from None

    def _split(self, obs):
        return {a: obs[i] for i, a in enumerate(self.possible_agents)}

    def _infos(self, info, global_reward):
        per = {}
        for i, a in enumerate(self.possible_agents):
            d = {"v_pu": float(info["v_pu"][0, i]), "p_kw": float(info["p_kw"][0, i]),
                 "q_kvar": float(info["q_kvar"][0, i]), "p_env_kw": float(info["p_env_kw"][0, i]),
                 "violation": bool(info["violation"][0, i])}
            if global_reward is not None:
                d["global_reward"] = global_reward
            per[a] = d
        return per


def parallel_env(**kwargs):
    """A GridParallelEnv: VectorEnv's settings (model, loads, agents, delta, ...), seed and
    reward="agent" | "global"."""
    return GridParallelEnv(**kwargs)
