"""Dynamics-ensemble throughput (Hopper sizes): a shortcut for ``primacy bench --only model rollout``.

Training steps/s of 7 × 4×400 ReLU and 7 × 4×200 swish (the real training epoch), and
rollout states/s for 100,000 states, in fp32 and bf16.
Usage: ``python benchmarks/bench_dynamics.py [--threads 2] [--seconds 5] [--device cpu]``.
"""

from __future__ import annotations

import argparse

from primacy.bench import run_benchmarks

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--device", default="cpu")
    args = parser.parse_args()
    run_benchmarks(["model", "rollout"], threads=args.threads, device=args.device, seconds=args.seconds)
