#!/usr/bin/env python3
"""A hand-written local controller in Python, judged as `gridrl evaluate` judges the baselines.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/local_rule.py [--episodes N]

Each inverter sees only its own (s_P, s_V) and moves Q against the voltage error outside the
band 1 +- delta (an integral Volt-VAR written from the observation alone), P left at MPPT.
"""

import argparse
import sys

import numpy as np

sys.path = [p for p in sys.path if not p.endswith("/python/examples")]
import gridrl  # noqa: E402


class BandRule:
    name = "band-rule"

    def __init__(self, delta, gain):
        self.band = delta / 0.05  # |s_V| inside this: no action (s_V = (1 - V) / 0.05)
        self.gain = gain

    def act(self, obs):
        s_v = obs[..., 1]
        error = np.sign(s_v) * np.maximum(np.abs(s_v) - self.band, 0.0)
        a_q = np.clip(self.gain * error, -1.0, 1.0)  # V high (s_V < 0): absorb, a_Q < 0
        return np.stack([np.zeros_like(a_q), a_q], axis=-1)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--delta", type=float, default=0.02)
    p.add_argument("--pv-scale", type=float, default=4.0, help="k: enough PV to over-voltage")
    args = p.parse_args()
    problem = {"delta": args.delta, "pv_scale": args.pv_scale}
    for controller in ("none", "voltvar-integral", BandRule(args.delta, gain=2.0)):
        d = gridrl.evaluate(problem, controller, episodes=args.episodes, seed=1)
        print(f"{d['controller']:18s} reward {d['mean_episode_reward']:9.3f}  violations "
              f"{100 * d['violation_fraction']:6.2f}%  Q/S {d['mean_q_over_s']:+.4f}  "
              f"curtailment {100 * d['curtailment_fraction']:.2f}%")


if __name__ == "__main__":
    main()
