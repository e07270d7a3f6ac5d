"""``primacy bench``: throughput of the parts of MBPO and of the full loop.

Measures (Hopper sizes: obs 11, act 3, batch 256), each for about ``seconds``:
- ``sac``: SAC updates/s (3×256 actor, fused twin 3×256 critics);
- ``model``: ensemble training steps/s, 7×(4×400) ReLU (paper) and 7×(4×200) swish (official);
- beside both, the floor: the step's matrix multiplies alone at the same shapes and precision,
  and the ops it dispatches per step (:mod:`primacy.bench.floor`);
- ``rollout``: model rollout states/s (100,000 states, one elite each, 7×(4×400));
- ``loop``: the Hopper preset's real loop over its first two model intervals after warm-up
  (two model trainings, two rollout events, 20 SAC updates per step), each precision in a
  process of its own: env steps/s, the SAC update and the model iteration as they cost in
  the loop (first training apart), a rollout event per 100k states, peak RSS and where the
  time goes, as one table;
- ``eager``: the same SAC update and ensemble step written as plain PyTorch
  (:mod:`primacy.bench.eager`), so the speed-up over eager is read on the same machine;
- ``dreamer``: DreamerV2 world-model updates/s and actor-critic updates/s at the DMC and
  Atari presets' sizes (and DMC with ``overlay=official_dmc``), and env agent steps/s with
  rendering (DMC walker-walk from pixels, fast and default render settings; Atari Pong);
- ``seeds``: aggregate env steps/s of SAC alone with 1, 2 and 5 seeds in one process (the seed
  axis) against as many single-seed processes side by side (:mod:`primacy.bench.seeds`);
- ``memory``: peak RSS of the Hopper and Humanoid presets once their buffers are filled to
  capacity, and of Hopper at 10× model UTD with D_model taken through the last epochs of
  the k schedule (each k increase resizes a full buffer) and checkpointed.

fp32 and bf16 of one benchmark, and an eager baseline and the tuned step, are measured
alternately in rounds (:func:`primacy.bench.common.rates`): one after the other, the first
measurement of a process ran up to 1.7x slower than the same step measured later.

One module per group (``sac``, ``model`` with the rollout step, ``loop``, ``eager``, ``memory``,
``dreamer``, ``seeds``; ``floor`` and ``common`` shared, ``steps`` prints the step lines), built
on the algorithms' public functions only (``tests/bench/test_public_only.py`` enforces it).

Throughput is measured here, never asserted by tests (DESIGN.md). Numbers depend on the
machine and on what else runs on it: bench on an otherwise idle machine.
"""

from __future__ import annotations

import torch

from primacy.bench.dreamer import print_dreamer
from primacy.bench.eager import print_eager
from primacy.bench.loop import print_loop
from primacy.bench.memory import print_memory
from primacy.bench.seeds import bench_seeds, seeds_table
from primacy.bench.steps import print_steps, step_benches
from primacy.nn.ensemble import fast_bf16

__all__ = ["BENCHMARKS", "bench_precisions", "run_benchmarks"]

BENCHMARKS = ("sac", "model", "rollout", "loop", "eager", "memory", "dreamer", "seeds")


def bench_precisions(dev: torch.device, asked: tuple[str, ...] | None) -> tuple[tuple[str, ...], str | None]:
    """The precisions to time: ``asked``, else fp32 and, where the device has fast bf16 matmuls
    (:func:`~primacy.nn.ensemble.fast_bf16`), bf16; with the line that says why bf16 was left out."""
    if asked:
        return asked, None
    if fast_bf16(dev.type):
        return ("fp32", "bf16"), None
    return ("fp32",), (f"bf16 columns skipped: this {dev.type} has no fast bf16 matmuls (AMX, AVX512-BF16 or an "
                       "Ampere+ GPU), where bf16 emulated runs many times slower; --precision fp32 bf16 times them")


def run_benchmarks(only: list[str] | None, threads: int = 0, device: str = "cpu", seconds: float = 5.0,
                   precisions: tuple[str, ...] | None = None, loop_settings: tuple[str, ...] = ()) -> None:
    """Print the benchmarks named in ``only`` (default: all but memory), in each precision (default: fp32,
    and bf16 where the device has fast bf16, :func:`bench_precisions`); ``loop_settings``: MBPO settings
    the loop benchmark runs with on top of the Hopper preset."""
    if threads > 0:
        torch.set_num_threads(threads)
    torch.set_flush_denormal(True)
    dev = torch.device(device)
    names = only or ["sac", "model", "rollout", "loop"]
    precisions, skipped = bench_precisions(dev, precisions)
    print(f"torch {torch.__version__} | device {dev} | threads {torch.get_num_threads()}")
    if skipped:
        print(skipped)
    print_steps(step_benches(names, dev), dev, seconds, precisions)
    if "eager" in names:
        print_eager(dev, seconds)
    if "loop" in names:
        print_loop(dev, precisions, loop_settings)
    if "dreamer" in names:
        print_dreamer(dev, seconds, precisions)
    if "seeds" in names:
        print(seeds_table(bench_seeds(torch.get_num_threads(), str(dev), seconds), torch.get_num_threads()))
    if "memory" in names:
        print_memory()
