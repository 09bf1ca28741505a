"""gridrl.VectorEnv and gridrl.Env: the PV-control problem (docs/problem.md) in Gymnasium's
vector and single-environment conventions."""

import difflib
import json
import warnings

import numpy as np

from . import _core
from .spaces import Box

try:  # Gymnasium >= 1.1 names the mode with an enum; older code reads the string.
    from gymnasium.vector import AutoresetMode as _AutoresetMode
    _NEXT_STEP = _AutoresetMode.NEXT_STEP
except ImportError:  # pragma: no cover - depends on the machine
    _NEXT_STEP = "NextStep"


def _schema():
    """The problem's settings as the library declares them (problem/problem.h): key -> default."""
    return {f["key"]: f["default"] for f in json.loads(_core.settings_schema())}


SETTINGS = _schema()  # every setting and its default


def problem_settings(**given):
    """The problem's settings as problem/problem.h maps them (policy.json's "problem"): every
    setting's default (gridrl.SETTINGS), with the given ones in place. None keeps a default; a
    value takes its default's type; a misspelt name is a TypeError saying which was meant.
    """
    unknown = sorted(set(given) - set(SETTINGS))
    if unknown:
        hints = []
        for name in unknown:
            close = difflib.get_close_matches(name, SETTINGS, n=1)
            hints.append(f"{name!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
        raise TypeError(f"unknown environment setting(s) {', '.join(hints)}; known: "
                        f"{sorted(SETTINGS)}")
    settings = dict(SETTINGS)
    for key, value in given.items():
        if value is not None:
            settings[key] = _typed(key, value, SETTINGS[key])
    return settings


def _typed(key, value, default):
    """value as its default's JSON type (a count stays an int, "agents" a string)."""
    if isinstance(default, bool):
        return bool(value)
    if isinstance(default, int):
        return int(value)
    if isinstance(default, float):
        return float(value)
    if isinstance(default, str):
        return str(value)
    return value  # mu_per_load: a dict


def warn_ignored_options(options):
    if options:
        warnings.warn(f"gridrl environments take no reset options; ignoring {sorted(options)}",
                      stacklevel=3)


class VectorEnv:
    """num_envs environments of the PV-control problem, stepped together in C++.

    Gymnasium 1.x vector conventions: reset(seed=) -> (obs, info); step(actions) ->
    (obs, reward, terminated, truncated, info); observations and actions are arrays of shape
    (num_envs, n_agents, 2) (per agent: s_P, s_V and a_P, a_Q). Autoreset is "next step": the
    step after an episode ends resets that environment, ignores its action, and returns the new
    first observation with reward 0 and both flags false. terminated marks a failed power flow
    (reward = failure_penalty); truncated the end of the episode's steps.

    info holds arrays with a leading num_envs axis and Gymnasium's "_key" masks: agent_rewards and
    powerflow_failed (masked off for environments that were reset this step),
    v_pu, p_kw, q_kvar, p_env_kw, violation (|1 - V| > delta) and hour.
    """

    metadata = {"autoreset_mode": _NEXT_STEP}
    render_mode = None
    spec = None

    def __init__(self, model=None, loads=None, agents="all", num_envs=1, seed=1, threads=1,
                 **problem):
        self.settings = problem_settings(model=model, loads=loads, agents=agents, **problem)
        self._env = _core.VectorEnv(json.dumps(self.settings), int(num_envs), int(threads),
                                    int(seed))
        self.num_envs = self._env.num_envs
        self.n_agents = self._env.num_agents
        self.agent_names = list(self._env.agent_names)
        self.s_kva = self._env.s_kva
        self.p_rated_kw = self._env.p_rated_kw  # the PV's rated power k Pmax, the largest p_env
        shape = (self.n_agents, 2)
        self.single_observation_space = Box(-np.inf, np.inf, shape, np.float64)
        self.single_action_space = Box(-1.0, 1.0, shape, np.float64)
        self.observation_space = Box(-np.inf, np.inf, (self.num_envs,) + shape, np.float64)
        self.action_space = Box(-1.0, 1.0, (self.num_envs,) + shape, np.float64)
        self.closed = False
        # The C++ method itself, not a Python frame around it: a step is tens of microseconds
        # and every one spent at the boundary counts.
        self.step = self._env.step

    def reset(self, *, seed=None, options=None):
        """seed: environment k restarts at seed + k; None continues each one's stream (the
        constructor's seed the first time). options: accepted as the APIs require; the problem
        has no reset options (its settings are the constructor's), so any given are ignored
        with a warning."""
        warn_ignored_options(options)
        return self._env.reset(None if seed is None else int(seed))

    def step(self, actions):
        return self._env.step(actions)

    def step_setpoints(self, p_kw, q_kvar):
        """A step with direct setpoints (kW, kvar injected, each (num_envs, n_agents)), as the
        baselines act (gridrl.Baseline): the same limits, delay, reward and autoreset as step()."""
        return self._env.step_setpoints(p_kw, q_kvar)

    def close(self):
        self.closed = True

    @property
    def unwrapped(self):
        return self

    def __repr__(self):
        if not hasattr(self, "n_agents"):  # the constructor raised
            return "gridrl.VectorEnv(<not built>)"
        return (f"gridrl.VectorEnv(num_envs={self.num_envs}, n_agents={self.n_agents}, "
                f"model={self.settings['model'] or 'builtin'!r})")


try:  # pragma: no cover - depends on the machine
    import gymnasium as _gym
    _EnvBase = _gym.Env
except ImportError:  # pragma: no cover
    _gym = None
    _EnvBase = object


class Env(_EnvBase):
    """One environment of the problem in Gymnasium's single-environment API (a gymnasium.Env
    when gymnasium is installed), for Stable-Baselines3, CleanRL and gymnasium.make.

    reset(seed=, options=) -> (obs, info); step(action) -> (obs, reward, terminated, truncated,
    info) with obs and action arrays of shape (n_agents, 2). The reward is the system reward
    (the mean of the agents' terms, the paper's); info holds each agent's own in
    "agent_rewards", and v_pu, p_kw, q_kvar, p_env_kw, violation, hour, powerflow_failed.
    terminated marks a failed power flow, truncated the end of the episode's steps; after
    either, reset() before stepping again. Settings as VectorEnv's (model, loads, agents,
    delta, ...); seed is the first reset's when reset() is given none.
    """

    metadata = {"render_modes": []}
    render_mode = None

    def __init__(self, model=None, loads=None, agents="all", seed=1, threads=1, **problem):
        self._vec = VectorEnv(model=model, loads=loads, agents=agents, num_envs=1, seed=seed,
                              threads=threads, **problem)
        self.settings = self._vec.settings
        self.n_agents = self._vec.n_agents
        self.agent_names = self._vec.agent_names
        self.s_kva = self._vec.s_kva
        self.p_rated_kw = self._vec.p_rated_kw
        self.observation_space = self._vec.single_observation_space
        self.action_space = self._vec.single_action_space
        self._ended = True  # no episode before the first reset

    def reset(self, *, seed=None, options=None):
        """seed: the episode's draw restarts at seed (as gridrl evaluate's episode seeds); None
        continues the environment's stream (the constructor's seed the first time)."""
        if _gym is not None:
            super().reset(seed=seed)  # Gymnasium's np_random, for code that reads it
        warn_ignored_options(options)
        obs, info = self._vec._env.reset(None if seed is None else int(seed))
        self._ended = False
        return obs[0], _first(info)

    def step(self, action):
        if self._ended:
            raise RuntimeError("the episode has ended (or not begun): call reset() first")
        action = np.asarray(action, dtype=np.float64)
        if action.shape != (self.n_agents, 2):
            raise ValueError(f"action must have shape ({self.n_agents}, 2), got {action.shape}")
        obs, reward, terminated, truncated, info = self._vec._env.step(action[None])
        self._ended = bool(terminated[0] or truncated[0])
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), _first(info)

    def close(self):
        self._vec.close()

    def __repr__(self):
        if not hasattr(self, "n_agents"):  # the constructor raised
            return "gridrl.Env(<not built>)"
        return f"gridrl.Env(n_agents={self.n_agents}, model={self.settings['model'] or 'builtin'!r})"


def _first(info):
    """The vector info's environment 0, without the vector's "_key" masks."""
    return {k: (v[0].copy() if isinstance(v, np.ndarray) and v.ndim > 1 else
                v[0].item() if isinstance(v, np.ndarray) else v)
            for k, v in info.items() if not k.startswith("_")}


ENV_ID = "gridrl/PvControl-v0"


def register():
    """Registers ENV_ID with gymnasium (done on import when gymnasium is installed):
    gymnasium.make("gridrl/PvControl-v0", model=..., loads=..., agents=...)."""
    if _gym is not None and ENV_ID not in _gym.registry:
        _gym.register(id=ENV_ID, entry_point="gridrl.env:Env")
