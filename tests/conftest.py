import os

import pytest
import torch

# One thread per test process: the suite runs on 2-core machines, often beside other work.
torch.set_num_threads(1)
os.environ.setdefault("MUJOCO_GL", "egl")


@pytest.fixture
def generator() -> torch.Generator:
    return torch.Generator().manual_seed(0)
