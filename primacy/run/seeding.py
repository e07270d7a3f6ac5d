"""Seeds and random-number generators of one run, and their checkpointed state.

A run seeds Python's, NumPy's and torch's global generators from its seed and owns named
``torch.Generator`` streams (``main`` drives training; ``diag`` drives diagnostics, so
turning a diagnostic on or off leaves training unchanged). :class:`Seeds` saves and
restores all of them, so a resumed run draws the same numbers as one never interrupted.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from typing import Any

import numpy as np
import torch

from primacy.errors import ConfigError

__all__ = ["MAX_SEED", "Seeds", "init_per_seed", "same_but_seed"]

MAX_SEED = 2**32  # seeds are in [0, 2**32): NumPy's legacy seeding refuses anything else

_STREAM_OFFSETS = {"main": 0, "diag": 104_729}


class Seeds:
    """The global RNGs (seeded from ``seed``) and named generators on ``device``.

    Args:
        seed: the run's seed.
        device: where the generators live (draws happen there).
        streams: extra named streams and their seed offsets (``main`` and ``diag`` always exist).
    """

    def __init__(self, seed: int, device: torch.device, streams: dict[str, int] | None = None):
        random.seed(seed)
        np.random.seed(seed)
        torch.manual_seed(seed)
        offsets = {**_STREAM_OFFSETS, **(streams or {})}
        self.generators = {name: torch.Generator(device=device).manual_seed(seed + off)
                           for name, off in offsets.items()}

    def __getitem__(self, name: str) -> torch.Generator:
        return self.generators[name]

    def state_dict(self) -> dict[str, Any]:
        return {
            "generators": {k: g.get_state() for k, g in self.generators.items()},
            "torch": torch.get_rng_state(),
            "cuda": torch.cuda.get_rng_state_all() if torch.cuda.is_available() else [],
            "numpy": np.random.get_state(),
            "python": random.getstate(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        for k, g in self.generators.items():
            g.set_state(state["generators"][k].cpu())
        torch.set_rng_state(state["torch"].cpu())
        if state["cuda"]:
            torch.cuda.set_rng_state_all([t.cpu() for t in state["cuda"]])
        np.random.set_state(tuple(state["numpy"]))
        py = state["python"]
        random.setstate((py[0], tuple(py[1]), py[2]))


def init_per_seed(seeds: list[int], *inits: Callable[[int], None]) -> None:
    """Draw each seed's initial weights as its single run does: the global torch RNG seeded with the seed
    (as :class:`Seeds` seeds it), then each ``init(s)`` in the order the run builds those networks."""
    for s, seed in enumerate(seeds):
        torch.manual_seed(seed)
        for init in inits:
            init(s)


def same_but_seed(cfgs: list[Any]) -> None:
    """``ConfigError`` unless the configs of a run's seeds differ only in ``seed`` and ``run.*``."""
    def key(c: Any) -> Any:
        return {k: v for k, v in vars(c).items() if k not in ("seed", "run")}

    if any(key(c) != key(cfgs[0]) for c in cfgs[1:]):
        raise ConfigError("the seeds of a run must share one config (only seed and run.dir may differ)")
