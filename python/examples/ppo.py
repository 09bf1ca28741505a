#!/usr/bin/env python3
"""PPO in plain PyTorch on gridrl.VectorEnv: one small policy shared by every inverter, acting on
its own (s_P, s_V) and trained on its own reward (info["agent_rewards"]), evaluated with
gridrl.evaluate next to MPPT and integral Volt-VAR.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/ppo.py [--iterations 30]

Debian's python3-torch. The default problem is the built-in feeder with enough PV (k 4) and a
tight band (delta 0.02) that MPPT violates it nearly everywhere. The policy starts at zero
increments, which is exactly MPPT; a couple of minutes of training on one core should bring it
near integral Volt-VAR.
"""

import argparse
import sys
import time

import numpy as np
import torch
from torch import nn

sys.path = [p for p in sys.path if not p.endswith("/python/examples")]
import gridrl  # noqa: E402


class Agent(nn.Module):
    """Gaussian policy and value, both on one agent's local observation (2 numbers)."""

    def __init__(self, hidden=64):
        super().__init__()
        self.pi = nn.Sequential(nn.Linear(2, hidden), nn.Tanh(), nn.Linear(hidden, hidden),
                                nn.Tanh(), nn.Linear(hidden, 2))
        self.v = nn.Sequential(nn.Linear(2, hidden), nn.Tanh(), nn.Linear(hidden, hidden),
                               nn.Tanh(), nn.Linear(hidden, 1))
        nn.init.zeros_(self.pi[-1].weight)  # zero mean increments: the policy starts as MPPT
        nn.init.zeros_(self.pi[-1].bias)
        self.log_std = nn.Parameter(torch.full((2,), -1.2))

    def dist(self, obs):
        return torch.distributions.Normal(self.pi(obs), self.log_std.exp())

    def value(self, obs):
        return self.v(obs).squeeze(-1)


def collect(env, agent, obs, steps):
    """steps transitions of every env and agent; masks mark the steps that stepped (Gymnasium's
    next-step autoreset spends one step per episode on the reset, its action ignored)."""
    E, n = env.num_envs, env.n_agents
    buf = {k: np.zeros((steps, E, n) + s) for k, s in
           (("obs", (2,)), ("act", (2,)), ("logp", ()), ("val", ()), ("rew", ()))}
    valid = np.zeros((steps, E), dtype=bool)
    term = np.zeros((steps, E), dtype=bool)
    for t in range(steps):
        with torch.no_grad():
            o = torch.as_tensor(obs, dtype=torch.float32)
            d = agent.dist(o)
            a = d.sample()
            buf["logp"][t] = d.log_prob(a).sum(-1).numpy()
            buf["val"][t] = agent.value(o).numpy()
        buf["obs"][t], buf["act"][t] = obs, a.numpy()
        obs, _, terminated, _, info = env.step(np.clip(a.numpy(), -1, 1))
        valid[t] = info["_agent_rewards"]
        buf["rew"][t] = info["agent_rewards"]
        term[t] = terminated
    with torch.no_grad():
        last_val = agent.value(torch.as_tensor(obs, dtype=torch.float32)).numpy()
    return obs, buf, valid, term, last_val


def advantages(buf, valid, term, last_val, gamma, lam):
    """GAE per agent. A truncated episode bootstraps from V(final observation), which is the
    observation of the next (reset) step; a terminated one (failed power flow) does not."""
    steps = len(valid)
    adv = np.zeros_like(buf["rew"])
    gae = np.zeros_like(last_val)
    for t in reversed(range(steps)):
        next_val = buf["val"][t + 1] if t + 1 < steps else last_val
        if not valid[t].all():  # reset steps carry no transition: cut the chain there
            gae = np.where(valid[t][:, None], gae, 0.0)
        live = (~term[t])[:, None].astype(float)
        delta = buf["rew"][t] + gamma * next_val * live - buf["val"][t]
        gae = np.where(valid[t][:, None], delta + gamma * lam * live * gae, 0.0)
        adv[t] = gae
    return adv, adv + buf["val"]


def update(agent, opt, buf, valid, adv, ret, epochs=4, minibatch=4096, clip=0.2):
    mask = np.broadcast_to(valid[:, :, None], adv.shape).reshape(-1)
    flat = lambda x: torch.as_tensor(x.reshape((-1,) + x.shape[3:])[mask], dtype=torch.float32)
    obs, act, logp, a, r = (flat(buf["obs"]), flat(buf["act"]), flat(buf["logp"]), flat(adv),
                            flat(ret))
    a = (a - a.mean()) / (a.std() + 1e-8)
    for _ in range(epochs):
        for idx in torch.randperm(len(obs)).split(minibatch):
            d = agent.dist(obs[idx])
            ratio = (d.log_prob(act[idx]).sum(-1) - logp[idx]).exp()
            pg = -torch.min(ratio * a[idx], ratio.clamp(1 - clip, 1 + clip) * a[idx]).mean()
            v = 0.5 * (agent.value(obs[idx]) - r[idx]).pow(2).mean()
            loss = pg + 0.5 * v - 0.001 * d.entropy().sum(-1).mean()
            opt.zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(agent.parameters(), 0.5)
            opt.step()


class Deterministic:
    """The trained policy's mean action, for gridrl.evaluate (obs (1, n, 2) -> actions)."""
    name = "ppo"

    def __init__(self, agent):
        self.agent = agent

    def act(self, obs):
        with torch.no_grad():
            return self.agent.pi(torch.as_tensor(obs, dtype=torch.float32)).double().numpy()


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--iterations", type=int, default=30)
    p.add_argument("--num-envs", type=int, default=4)
    p.add_argument("--steps", type=int, default=101, help="steps per env per iteration")
    p.add_argument("--pv-scale", type=float, default=4.0)
    p.add_argument("--delta", type=float, default=0.02)
    p.add_argument("--episodes", type=int, default=10, help="evaluation episodes")
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args()
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)
    problem = {"pv_scale": args.pv_scale, "delta": args.delta, "hours": "train"}
    env = gridrl.VectorEnv(num_envs=args.num_envs, seed=args.seed, **problem)
    agent = Agent()
    opt = torch.optim.Adam(agent.parameters(), lr=3e-4)
    obs, _ = env.reset(seed=args.seed)
    t0 = time.perf_counter()
    for it in range(1, args.iterations + 1):
        obs, buf, valid, term, last_val = collect(env, agent, obs, args.steps)
        adv, ret = advantages(buf, valid, term, last_val, gamma=0.99, lam=0.95)
        update(agent, opt, buf, valid, adv, ret)
        mean_r = buf["rew"][valid].mean()
        print(f"iteration {it:3d}  mean agent reward per step {mean_r:8.4f}  "
              f"{time.perf_counter() - t0:6.1f} s", flush=True)
    test = dict(problem, hours="test")
    for controller in ("none", "voltvar-integral", Deterministic(agent)):
        d = gridrl.evaluate(test, controller, episodes=args.episodes, seed=1000)
        print(f"test days  {d['controller']:18s} reward {d['mean_episode_reward']:9.3f}  "
              f"violations {100 * d['violation_fraction']:6.2f}%  Q/S {d['mean_q_over_s']:+.4f}  "
              f"curtailment {100 * d['curtailment_fraction']:.2f}%")


if __name__ == "__main__":
    main()
