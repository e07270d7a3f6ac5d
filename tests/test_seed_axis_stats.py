"""Seeds trained on a seed axis learn as single runs do, in distribution (issue 12), on InvertedPendulum.

Five seeds in one process against the same five seeds as five single runs, one thread each,
through the CLI, for SAC alone (the CI overlay: 5,000 env steps, 64x64, UTD 4) and for MBPO with
model resets (the CI overlay: 5,000 env steps, 5 x 3x128 model, SAC 64x64 at UTD 5; the demo's
settings). Per run the statistic
is the area under the learning curve (the mean of its ten evaluations). The test is an exact
two-sided permutation test of the difference of the two groups' means over all 252 ways of
splitting the ten runs in two: the seed axis is refused when fewer than 5% of the splits give a
difference at least as large as the observed one. Both groups must also learn (at least three of
their five runs reach 900), so a seed axis that learns nothing cannot pass by matching a failing
reference. Seen (2026-12-16): SAC AUC 456.0 on the seed axis against 454.0 single, p = 0.93, every
run reaches 1000; MBPO 480.3 against 364.7, p = 0.31, all five seed-axis runs and four of the single
runs reach 1000 (single seed 4 stays below 200 in 5,000 steps).
"""

import itertools
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from primacy.run.logger import read_metrics

SEEDS = [0, 1, 2, 3, 4]
SETTINGS = ["env=InvertedPendulum-v5", "overlay=ci", "run.threads=1", "run.tensorboard=false"]
ALGOS = {"sac": [], "mbpo": ["reset.target=model"]}


def _cli(args: list[str]) -> None:
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    out = subprocess.run([sys.executable, "-m", "primacy.cli", "train", *args, *SETTINGS], env=env,
                         capture_output=True, text=True, timeout=5400)
    assert out.returncode == 0, out.stderr[-2000:]


def _returns(run_dir) -> np.ndarray:
    return np.array([float(r["eval_return"]) for r in read_metrics(run_dir / "metrics.csv")])


def permutation_p(a: np.ndarray, b: np.ndarray) -> float:
    """Exact two-sided permutation p-value of ``mean(a) - mean(b)``."""
    pooled, n = np.concatenate([a, b]), len(a)
    observed = abs(a.mean() - b.mean())
    diffs = []
    for idx in itertools.combinations(range(len(pooled)), n):
        mask = np.zeros(len(pooled), dtype=bool)
        mask[list(idx)] = True
        diffs.append(abs(pooled[mask].mean() - pooled[~mask].mean()))
    return float(np.mean(np.array(diffs) >= observed - 1e-9))


def test_permutation_p_value():
    assert permutation_p(np.array([1.0, 2, 3]), np.array([1.0, 2, 3])) == 1.0
    assert permutation_p(np.array([10.0, 11, 12, 13, 14]), np.zeros(5)) == pytest.approx(2 / 252)


@pytest.mark.slow
@pytest.mark.parametrize("algo", list(ALGOS))
def test_seed_axis_runs_learn_as_single_runs(tmp_path, algo):
    head = [algo, *ALGOS[algo]]
    jobs = [[*head, f"seeds={','.join(map(str, SEEDS))}", f"run.dir={tmp_path}/axis/s{{seed}}"]]
    jobs += [[*head, f"seed={s}", f"run.dir={tmp_path}/single/s{s}"] for s in SEEDS]
    with ThreadPoolExecutor(2) as pool:
        list(pool.map(_cli, jobs))
    axis = [_returns(tmp_path / "axis" / f"s{s}") for s in SEEDS]
    single = [_returns(tmp_path / "single" / f"s{s}") for s in SEEDS]
    auc_axis, auc_single = np.array([r.mean() for r in axis]), np.array([r.mean() for r in single])
    p = permutation_p(auc_axis, auc_single)
    print(f"{algo}: AUC seed axis {np.round(auc_axis, 1)} mean {auc_axis.mean():.1f}; single {np.round(auc_single, 1)} "
          f"mean {auc_single.mean():.1f}; permutation p = {p:.3f}")
    assert all(len(r) == 10 for r in axis + single)
    assert sum(r.max() >= 900 for r in axis) >= 3 and sum(r.max() >= 900 for r in single) >= 3, (axis, single)
    assert p >= 0.05, (auc_axis, auc_single, p)
