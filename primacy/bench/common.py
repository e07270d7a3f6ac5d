"""What the benchmarks share: the Hopper sizes, timing (:func:`rate`, :func:`rates`), peak RSS and a quiet MBPO run."""

from __future__ import annotations

import resource
import statistics
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

import torch

from primacy.config import build_config
from primacy.run.rundir import RunDir

if TYPE_CHECKING:
    from primacy.mbpo.config import MBPOConfig
    from primacy.mbpo.loop import MBPO

__all__ = ["ACT", "BATCH", "OBS", "mbpo_run", "peak_rss_mb", "rate", "rates", "sync"]

OBS, ACT, BATCH = 11, 3, 256


def sync(device: torch.device) -> None:
    """Wait for the device's queued work (CUDA); nothing on the CPU."""
    if device.type == "cuda":
        torch.cuda.synchronize(device)


def rate(fn: Callable[[], int], seconds: float, device: torch.device) -> float:
    """Items per second of ``fn`` (returns items done) over about ``seconds``, after a warm-up call."""
    fn()
    sync(device)
    done, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        done += fn()
    sync(device)
    return done / (time.perf_counter() - start)


def rates(fns: dict[str, Callable[[], int]], seconds: float, device: torch.device, rounds: int = 3
          ) -> dict[str, float]:
    """Items per second of each of ``fns``, measured alternately: each is warmed up, then in each of
    ``rounds`` rounds every one runs about ``seconds / rounds``; each gets its median round.

    Measured one after the other, the first of two equal steps ran 1.7x slower on this VM (a
    cold start, the VM's drifting speed); alternating keeps that out of every ratio printed.
    """
    for fn in fns.values():
        rate(fn, min(0.5, seconds / 4), device)
    per: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(rounds):
        for k, fn in fns.items():
            per[k].append(rate(fn, seconds / rounds, device))
    return {k: statistics.median(v) for k, v in per.items()}


def peak_rss_mb() -> float:
    """This process's peak resident set size so far, in MB."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def mbpo_run(settings: list[str], tmp: str) -> tuple[MBPOConfig, MBPO]:
    """An MBPO run of ``settings`` in the run dir ``tmp``, started, quiet (no progress bar, TensorBoard
    or periodic checkpoints); the caller closes ``run.shell``."""
    from primacy.mbpo.loop import MBPO

    cfg = build_config("mbpo", [*settings, f"run.dir={tmp}", "run.progress=false", "run.tensorboard=false",
                                "run.checkpoint_every=0"])
    run = MBPO(cfg, RunDir(tmp))
    run.shell.start()
    return cfg, run
