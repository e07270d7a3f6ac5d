"""The floor of an update: its matrix multiplies alone, and how many ops it dispatches.

:func:`profile_step` records one call of a step (a SAC update, a model iteration) with the
profiler and keeps every outermost matrix multiply (``mm``, ``addmm``, ``bmm``, ``baddbmm``,
forward and backward) with its shapes and dtypes, and the number of ops the step dispatched
(outermost ``aten::`` ops on the CPU; kernels launched on CUDA). :func:`matmul_floor` times
those multiplies replayed back to back on fresh tensors of the same shapes and dtypes: the
time this machine needs for the step's arithmetic, with nothing else (no elementwise ops,
no optimizer, no Python). The ratio real step / floor says how much is left to win.
:func:`gemm_floor` gives both for a benchmark's step, and :func:`floor_text` prints them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch

from primacy.bench.common import rate, sync

__all__ = ["StepProfile", "floor_replay", "floor_text", "gemm_floor", "matmul_floor", "profile_step"]

MATMULS = ("aten::mm", "aten::addmm", "aten::bmm", "aten::baddbmm")

_DTYPES = {"float": torch.float32, "c10::BFloat16": torch.bfloat16, "c10::Half": torch.float16,
           "double": torch.float64}


@dataclass(frozen=True)
class StepProfile:
    """The matrix multiplies of one step (name, shapes, dtype) and its op count."""

    matmuls: list[tuple[str, list[list[int]], torch.dtype]]
    ops: int
    kernels: int

    @property
    def flops(self) -> float:
        """Multiply-adds × 2 of all the step's matrix multiplies."""
        total = 0.0
        for name, shapes, _ in self.matmuls:
            a, b = (shapes[1], shapes[2]) if name in ("aten::addmm", "aten::baddbmm") else (shapes[0], shapes[1])
            batch = a[0] if len(a) == 3 else 1
            total += 2.0 * batch * a[-2] * a[-1] * b[-1]
        return total


def _outermost(event) -> bool:
    parent = event.cpu_parent
    while parent is not None:
        if parent.name in MATMULS:
            return False
        parent = parent.cpu_parent
    return True


def profile_step(step: Callable[[], object], device: torch.device) -> StepProfile:
    """Profile one call of ``step`` (call it once before, so lazy state is built)."""
    from torch.profiler import ProfilerActivity, profile

    activities = [ProfilerActivity.CPU] + ([ProfilerActivity.CUDA] if device.type == "cuda" else [])
    with profile(activities=activities, record_shapes=True) as prof:
        step()
        sync(device)
    events = prof.events()
    matmuls = []
    for e in events:
        if e.name in MATMULS and _outermost(e):
            dtype = _DTYPES.get(next((d for d in e.input_dtypes if d), "float"), torch.float32)
            matmuls.append((e.name, [list(s) for s in e.input_shapes], dtype))
    ops = sum(1 for e in events if e.cpu_parent is None and e.name.startswith("aten::"))
    kernels = sum(len(e.kernels) for e in events) if device.type == "cuda" else 0
    return StepProfile(matmuls, ops, kernels)


def matmul_floor(profile: StepProfile, device: torch.device, seconds: float = 2.0) -> float:
    """Seconds per step of the step's matrix multiplies alone, replayed in order."""
    return 1.0 / rate(floor_replay(profile, device), seconds, device)


def floor_replay(profile: StepProfile, device: torch.device, items: int = 1) -> Callable[[], int]:
    """A call that replays the step's matrix multiplies once, in order, on fresh tensors of the
    same shapes and dtypes, and returns ``items`` (what the profiled step did), for :func:`rate`."""
    calls = []
    for name, shapes, dtype in profile.matmuls:
        args = [torch.randn(s, device=device, dtype=dtype) for s in shapes if s]
        fn = {"aten::mm": torch.mm, "aten::bmm": torch.bmm, "aten::addmm": torch.addmm,
              "aten::baddbmm": torch.baddbmm}[name]
        calls.append((fn, args[:3]))

    def replay() -> int:
        for fn, args in calls:
            fn(*args)
        return items

    return replay


def gemm_floor(ten: Callable[[], int], device: torch.device) -> tuple[Callable[[], int], dict[str, float]]:
    """The floor of ``ten`` (ten updates or steps): a replay of its matrix multiplies alone that
    counts ten items, to be timed beside the step itself, and per item its GFLOP and the ops it
    dispatches (CPU: outermost aten ops; CUDA: kernels)."""
    ten()
    prof = profile_step(ten, device)
    return floor_replay(prof, device, items=10), {"ops": prof.ops / 10, "kernels": prof.kernels / 10,
                                                  "gflop": prof.flops / 10 / 1e9}


def floor_text(items_per_s: float, floor: dict[str, float]) -> str:
    """The line under a step's rate ``items_per_s``: its ms each, the floor's ms (``floor_ms``) and their
    ratio, its GFLOP and ops (and kernels on CUDA), as :func:`gemm_floor` gives them."""
    ms = 1e3 / items_per_s
    kernels = f", {floor['kernels']:.0f} kernels" if floor["kernels"] else ""
    return (f"\n        {'':7s}{ms:10.2f} ms each; its matrix multiplies alone {floor['floor_ms']:.2f} ms "
            f"({ms / floor['floor_ms']:.2f}x the floor, {floor['gflop']:.2f} GFLOP); {floor['ops']:.0f} ops{kernels}")
