"""MBPO learns InvertedPendulum-v5 on CI-sized settings (`overlay=ci`, the demo's), through the real CLI.

With the world model reset (the demo) in every suite; without it behind ``slow`` (``make test-slow``). The
first 4,000 of the demo's 5,000 steps: seed 0 reaches 1000 at 3,000 either way (docs/results.md).
"""

import os
import subprocess
import sys

import pytest

from primacy.run.logger import read_metrics


@pytest.mark.parametrize("target", ["model", pytest.param("none", marks=pytest.mark.slow)])
def test_mbpo_learns_inverted_pendulum(tmp_path, target):
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    cmd = [sys.executable, "-m", "primacy.cli", "train", "mbpo", "env=InvertedPendulum-v5", "overlay=ci",
           f"reset.target={target}", "total_steps=4000", f"run.dir={tmp_path}", "run.threads=1",
           "run.tensorboard=false", "seed=0"]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, (out.stdout + out.stderr)[-2000:]
    rows = read_metrics(tmp_path / "metrics.csv")
    returns = [float(r["eval_return"]) for r in rows]
    assert returns[0] < 100, "the random initial policy should fail: the test must measure learning"
    assert max(returns) >= 900, (target, returns)
    assert len(rows) == 8 and int(rows[-1]["reset_count"]) == (3 if target == "model" else 0)  # every 1000, not at 4000
