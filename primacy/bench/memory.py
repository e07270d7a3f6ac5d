"""``primacy bench --only memory``: peak RSS of the Hopper and Humanoid presets once their buffers are
filled to capacity, and of Hopper at 10x model UTD with D_model taken through the last epochs of the
k schedule (each k increase resizes a full buffer) and checkpointed; each in a process of its own."""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time

import torch

from primacy.bench.common import mbpo_run, peak_rss_mb
from primacy.data.replay import ReplayBuffer

__all__ = ["bench_memory", "bench_memory_schedule", "print_memory"]


def _fill(buf: ReplayBuffer, rows: int) -> None:
    """Add ``rows`` transitions to ``buf`` in blocks (the way rollouts fill it), touching every page."""
    block = min(rows, 100_000)
    batch = {k: torch.ones((block, w) if w else (block,)) for k, w in buf.widths.items()}
    for start in range(0, rows, block):
        buf.add_batch({k: v[: min(block, rows - start)] for k, v in batch.items()})


class _Discard:
    """A file that drops what is written (a checkpoint's serialisation without the disk)."""

    def write(self, data: bytes) -> int:
        return len(memoryview(data))

    def flush(self) -> None:
        pass


def bench_memory(env: str) -> float:
    """Peak RSS (MB) of a preset's run with its buffers filled to physical capacity."""
    with tempfile.TemporaryDirectory() as tmp:
        _, run = mbpo_run([f"env={env}", "device=cpu"], tmp)
        for buf in (run.model_buffer, run.learner.env_buffer):
            _fill(buf, buf.max_capacity)
        run.shell.close()
        return peak_rss_mb()


def bench_memory_schedule(env: str = "Hopper-v5", utd_mult: float = 10.0, lengths: tuple[int, ...] = (13, 14, 15)
                          ) -> dict[str, float]:
    """Peak RSS (MB) of D_model driven through the last epochs of the k schedule at ``utd_mult``× model UTD.

    The run's own buffer and resize rule: each epoch sets D_model's capacity for its k and
    fills it with that epoch's rollout events (k steps of the event's start states each;
    constant transitions instead of model predictions, no branch terminates), so every k
    increase moves a full buffer. Then D_model is serialised as a checkpoint (to nowhere).
    """
    from primacy.mbpo.rollout import events_per_epoch, model_buffer_capacity, rollout_batch

    with tempfile.TemporaryDirectory() as tmp:
        cfg, run = mbpo_run([f"env={env}", "device=cpu", f"model.utd_mult={utd_mult}"], tmp)
        buf, every = run.model_buffer, run.cadence.rollout.every
        base = peak_rss_mb()
        start = time.perf_counter()
        for k in lengths:
            buf.set_capacity(model_buffer_capacity(k, cfg.rollout, every))
            _fill(buf, events_per_epoch(cfg.rollout, every) * k * rollout_batch(cfg.rollout, every))
        filled = peak_rss_mb()
        torch.save(buf.state_dict(), _Discard())
        seconds = time.perf_counter() - start
        out = {"d_model_mb": buf.capacity * 4 * sum(max(w, 1) for w in buf.widths.values()) / 2**20,
               "rows": float(buf.capacity), "before_mb": base, "filled_mb": filled, "peak_mb": peak_rss_mb(),
               "seconds": seconds}
        run.shell.close()
        return out


def print_memory() -> None:
    """The memory lines: each measurement in a fresh process, so each peak is its own."""
    for env in ("Hopper-v5", "Humanoid-v5"):
        code = f"from primacy.bench.memory import bench_memory; print(bench_memory({env!r}))"
        mb = float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                  check=True).stdout.split()[-1])
        print(f"memory   {mb:10.0f} MB peak RSS ({env} preset, buffers filled)")
    code = "import json, primacy.bench.memory as b; print(json.dumps(b.bench_memory_schedule()))"
    r = json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                  check=True).stdout.splitlines()[-1])
    print(f"memory   {r['peak_mb']:10.0f} MB peak RSS (Hopper-v5 at 10x model UTD, D_model through k = 13, 14, 15 "
          f"and checkpointed: {r['d_model_mb']:.0f} MB of {r['rows']:,.0f} transitions at k = 15; "
          f"{r['before_mb']:.0f} MB before, {r['filled_mb']:.0f} MB filled; {r['seconds']:.0f} s)")
