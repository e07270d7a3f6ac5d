"""Seeds and random-number generators of one run, and their checkpointed state.

A run seeds Python's, NumPy's and torch's global generators from its seed and owns named
``torch.Generator`` streams (``main`` drives training; ``diag`` drives diagnostics, so
turning a diagnostic on or off leaves training unchanged). :class:`Seeds` saves and
restores all of them, so a resumed run draws the same numbers as one never interrupted.
"""

from __future__ import annotations

import random
from typing import Any

import numpy as np
import torch

__all__ = ["MAX_SEED", "Seeds"]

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
