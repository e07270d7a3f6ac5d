"""Statistics of a report: final performance, bootstrap CIs over seeds, rliable aggregates.

Definitions (also in the report's header):

- **Final performance** of a run: the mean ``eval_return`` of its last ``K`` evaluations
  (``K = 5`` by default: the last 5,000 env steps at one evaluation per 1,000 steps, which
  smooths the evaluation noise of one checkpoint; a sweep preset may declare its own
  ``score_last``, e.g. 1 where its protocol scores the policy at the budget).
- **A setting's score on a task**: the mean final performance over its seeds, with a 95%
  **percentile bootstrap** CI over seeds (``resamples = 10,000``, resampling seeds with
  replacement, numpy generator seeded 0, so reports are reproducible).
- **Learning curves**: at each env step logged by every seed, the mean over seeds and the
  same percentile bootstrap band.
- **Aggregates over tasks** (rliable, Agarwal et al. 2021): IQM, median and mean of the
  normalised scores with stratified-bootstrap 95% CIs, and the probability of improvement
  between settings.
- **Few seeds** (below :data:`FEW_SEEDS`): a percentile bootstrap over n seeds is no 95% interval (over
  3 seeds it returns exactly [min, max], which covers about 75%), so a cell shows each seed's value
  and their range instead. Two settings run on the same seeds are compared on their paired
  differences: the mean, a Student-t 95% interval and two p values, the t test's and the exact
  sign-flip permutation test's (:func:`paired_test`). The smallest two-sided p a sign-flip test
  can reach over n pairs is ``2 / 2**n`` (0.25 at n = 3, 0.0625 at n = 5): below 6 pairs no
  difference can be significant at 5% by it. :func:`minimum_detectable_effect` is the effect a
  paired t test detects with 80% power at n.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["FEW_SEEDS", "PairedTest", "aggregate", "bootstrap_ci", "curve_band", "final_score", "iqm",
           "minimum_detectable_effect", "paired_test", "pair_fraction", "probability_of_improvement", "sign_flip_p",
           "t_interval"]

RESAMPLES = 10_000
FEW_SEEDS = 5
"""Below this many seeds a cell shows its seeds' values and range, not a bootstrap interval."""
_EXACT = 16  # sign-flip tests enumerate all 2**n flips up to this n, then draw 200,000 of them


def final_score(returns: Sequence[float], last: int = 5) -> float:
    """Mean of the last ``last`` evaluation returns of one run."""
    r = np.asarray(returns, dtype=float)
    if r.size == 0:
        return float("nan")
    return float(r[-last:].mean())


def bootstrap_ci(values: Sequence[float], resamples: int = RESAMPLES, conf: float = 0.95, seed: int = 0
                 ) -> tuple[float, float, float]:
    """``(mean, lo, hi)``: the mean of ``values`` (one per seed) and its percentile bootstrap CI."""
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return float("nan"), float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    means = v[rng.integers(0, v.size, size=(resamples, v.size))].mean(1)
    lo, hi = np.percentile(means, [100 * (1 - conf) / 2, 100 * (1 + conf) / 2])
    return float(v.mean()), float(lo), float(hi)


