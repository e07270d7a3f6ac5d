"""The step benchmarks (``sac``, ``model``, ``rollout``): one line per step and precision, with its
GEMM floor (:mod:`primacy.bench.floor`) and, on CUDA, its rate from a CUDA graph."""

from __future__ import annotations

from collections.abc import Callable

import torch

from primacy.bench.common import rates
from primacy.bench.floor import floor_text, gemm_floor
from primacy.bench.model import model_step, rollout_step
from primacy.bench.sac import sac_step

__all__ = ["StepBench", "print_steps", "step_benches"]

StepBench = tuple[str, Callable[..., Callable[[], int]], str]
"""``(kind, make, what)``: ``make(precision, graphs=False)`` builds the step; ``what`` ends its line."""


def step_benches(names: list[str], dev: torch.device) -> list[StepBench]:
    """The step benchmarks of ``names`` in print order: SAC (3x256, then the paper code's 2x256), then
    the model and rollout steps of 7 x 4x400 ReLU and of 7 x 4x200 swish."""
    benches: list[StepBench] = []
    if "sac" in names:
        benches.append(("sac", lambda p, graphs=False: sac_step(dev, p, graphs),
                        "updates/s   (3x256 actor, fused twin 3x256 critics, batch 256)"))
        benches.append(("sac", lambda p, graphs=False: sac_step(dev, p, graphs, (256, 256)),
                        "updates/s   (2x256 actor and twin critics, batch 256: the paper code's SAC)"))
    for width, act in ((400, "relu"), (200, "swish")):
        if "model" in names:
            benches.append(("model", lambda p, graphs=False, w=width, a=act: model_step(dev, w, a, p, graphs),
                            f"steps/s     (7 x 4x{width} {act}, batch 256 per member)"))
        if "rollout" in names:
            benches.append(("rollout", lambda p, w=width, a=act: rollout_step(dev, w, a, p),
                            f"states/s    (100k states, 5 elites of 7 x 4x{width} {act})"))
    return benches


def print_steps(benches: list[StepBench], dev: torch.device, seconds: float, precisions: tuple[str, ...]) -> None:
    """One line per bench and precision (with its GEMM floor); on CUDA also its CUDA-graph rate."""
    for kind, make, what in benches:  # the precisions measured alternately, so their ratio is fair
        steps = {p: make(p) for p in precisions}
        graphed = {p: make(p, graphs=True) for p in precisions} if dev.type == "cuda" and kind != "rollout" else {}
        floors = {p: gemm_floor(steps[p], dev) for p in precisions} if kind != "rollout" else {}
        measured = rates({**steps, **{f"{p}+graph": fn for p, fn in graphed.items()},
                          **{f"{p} floor": replay for p, (replay, _) in floors.items()}}, seconds, dev)
        for p in precisions:
            line = f"{kind:8s}{f'[{p}]':7s}{measured[p]:10.{0 if kind == 'rollout' else 1}f} {what}"
            if p in floors:  # the floor timed in the same rounds as the step, so the VM's drift leaves the ratio
                line += floor_text(measured[p], {"floor_ms": 1e3 / measured[f"{p} floor"], **floors[p][1]})
            print(line)
            if p in graphed:
                g = measured[f"{p}+graph"]
                print(f"{kind:8s}{f'[{p}]':7s}{g:10.1f} {what.split('(')[0]}from a CUDA graph (cuda_graphs=true): "
                      f"{1e3 / g:.2f} ms each, {g / measured[p]:.2f}x the line above")
