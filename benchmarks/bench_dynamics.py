"""Throughput of the MBPO dynamics ensemble: train steps/s and rollout states/s (Hopper sizes).

Usage: ``python benchmarks/bench_dynamics.py [--threads 2] [--steps 300]``. Times the
minibatch loop of :func:`primacy.mbpo.dynamics.train_ensemble` itself (own minibatch per
member, NLL + log-variance bounds, fused Adam with the per-layer decay) for 7 members
of 4x200 and 4x400 swish, batch 256, and :meth:`ProbabilisticEnsemble.step` on 100,000
states. Prints the median over chunks of 50 steps (and the best chunk, which is what an
idle machine gives when other work shares the cores). Throughput is measured here, never
asserted by tests (DESIGN.md).
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch

from primacy.config import DynamicsConfig
from primacy.mbpo.dynamics import ProbabilisticEnsemble, _train_epoch, make_optimizer

OBS, ACT = 11, 3  # Hopper


def bench_train(width: int, steps: int, batch: int, n: int = 50_000) -> tuple[float, float]:
    cfg = DynamicsConfig(members=7, hidden=[width] * 4, act="swish", batch_size=batch)
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    opt = make_optimizer(model, cfg)
    x, y = torch.randn(n, OBS + ACT), torch.randn(n, 1 + OBS)
    chunk = 50

    def run(k: int) -> None:  # k minibatch steps of the real training loop
        _train_epoch(model, opt, x, y, torch.randint(n, (cfg.members, k * batch)), cfg, -1)

    run(20)
    rates = []
    for done in range(0, steps, chunk):
        k = min(chunk, steps - done)
        start = time.perf_counter()
        run(k)
        rates.append(k / (time.perf_counter() - start))
    return statistics.median(rates), max(rates)


def bench_step(states: int, repeats: int) -> tuple[float, float]:
    cfg = DynamicsConfig(members=7, elites=5, hidden=[200] * 4, act="swish")
    model = ProbabilisticEnsemble(OBS, ACT, cfg)
    obs, act, gen = torch.randn(states, OBS), torch.randn(states, ACT), torch.Generator().manual_seed(0)
    model.step(obs, act, gen)
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        model.step(obs, act, gen)
        rates.append(states / (time.perf_counter() - start))
    return statistics.median(rates), max(rates)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--steps", type=int, default=300, help="timed train steps per size")
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--states", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=10, help="timed rollout steps")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.set_flush_denormal(True)
    torch.manual_seed(0)
    print(f"torch {torch.__version__}, {args.threads} thread(s)")
    for width in (200, 400):
        med, best = bench_train(width, args.steps, args.batch)
        print(f"train 7x(4x{width}) swish, batch {args.batch}: {med:.1f} steps/s (best chunk {best:.1f})")
    med, best = bench_step(args.states, args.repeats)
    print(f"rollout step, {args.states} states, 5 elites of 7x(4x200): {med:,.0f} states/s (best {best:,.0f})")


if __name__ == "__main__":
    main()