def curve_band(curves: np.ndarray, resamples: int = 2_000, conf: float = 0.95, seed: int = 0
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over seeds and pointwise percentile bootstrap band of ``curves`` ``[seeds, T]``."""
    c = np.asarray(curves, dtype=float)
    rng = np.random.default_rng(seed)
    means = c[rng.integers(0, c.shape[0], size=(resamples, c.shape[0]))].mean(1)
    lo, hi = np.percentile(means, [100 * (1 - conf) / 2, 100 * (1 + conf) / 2], axis=0)
    return c.mean(0), lo, hi


def iqm(scores: np.ndarray) -> float:
    """Interquartile mean: the mean of the middle 50% of all scores (runs × tasks, flattened)."""
    x = np.sort(np.asarray(scores, dtype=float).ravel())
    n = x.size
    cut = int(np.floor(n * 0.25))
    return float(x[cut: n - cut].mean())


def aggregate(scores: dict[str, np.ndarray], resamples: int = 2_000, seed: int = 0) -> dict[str, dict[str, tuple]]:
    """IQM, median and mean with stratified-bootstrap 95% CIs (rliable) per setting.

    Args:
        scores: setting → normalised final scores ``[runs, tasks]``.

    Returns:
        setting → ``{"IQM": (point, lo, hi), "Median": ..., "Mean": ...}``.
    """
    from rliable import library as rly
    from rliable import metrics

    def fn(x: np.ndarray) -> np.ndarray:
        return np.array([metrics.aggregate_iqm(x), metrics.aggregate_median(x), metrics.aggregate_mean(x)])

    np.random.seed(seed)  # rliable draws from numpy's global RNG
    points, cis = rly.get_interval_estimates(scores, fn, reps=resamples)
    names = ("IQM", "Median", "Mean")
    return {k: {n: (float(points[k][i]), float(cis[k][0, i]), float(cis[k][1, i])) for i, n in enumerate(names)}
            for k in scores}


def probability_of_improvement(x: np.ndarray, y: np.ndarray, resamples: int = 2_000, seed: int = 0
                               ) -> tuple[float, float, float]:
    """P(X > Y) over tasks (rliable), with its stratified-bootstrap 95% CI; ``x``, ``y`` ``[runs, tasks]``."""
    from rliable import library as rly
    from rliable import metrics

    np.random.seed(seed)
    points, cis = rly.get_interval_estimates({"p": (x, y)}, metrics.probability_of_improvement, reps=resamples)
    lo, hi = np.ravel(cis["p"])[:2]
    return float(np.ravel(points["p"])[0]), float(lo), float(hi)


def t_interval(values: Sequence[float], conf: float = 0.95) -> tuple[float, float, float]:
    """``(mean, lo, hi)``: the mean of ``values`` and its Student-t interval (``n - 1`` degrees of freedom);
    ``nan`` bounds below two values."""
    from scipy import stats

    v = np.asarray(values, dtype=float)
    if v.size < 2:
        return float(v.mean()) if v.size else float("nan"), float("nan"), float("nan")
    half = float(stats.t.ppf((1 + conf) / 2, v.size - 1)) * float(v.std(ddof=1)) / np.sqrt(v.size)
    return float(v.mean()), float(v.mean() - half), float(v.mean() + half)


def sign_flip_p(differences: Sequence[float], seed: int = 0) -> float:
    """Two-sided p of the exact sign-flip permutation test of mean zero for paired ``differences``: the share
    of the ``2**n`` sign assignments whose mean is at least as far from zero as the observed one (all of them
    up to n = 16, else 200,000 drawn with a numpy generator seeded ``seed``)."""
    d = np.asarray(differences, dtype=float)
    n = d.size
    if n == 0:
        return float("nan")
    if n <= _EXACT:
        signs = 1 - 2 * ((np.arange(2**n)[:, None] >> np.arange(n)) & 1)
    else:
        signs = np.random.default_rng(seed).choice([-1, 1], size=(200_000, n))
    observed = abs(d.mean())
    means = np.abs((signs * d).mean(1))
    return float(np.mean(means >= observed - 1e-12 * max(1.0, observed)))


def pair_fraction(x: Sequence[float], y: Sequence[float]) -> float:
    """The share of (run of X, run of Y) pairs in which X's score is above Y's, ties counting half: rliable's
    probability of improvement on one task, without an interval (over a few runs a bootstrap one is degenerate:
    every pair agreeing gives [1, 1])."""
    a, b = np.asarray(x, dtype=float)[:, None], np.asarray(y, dtype=float)[None, :]
    return float(np.mean((a > b) + 0.5 * (a == b)))


@dataclass(frozen=True)
class PairedTest:
    """Paired differences X − Y over the seeds both settings ran (see :func:`paired_test`)."""

    n: int
    mean: float
    lo: float  # Student-t 95% interval of the mean difference
    hi: float
    p_t: float  # two-sided paired t test
    p_exact: float  # two-sided exact sign-flip permutation test
    p_floor: float  # the smallest p the sign-flip test can give at this n: 2 / 2**n

    def text(self, fmt: str = ".0f") -> str:
        if self.n < 2:
            return f"{self.mean:+{fmt}}, n = {self.n} pair: no interval, no test"
        return (f"{self.mean:+{fmt}} (t 95%: {self.lo:+{fmt}}, {self.hi:+{fmt}}), n = {self.n} pairs, "
                f"p = {self.p_t:.2f} (t), {small_p(self.p_exact)} (sign-flip; its floor at n = {self.n}: "
                f"{small_p(self.p_floor)})")


def small_p(p: float) -> str:
    """A p value with three decimals, or two significant digits below 0.001 (2/2^15 is 6.1e-05, not "0.000")."""
    return f"{p:.3f}" if p >= 0.001 else f"{p:.1e}"


def paired_test(x: Sequence[float], y: Sequence[float]) -> PairedTest:
    """The paired comparison of ``x`` and ``y`` (one value per seed, in the same seed order)."""
    from scipy import stats

    d = np.asarray(x, dtype=float) - np.asarray(y, dtype=float)
    mean, lo, hi = t_interval(d)
    n = d.size
    if n < 2:
        p_t = float("nan")
    elif float(d.std(ddof=1)) == 0.0:
        p_t = 0.0 if mean != 0 else 1.0
    else:
        p_t = float(stats.ttest_1samp(d, 0.0).pvalue)
    return PairedTest(n, mean, lo, hi, p_t, sign_flip_p(d), 2.0 / 2**n if n else float("nan"))


def minimum_detectable_effect(sd: float, n: int, alpha: float = 0.05, power: float = 0.8) -> float:
    """The smallest true mean difference a two-sided paired t test at level ``alpha`` detects with probability
    ``power`` over ``n`` pairs whose differences have standard deviation ``sd`` (the normal-approximation
    formula with t quantiles: ``(t_{1-alpha/2} + t_{power}) · sd / sqrt(n)``, ``n - 1`` degrees of freedom)."""
    from scipy import stats

    if n < 2:
        return float("inf")
    df = n - 1
    return float((stats.t.ppf(1 - alpha / 2, df) + stats.t.ppf(power, df)) * sd / np.sqrt(n))
