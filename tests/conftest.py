import os

import numpy as np
import pytest
import torch

# One thread per test process: the suite runs on 2-core machines, often beside other work.
torch.set_num_threads(1)
os.environ.setdefault("MUJOCO_GL", "egl")


@pytest.fixture
def generator() -> torch.Generator:
    return torch.Generator().manual_seed(0)


def _assert_same(x, y, where: str) -> None:
    if isinstance(x, dict):
        assert isinstance(y, dict) and x.keys() == y.keys(), where
        for k in x:
            _assert_same(x[k], y[k], f"{where}.{k}")
    elif isinstance(x, torch.Tensor):
        assert x.shape == y.shape and x.dtype == y.dtype and torch.equal(x, y), where
    elif isinstance(x, np.ndarray):
        assert np.array_equal(x, y), where
    elif isinstance(x, list | tuple):
        assert len(x) == len(y), where
        for i, (a, b) in enumerate(zip(x, y, strict=True)):
            _assert_same(a, b, f"{where}[{i}]")
    else:
        assert x == y, where


@pytest.fixture
def assert_same_state():
    """``assert_same_state(a, b, where="")``: nested state dicts equal bit for bit (tensors: shape, dtype, values)."""
    return lambda a, b, where="": _assert_same(a, b, where)


@pytest.fixture
def crash_at(monkeypatch):
    """``crash_at(step)``: the next MBPO or SAC run stops with ``KeyboardInterrupt`` in its first agent update
    at or after env step ``step`` (the launcher turns it into ``Interrupted``); ``monkeypatch.undo()`` ends it."""
    from primacy.agents.offpolicy import OffPolicyLearner

    original = OffPolicyLearner.update

    def arm(step: int) -> None:
        def crash(self, n, batches=None):
            if self.shells[0].step >= step:
                raise KeyboardInterrupt
            return original(self, n, batches)

        monkeypatch.setattr(OffPolicyLearner, "update", crash)

    return arm
