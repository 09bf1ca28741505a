"""gridrl.VectorEnv: the PV-control problem (docs/problem.md) as a Gymnasium-style vector env."""

import json

import numpy as np

from . import _core
from .spaces import Box

try:  # Gymnasium >= 1.1 names the mode with an enum; older code reads the string.
    from gymnasium.vector import AutoresetMode as _AutoresetMode
    _NEXT_STEP = _AutoresetMode.NEXT_STEP
except ImportError:  # pragma: no cover - depends on the machine
    _NEXT_STEP = "NextStep"


def problem_settings(model=None, loads=None, agents="all", delta=0.03, pv_scale=2.0, mu=0.1,
                     scenario="paper", q_only=False, episode_steps=100, hours="all",
                     feeder_seed=1, **more):
    """The problem's settings as problem/problem.h maps them (policy.json's "problem").

    Any other field of that mapping (dp_max_frac, failure_penalty, tolerance_pu, ...) may be
    given by name; a misspelt one is an error rather than silently ignored.
    """
    settings = {"model": model or "", "loads": loads or "", "feeder_seed": int(feeder_seed),
                "agents": str(agents), "delta": float(delta), "pv_scale": float(pv_scale),
                "mu": float(mu), "scenario": scenario, "q_only": bool(q_only),
                "episode_steps": int(episode_steps), "hours": hours}
    known = {"inverter_ratio", "mu_per_load", "dp_max_frac", "dq_max_frac", "failure_penalty",
             "settle_regulators", "latitude_deg", "cloud_min", "tolerance_pu", "max_iterations",
             "load_profiles", "profile_seed"}
    unknown = sorted(set(more) - known)
    if unknown:
        raise TypeError(f"unknown environment setting(s) {unknown}; known: "
                        f"{sorted(known | set(settings))}")
    settings.update(more)
    return settings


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
        constructor's seed the first time)."""
        if options:
            raise ValueError(f"VectorEnv.reset takes no options, got {options!r}")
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
