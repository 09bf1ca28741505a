#!/usr/bin/env python3
"""Environment steps/s from Python against `gridrl bench env`, on the same problem.

    PYTHONPATH=build/python /usr/bin/python3 python/bench.py [--model M --loads I] [--steps N]

Both sides: random actions in [-1, 1], episode resets included in the time. The C++ figure is
bench env's one environment on one thread; the Python one a gridrl.VectorEnv with one
environment on one thread, counting only the steps that stepped (Gymnasium's next-step
autoreset spends one extra step() call per episode on the reset, as the C++ loop spends a
reset() call). Then the vector env with two environments per thread, as bench env does.
Last, the steadiest figure on a busy machine: the two loops in one process, alternated.
"""

import argparse
import json
import pathlib
import subprocess
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
# Python puts this script's directory first on the path, where python/gridrl (the sources,
# without the compiled _core) would shadow the built package of PYTHONPATH.
if sys.path and pathlib.Path(sys.path[0]).resolve() == ROOT / "python":
    sys.path.pop(0)
import gridrl  # noqa: E402


def cpp_bench(cli, args, steps, threads):
    cmd = [cli, "bench", "env", "--steps", str(steps), "--threads", str(threads), "--json"]
    if args.model:
        cmd += ["--model", args.model]
    if args.loads:  # without it a --model runs on synthesized profiles (--load-profiles builtin)
        cmd += ["--loads", args.loads]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def python_bench(args, steps, num_envs, threads):
    env = gridrl.VectorEnv(model=args.model, loads=args.loads, num_envs=num_envs,
                           threads=threads, seed=1)
    rng = np.random.default_rng(12345)
    chunk = rng.uniform(-1, 1, size=(64, num_envs, env.n_agents, 2))
    env.reset(seed=1)
    rounds = max(1, steps // num_envs)
    stepped = 0
    t0 = time.perf_counter()
    for t in range(rounds):
        _, _, _, _, info = env.step(chunk[t % 64])
        stepped += int(np.count_nonzero(info["_agent_rewards"]))
    return env.n_agents, stepped / (time.perf_counter() - t0)


def interleaved(args, steps, rounds=7):
    """The boundary's cost alone: the same random actions through one PvEnv stepped from C++
    (gridrl._core._CppStepper, bench env's single-thread loop) and through VectorEnv.step from
    Python, in the same process, alternating short rounds so that a busy machine slows both
    alike. Returns the median of the rounds' Python/C++ speed ratios."""
    env = gridrl.VectorEnv(model=args.model, loads=args.loads, num_envs=1, seed=1)
    cpp = gridrl._core._CppStepper(json.dumps(env.settings), 1)
    rng = np.random.default_rng(12345)
    actions = rng.uniform(-1, 1, size=(steps, 1, env.n_agents, 2))
    env.reset(seed=1)
    ratios = []
    for _ in range(rounds):
        cpp_s = cpp.run(actions[:, 0])
        masks = []  # kept, counted after the clock stops
        t0 = time.perf_counter()
        for a in actions:
            masks.append(env.step(a)[4]["_agent_rewards"])
        py_s = time.perf_counter() - t0
        stepped = int(np.count_nonzero(masks))
        ratios.append((stepped / py_s) / (steps / cpp_s))
    return float(np.median(ratios)), min(ratios), max(ratios)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--model")
    p.add_argument("--loads")
    p.add_argument("--steps", type=int, default=20000)
    p.add_argument("--threads", type=int, default=1, help="threads of the vector-env figures")
    p.add_argument("--gridrl", default=str(ROOT / "build" / "gridrl"), help="the CLI")
    args = p.parse_args()
    if args.loads and not args.model:
        p.error("--loads needs --model")

    c = cpp_bench(args.gridrl, args, args.steps, args.threads)
    n, py_single = python_bench(args, args.steps, 1, 1)
    _, py_vector = python_bench(args, args.steps, 2 * args.threads, args.threads)
    print(f"feeder                 {args.model or 'builtin'} ({n} agents)")
    print(f"one env, one thread    C++ {c['steps_per_s']:.0f} steps/s   Python {py_single:.0f}"
          f" steps/s   ({100 * py_single / c['steps_per_s']:.1f}%)")
    print(f"vector env, {args.threads} thread(s) C++ {c['vector_steps_per_s']:.0f} steps/s   "
          f"Python {py_vector:.0f} steps/s   "
          f"({100 * py_vector / c['vector_steps_per_s']:.1f}%)")
    med, lo, hi = interleaved(args, max(200, args.steps // 10))
    print(f"same process, rounds   Python / C++ one env: median {100 * med:.1f}% "
          f"(rounds {100 * lo:.1f}..{100 * hi:.1f}%)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
