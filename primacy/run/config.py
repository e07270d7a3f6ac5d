"""Settings every run has, whatever the algorithm: its seed, device, budget and run directory."""

from __future__ import annotations

import os
from dataclasses import dataclass
from enum import Enum

from primacy.fields import at_least, need, positive, setting
from primacy.run.seeding import MAX_SEED

__all__ = ["Device", "RunConfig", "RunSettings"]


class Device(str, Enum):
    auto = "auto"
    cpu = "cpu"
    cuda = "cuda"


@dataclass(frozen=True)
class RunConfig:
    """Run directory, logging and checkpoints (``run.*``)."""

    dir: str = setting("", "run directory; empty = runs/<algo>-<env>-s<seed>-<timestamp>")
    checkpoint_every: int = setting(10_000, "env steps between checkpoints (atomic); 0 = only at the end")
    threads: int = setting(0, "torch CPU threads; 0 = all cores")
    progress: bool = setting(True, "show a progress bar with env steps/s and ETA")
    tensorboard: bool = setting(True, "write TensorBoard events under events/")

    def __post_init__(self) -> None:
        at_least("run.checkpoint_every", self.checkpoint_every, 0)
        at_least("run.threads", self.threads, 0)
        cores = os.cpu_count() or 1
        need(self.threads <= cores, f"run.threads={self.threads} is more than this machine's {cores} cores "
                                    "(0 = all cores)")


@dataclass(frozen=True)
class RunSettings:
    """The top of every algorithm's config: env, seed, device and budget."""

    env: str = setting("InvertedPendulum-v5", "environment id")
    seed: int = setting(0, f"seed of everything (env, networks, buffers), in [0, {MAX_SEED})")
    device: Device = setting(Device.auto, "cpu | cuda | auto (CUDA when available)")
    total_steps: int = setting(15_000, "env steps of the run")

    def __post_init__(self) -> None:
        need(0 <= self.seed < MAX_SEED, f"seed must be in [0, 2**32), got {self.seed}")
        positive("total_steps", self.total_steps)
