"""SAC update throughput (Hopper sizes): a shortcut for ``primacy bench --only sac``.

Usage: ``python benchmarks/bench_sac.py [--threads 2] [--seconds 5] [--device cpu]``.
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
    run_benchmarks(["sac"], threads=args.threads, device=args.device, seconds=args.seconds)
