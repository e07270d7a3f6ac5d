"""DreamerV2 learns a real DMC task: cartpole-balance from state vectors (slow: `make test-slow`).

Real dm_control physics, action repeat 2, 1,000-frame episodes; a small RSSM (deter 64, 16×16
latents), batches of 16×32, one update per 2 agent steps. Two seeds run side by side, one torch
thread each, through the CLI (about 40 minutes on 2 idle cores).

Measured at these settings (agent steps: return, 2 evaluation episodes):
- random actions (the prefill's evaluations, seeds 0-4): 140-360, mean about 250;
- seed 0 (the seed the settings were chosen on): 7k 579, 10k 657, 14k 726;
- seeds 1 and 2 (not tuned to), the ones this test runs:
  seed 1: 7k 354, 10k 656, 13k 620, 14k 555, 15k 653, 16k 772 (last three: mean 660);
  seed 2: 7k 335, 10k 448, 13k 471, 14k 761, 15k 675, 16k 510 (last three: mean 649).
The threshold, 450 on the mean of the last three evaluations, is 1.8x the random mean and about
200 below both seeds.
"""

import os
import subprocess
import sys

import pytest

from primacy.run.logger import read_metrics

SETTINGS = ["env=dmc/cartpole-balance", "obs=state", "overlay=tiny", "total_steps=16000", "prefill=1000",
            "pretrain=50", "batch_size=16", "batch_length=32", "train_every=2", "model.deter=64", "model.hidden=64",
            "model.stoch=16", "model.classes=16", "model.mlp_units=128", "model.lr=6e-4", "behaviour.units=128",
            "behaviour.horizon=15", "behaviour.actor_lr=1e-4", "behaviour.critic_lr=2e-4", "eval.every=1000",
            "eval.episodes=2", "run.tensorboard=false", "run.progress=false", "run.threads=1"]


@pytest.mark.slow
def test_dreamer_learns_cartpole_balance_from_state(tmp_path):
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    procs = {seed: subprocess.Popen([sys.executable, "-m", "primacy.cli", "train", "dreamer", *SETTINGS,
                                     f"seed={seed}", f"run.dir={tmp_path / str(seed)}"], env=env,
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
             for seed in (1, 2)}
    for seed, proc in procs.items():
        out, _ = proc.communicate(timeout=4 * 3600)
        assert proc.returncode == 0, out[-2000:]
        returns = [float(r["eval_return"]) for r in read_metrics(tmp_path / str(seed) / "metrics.csv")]
        assert len(returns) == 16
        final = sum(returns[-3:]) / 3  # the last three evaluations: 14k, 15k, 16k agent steps
        assert final >= THRESHOLD, (seed, returns)


THRESHOLD = 450.0  # random actions: about 250, at most 362 seen; seeds 1 and 2 gave 660 and 649
