"""gridrl.evaluate: `gridrl evaluate --json`'s figures for a controller, from Python."""

import json

from . import _core
from .env import problem_settings


def evaluate(env_kwargs=None, controller="none", episodes=10, seed=1, priority="reactive"):
    """Runs `controller` for `episodes` episodes (episode e starts with reset(seed + e)) on the
    problem of `env_kwargs` (VectorEnv's settings: model, loads, agents, delta, ...) and
    returns the dict `gridrl evaluate --json` prints for the same options.

    controller: a baseline name (gridrl.baseline_names(): none, voltvar, voltvar-integral,
    voltwatt, voltvar-voltwatt; `priority` reactive or active decides who yields at the
    inverter limit), or a policy: an object with act(obs) -> actions, or a callable, taking
    observations shaped (1, n_agents, 2) and returning incremental actions of that shape
    (applied through the environment's integral controller, as a learned policy's are). A
    policy's reset() is called at the start of every episode when it has one.
    """
    settings = problem_settings(**(env_kwargs or {}))
    text = _core.evaluate(json.dumps(settings), controller, int(episodes), int(seed), priority)
    return json.loads(text)
