"""gridrl.evaluate: `gridrl evaluate --json`'s figures for a controller, from Python."""

import json

from . import _core
from .env import problem_settings
from .policy import Policy


def evaluate(env_kwargs=None, controller="none", episodes=10, seed=1, priority="reactive"):
    """Runs `controller` for `episodes` episodes (episode e starts with reset(seed + e)) on the
    problem of `env_kwargs` (VectorEnv's settings: model, loads, agents, delta, ...) and
    returns the dict `gridrl evaluate --json` prints for the same options.

    controller: a baseline name (gridrl.baseline_names(): none, voltvar, voltvar-integral,
    voltvar-stable, voltwatt, voltvar-voltwatt; `priority` reactive or active decides who yields at the
    inverter limit), "oracle" (each step's optimum with full information, docs/oracle.md; the
    dict then has its cost under "oracle"), or a policy: an object with act(obs) -> actions, or a callable, taking
    observations shaped (1, n_agents, 2) and returning incremental actions of that shape
    (applied through the environment's integral controller, as a learned policy's are). A
    policy's reset() is called at the start of every episode when it has one.

    A gridrl.Policy (a trained policy directory) runs as `--controller policy:DIR`: the problem
    settings it was trained with are the defaults (but for the hours: "all" unless given), and
    env_kwargs overrides only those it names.
    """
    env_kwargs = dict(env_kwargs or {})
    settings = problem_settings(**env_kwargs)
    saved = getattr(controller, "problem", None)
    if isinstance(controller, Policy) and saved is not None:
        # As the CLI's (app/saved_settings.cc): not the hours, which are evaluate's own
        # ("all" unless given), since a policy trained on "train" is judged on the days asked for.
        given = {k: v for k, v in settings.items() if k in env_kwargs or k == "hours"}
        settings = {**saved, **given}
    text = _core.evaluate(json.dumps(settings), controller, int(episodes), int(seed), priority)
    return json.loads(text)
