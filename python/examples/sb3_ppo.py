#!/usr/bin/env python3
"""Stable-Baselines3's PPO on gridrl.Env (a gymnasium.Env), judged with gridrl.evaluate on test
days next to MPPT and integral Volt-VAR.

    ~/.cache/gridrl-python/bin/python python/examples/sb3_ppo.py [--timesteps 20000]

(with PYTHONPATH=build/python; scripts/setup makes that interpreter: Debian's python3 with its
NumPy and PyTorch, plus gymnasium, pettingzoo and stable-baselines3 from PyPI.)

SB3's PPO is a centralized controller: one MLP sees every agent's (s_P, s_V) and sets every
agent's (a_P, a_Q), trained on the system reward. That is what an off-the-shelf RL library
gives; gridrl's own method (gridrl train) learns one local controller per inverter instead.
The problem is the built-in feeder with 8 agents, enough PV (k 4) and a tight band (delta
0.02) that MPPT violates it.
"""

import argparse
import sys
import time

import numpy as np

sys.path = [p for p in sys.path if not p.endswith("/python/examples")]
import gridrl  # noqa: E402

try:
    from stable_baselines3 import PPO
except ImportError:
    sys.exit("sb3_ppo.py needs stable-baselines3 (scripts/setup installs it into "
             "~/.cache/gridrl-python; run the example with that interpreter)")


class Deterministic:
    """The trained model as a gridrl.evaluate policy: its mean action, every agent's at once."""

    name = "sb3-ppo"

    def __init__(self, model):
        self.model = model

    def act(self, obs):  # obs: (1, n, 2), one environment
        action, _ = self.model.predict(obs[0], deterministic=True)
        return np.asarray(action, dtype=np.float64)[None]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--timesteps", type=int, default=20000, help="environment steps of training")
    p.add_argument("--n-steps", type=int, default=1024, help="PPO's rollout length")
    p.add_argument("--agents", default="8")
    p.add_argument("--pv-scale", type=float, default=4.0)
    p.add_argument("--delta", type=float, default=0.02)
    p.add_argument("--episodes", type=int, default=10, help="evaluation episodes")
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args()
    problem = {"agents": args.agents, "pv_scale": args.pv_scale, "delta": args.delta}
    env = gridrl.Env(seed=args.seed, hours="train", **problem)
    model = PPO("MlpPolicy", env, n_steps=args.n_steps, batch_size=min(64, args.n_steps),
                seed=args.seed, device="cpu", verbose=0)
    t0 = time.perf_counter()
    model.learn(total_timesteps=args.timesteps)
    print(f"trained {args.timesteps} steps in {time.perf_counter() - t0:.1f} s", flush=True)
    test = dict(problem, hours="test")
    for controller in ("none", "voltvar-integral", Deterministic(model)):
        d = gridrl.evaluate(test, controller, episodes=args.episodes, seed=1000)
        print(f"test days  {d['controller']:18s} reward {d['mean_episode_reward']:9.3f}  "
              f"violations {100 * d['violation_fraction']:6.2f}%  Q/S {d['mean_q_over_s']:+.4f}  "
              f"curtailment {100 * d['curtailment_fraction']:.2f}%")


if __name__ == "__main__":
    main()
