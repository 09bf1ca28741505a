"""gridrl.evaluate, gridrl.compare and gridrl.simulate: `gridrl evaluate --json`'s, `gridrl
compare --json`'s and `gridrl simulate --json`'s figures, from Python."""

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


def simulate(env_kwargs=None, controller="none", start_day=1, start_hour=0.0, days=1.0,
             step_s=3600.0, control_steps=0, regulators="time", initial_controls="settled",
             cloud_minutes=15.0, seed=1, measurement_noise=0.0, load_scale=1.0, outage=0.0,
             outage_hours=2.0, priority="reactive"):
    """Runs `controller` over `days` days of the load data from day `start_day` (1 is the
    data's first) at `start_hour`, in steps of `step_s` seconds, as `gridrl simulate` does
    (docs/simulate.md), and returns the dict `gridrl simulate --json` prints: the settings,
    then the figures under "figures" (agent_minutes_outside_range_a, pv_curtailed_kwh,
    losses_kwh, tap_operations, ...).

    controller: as gridrl.evaluate's (a baseline name, "oracle", a Python policy, or a
    gridrl.Policy, whose saved problem settings are the defaults). control_steps: controller
    steps per time step (0: one per simulated second, at most the episode length). regulators:
    "time", "static" or "frozen"; initial_controls: "settled" or "script".
    """
    env_kwargs = dict(env_kwargs or {})
    settings = problem_settings(**env_kwargs)
    saved = getattr(controller, "problem", None)
    if isinstance(controller, Policy) and saved is not None:
        settings = {**saved, **{k: v for k, v in settings.items() if k in env_kwargs}}
    if initial_controls not in ("settled", "script"):
        raise ValueError("initial_controls must be 'settled' or 'script', not %r" % initial_controls)
    if int(start_day) != start_day or start_day < 1 or not 0 <= start_hour < 24:
        raise ValueError("start_day is a whole number from 1, start_hour in [0, 24)")
    text = _core.simulate(json.dumps(settings), controller, 24.0 * (start_day - 1) + start_hour,
                          24.0 * days, float(step_s), int(control_steps), regulators,
                          initial_controls == "settled", float(cloud_minutes), int(seed),
                          float(measurement_noise), float(load_scale), float(outage),
                          float(outage_hours), priority)
    return json.loads(text)


def compare(env_kwargs=None, controllers=("none", "voltvar-integral", "voltvar-stable", "oracle"),
            episodes=10, seed=1, priority="reactive"):
    """Runs every controller on the same episodes (gridrl.evaluate with the same seed) and judges
    each against the oracle, as `gridrl compare` does: a list of evaluate's dicts, each with
    "optimality_gap" ((R_oracle - R) / (R_oracle - R_MPPT): 0 at the optimum, 1 at MPPT) and
    "energy_vs_oracle" (energy delivered over the oracle's), None where they cannot be had:
    without "none" and "oracle" among the controllers, or when MPPT is already optimal. The
    oracle and MPPT are run for the figures when missing from the list, but not returned.
    """
    controllers = list(controllers)
    names = [c if isinstance(c, str) else None for c in controllers]
    extra = [c for c in ("none", "oracle") if c not in names]
    results = [evaluate(env_kwargs, c, episodes, seed, priority) for c in controllers + extra]
    by_name = {n: r for n, r in zip(names + extra, results) if n is not None}
    oracle, mppt = by_name["oracle"], by_name["none"]
    for r in results:
        r["optimality_gap"] = _core.optimality_gap(
            r["mean_episode_reward"], oracle["mean_episode_reward"], mppt["mean_episode_reward"])
        r["energy_vs_oracle"] = _core.energy_vs_oracle(
            r["curtailment_fraction"], oracle["curtailment_fraction"])
    return results[:len(controllers)]
