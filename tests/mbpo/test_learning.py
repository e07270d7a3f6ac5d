"""MBPO learns InvertedPendulum-v5 on CI-sized settings, with and without model reset.

Both runs go in parallel, one torch thread each, through the real CLI.
"""

import os
import subprocess
import sys

from primacy.run.logger import read_metrics


def test_mbpo_learns_inverted_pendulum_with_and_without_model_reset(tmp_path):
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    procs = {}
    for target in ("none", "model"):
        cmd = [sys.executable, "-m", "primacy.cli", "train", "mbpo", "env=InvertedPendulum-v5", "overlay=ci",
               f"reset.target={target}", f"run.dir={tmp_path / target}", "run.threads=1", "seed=0"]
        procs[target] = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    for target, proc in procs.items():
        out, _ = proc.communicate(timeout=900)
        assert proc.returncode == 0, out[-2000:]
        rows = read_metrics(tmp_path / target / "metrics.csv")
        returns = [float(r["eval_return"]) for r in rows]
        assert max(returns) >= 900, (target, returns)
        if target == "model":
            assert int(rows[-1]["reset_count"]) == 5  # every 1000 env steps
