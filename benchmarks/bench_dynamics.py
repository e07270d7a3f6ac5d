"""Throughput of the MBPO dynamics ensemble: train steps/s and rollout states/s (Hopper sizes).

Usage: ``python benchmarks/bench_dynamics.py [--threads 2] [--steps 300]``. Runs one
training step exactly as :func:`primacy.mbpo.dynamics.train_ensemble` does (own minibatch
per member, NLL + per-layer weight decay + log-variance bounds, fused Adam) for 7 members
of 4x200 and 4x400 swish, batch 256, and :meth:`ProbabilisticEnsemble.step` on 100,000
states. Throughput is measured here, never asserted by tests (DESIGN.md).
"""

from __future__ import annotations

import argparse
import time

import torch

from primacy.config import DynamicsConfig
from primacy.mbpo.dynamics import ProbabilisticEnsemble, gaussian_nll, make_optimizer, weight_decay_loss

OBS, ACT = 11, 3  # Hopper


def bench_train(width: int, steps: int, batch: int, n: int = 50_000) -> float:
    cfg = DynamicsConfig(members=7, hidden=[width] * 4, act="swish", batch_size=batch)
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    opt = make_optimizer(model, cfg)
    x, y = torch.randn(n, OBS + ACT), torch.randn(n, 1 + OBS)
    rows = torch.randint(n, (steps + 20, cfg.members, batch))

    def one(i: int) -> None:
        mean, logvar = model.predict(x[rows[i]])
        bounds = model.max_logvar.sum() - model.min_logvar.sum()
        loss = gaussian_nll(mean, logvar, y[rows[i]]) + weight_decay_loss(model, cfg.weight_decay)
        loss = loss + cfg.logvar_bound_coef * bounds
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()

    for i in range(20):
        one(steps + i)
    start = time.perf_counter()
    for i in range(steps):
        one(i)
    return steps / (time.perf_counter() - start)


def bench_step(states: int, repeats: int) -> float:
    cfg = DynamicsConfig(members=7, elites=5, hidden=[200] * 4, act="swish")
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    obs, act, gen = torch.randn(states, OBS), torch.randn(states, ACT), torch.Generator().manual_seed(0)
    model.step(obs, act, gen)
    start = time.perf_counter()
    for _ in range(repeats):
        model.step(obs, act, gen)
    return states * repeats / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--steps", type=int, default=300, help="timed train steps per size")
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--states", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=5, help="timed rollout steps")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.set_flush_denormal(True)
    torch.manual_seed(0)
    print(f"torch {torch.__version__}, {args.threads} thread(s)")
    for width in (200, 400):
        rate = bench_train(width, args.steps, args.batch)
        print(f"train 7x(4x{width}) swish, batch {args.batch}: {rate:.1f} steps/s")
    rate = bench_step(args.states, args.repeats)
    print(f"rollout step, {args.states} states, 5 elites of 7x(4x200): {rate:,.0f} states/s")


if __name__ == "__main__":
    main()
