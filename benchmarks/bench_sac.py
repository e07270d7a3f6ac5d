"""SAC update throughput on random data (Hopper sizes by default).

Usage:
    python benchmarks/bench_sac.py --threads 2 --updates 1000 --device cpu

Prints updates/s over the timed updates (after a warm-up). Denormals are flushed, as a
run does (REFERENCE.md §5: without it SAC slows down as weights settle).
"""

from __future__ import annotations

import argparse
import time

import torch

from primacy.agents.sac import SAC
from primacy.config import SACConfig


def _batch(n: int, obs_dim: int, act_dim: int, device: torch.device) -> dict[str, torch.Tensor]:
    return {
        "obs": torch.randn(n, obs_dim, device=device),
        "act": torch.rand(n, act_dim, device=device) * 2 - 1,
        "rew": torch.randn(n, device=device),
        "next_obs": torch.randn(n, obs_dim, device=device),
        "done": torch.rand(n, device=device) < 0.05,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2, help="torch intra-op threads")
    parser.add_argument("--updates", type=int, default=1000, help="timed updates")
    parser.add_argument("--warmup", type=int, default=50, help="untimed updates first")
    parser.add_argument("--device", default="cpu", help="cpu | cuda | cuda:N")
    parser.add_argument("--batch", type=int, default=None, help="batch size (default: SACConfig.batch_size)")
    parser.add_argument("--obs-dim", type=int, default=11)
    parser.add_argument("--act-dim", type=int, default=3)
    parser.add_argument("--no-flush-denormal", action="store_true", help="keep denormals (for comparison)")
    args = parser.parse_args()

    torch.set_num_threads(args.threads)
    torch.set_flush_denormal(not args.no_flush_denormal)
    torch.manual_seed(0)
    device = torch.device(args.device)
    cfg = SACConfig()
    agent = SAC(args.obs_dim, args.act_dim, cfg, target_entropy=-float(args.act_dim), device=device)
    # A pool of batches so the timing is not of one cached input.
    batch = cfg.batch_size if args.batch is None else args.batch
    pool = [_batch(batch, args.obs_dim, args.act_dim, device) for _ in range(8)]

    def run(n: int) -> dict[str, torch.Tensor]:
        out: dict[str, torch.Tensor] = {}
        for i in range(n):
            out = agent.update(pool[i % len(pool)])
        if device.type == "cuda":
            torch.cuda.synchronize(device)
        return out

    run(args.warmup)
    start = time.perf_counter()
    out = run(args.updates)
    elapsed = time.perf_counter() - start
    stats = " ".join(f"{k}={v.item():.3g}" for k, v in out.items())
    print(f"device={device} threads={args.threads} batch={batch} updates={args.updates}")
    print(f"{args.updates / elapsed:.1f} updates/s ({1e3 * elapsed / args.updates:.2f} ms/update)  {stats}")


if __name__ == "__main__":
    main()
