"""The IEEE 1547 baselines (control/baselines.h) acting on a gridrl.VectorEnv."""

from . import _core


class Baseline:
    """A baseline by name (gridrl.baseline_names()): act(env) returns the setpoints it chooses
    from each environment's present state, (p_kw, q_kvar) each (num_envs, n_agents), for
    env.step_setpoints. The curves act on setpoints, not through the integral controller's
    bounded increments, so they have no act(obs) -> actions form; this is the same
    controller `gridrl evaluate --controller NAME` runs.

        b = gridrl.Baseline("voltvar-integral")
        obs, info = env.reset(seed=1)
        obs, reward, terminated, truncated, info = env.step_setpoints(*b.act(env))
    """

    def __init__(self, name, priority="reactive"):
        if name not in _core.baseline_names():
            raise ValueError(f"unknown baseline {name!r}; the baselines are "
                             f"{', '.join(_core.baseline_names())}")
        if priority not in ("reactive", "active"):
            raise ValueError(f"priority must be 'reactive' or 'active', not {priority!r}")
        self.name = name
        self.priority = priority

    def act(self, env):
        return env._env.baseline_setpoints(self.name, self.priority)

    def __repr__(self):
        return f"gridrl.Baseline({self.name!r}, priority={self.priority!r})"
