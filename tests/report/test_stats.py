"""Report statistics against hand computations and against rliable on the same data."""

import numpy as np
import pytest

from primacy.report.paper import human_normalised, paper_cell, paper_cells
from primacy.report.stats import aggregate, bootstrap_ci, curve_band, final_score, iqm


def test_final_score_is_the_mean_of_the_last_k_evaluations():
    assert final_score([0, 10, 20, 30, 40, 50], last=3) == 40.0
    assert final_score([7.0], last=5) == 7.0


def test_bootstrap_ci_matches_the_exact_distribution():
    # Means of 5 draws from [0, 0, 0, 0, 10] are 2k with k ~ Binomial(5, 0.2):
    # P(k = 0) = 0.328 > 2.5%, P(k <= 3) = 0.9933 > 97.5% > P(k <= 2) = 0.942 -> CI (0, 6).
    assert bootstrap_ci([0, 0, 0, 0, 10]) == (2.0, 0.0, 6.0)
    assert bootstrap_ci([3.0, 3.0, 3.0]) == (3.0, 3.0, 3.0)
    assert bootstrap_ci([1.0, 2.0]) == bootstrap_ci([1.0, 2.0])  # seeded: reproducible


def test_curve_band_is_pointwise():
    mean, lo, hi = curve_band(np.array([[0.0, 1.0], [0.0, 3.0]]))
    assert mean.tolist() == [0.0, 2.0] and lo[0] == hi[0] == 0.0 and lo[1] == 1.0 and hi[1] == 3.0


def test_iqm_by_hand_and_against_rliable():
    from rliable import metrics

    assert iqm(np.arange(1, 9)) == 4.5  # middle 50% of 1..8 is 3, 4, 5, 6
    x = np.random.default_rng(3).normal(size=(8, 5))
    assert iqm(x) == pytest.approx(metrics.aggregate_iqm(x))
    out = aggregate({"a": x, "b": x + 1.0}, resamples=500)
    assert out["a"]["IQM"][0] == pytest.approx(iqm(x))
    assert out["b"]["Mean"][0] == pytest.approx(x.mean() + 1.0)
    assert out["a"]["Median"][0] == pytest.approx(np.median(x.mean(0)))  # rliable: median of per-task means
    for name in ("IQM", "Median", "Mean"):
        p, lo, hi = out["a"][name]
        assert lo <= p <= hi


def test_paper_cells_are_transcribed():
    cells = paper_cells()
    assert len(cells) == 164  # Table 9: 32, 11: 32, 12: 16, 13: 20, 14: 64
    c = paper_cell("12", "Humanoid-v5", {"group": "reset", "reset.layers": "random:2"})
    assert (c["mean"], c["lo"], c["hi"]) == (2145.0, 2017.0, 2318.0)
    c = paper_cell("9", "Hopper-v5", {"group": "mbpo", "model.utd_mult": "10", "reset.target": "model"})
    assert (c["mean"], c["lo"], c["hi"], c["bold"]) == (3123.0, 3024.0, 3361.0, True)
    c = paper_cell("14", "Walker2d-v5", {"group": "reset", "model.utd_mult": "2", "reset.interval": "50000"})
    assert (c["mean"], c["lo"], c["hi"]) == (3712.0, 3411.0, 4012.0)
    assert paper_cell("11", "Hopper-v5", {"model.members+model.elites": "3+3", "reset.target": "model"})["mean"] == 3623
    assert paper_cell("9", "Ant-v5", {"model.utd_mult": "1", "reset.target": "none"}) is None


def test_human_normalised_atari_scores():
    assert human_normalised("ALE/Pong-v5", 14.6) == pytest.approx(1.0)
    assert human_normalised("Breakout", 1.7) == pytest.approx(0.0)
    assert human_normalised("Hopper-v5", 100.0) is None


def test_a_bootstrap_over_three_seeds_is_the_range_so_a_cell_shows_the_seeds():
    """Over 3 seeds the percentile bootstrap returns exactly [min, max] (an all-equal resample has probability
    1/27 > 2.5%): no 95% interval. A cell below FEW_SEEDS seeds shows each value and the range, with n."""
    from primacy.report.tables import Cell

    values = [250.0, 301.0, 385.0]
    mean, lo, hi = bootstrap_ci(values)
    assert (lo, hi) == (250.0, 385.0)
    few = Cell(mean, lo, hi, 3, values=tuple(values)).text()
    assert few == "312 [250–385] n=3: 250 / 301 / 385" and "(" not in few
    assert Cell(301.0, 301.0, 301.0, 1, values=(301.0,)).text() == "301 n=1"  # one seed: no range to show
    five = [250.0, 301.0, 385.0, 280.0, 330.0]
    m5, lo5, hi5 = bootstrap_ci(five)
    assert lo5 > min(five) and hi5 < max(five)  # from 5 seeds the bootstrap is an interval, not the range
    assert Cell(m5, lo5, hi5, 5, values=tuple(five)).text() == f"{m5:.0f} ({lo5:.0f}, {hi5:.0f}) n=5"


def test_the_paired_test_is_scipys_t_test_and_an_exact_sign_flip_test():
    from scipy import stats

    from primacy.report.stats import paired_test, sign_flip_p

    x, y = [100.0, 150.0, 120.0, 90.0], [80.0, 100.0, 130.0, 60.0]
    test = paired_test(x, y)
    d = np.subtract(x, y)
    assert test.n == 4 and test.mean == pytest.approx(d.mean())
    assert test.p_t == pytest.approx(stats.ttest_rel(x, y).pvalue)
    half = stats.t.ppf(0.975, 3) * d.std(ddof=1) / 2
    assert (test.lo, test.hi) == pytest.approx((d.mean() - half, d.mean() + half))
    # by hand: of the 16 sign assignments of (20, 50, -10, 30) those with |mean| >= 22.5 are (+,+,-,+), (+,+,+,+)
    # and their mirror images: 4 of 16
    assert test.p_exact == pytest.approx(4 / 16) and test.p_floor == pytest.approx(2 / 16)
    assert sign_flip_p([1.0, 2.0, 3.0]) == pytest.approx(0.25)  # all agreeing: the floor at n = 3
    assert sign_flip_p([1.0] * 6) == pytest.approx(2 / 64)


def test_the_minimum_detectable_effect_has_the_power_it_claims():
    """A true effect of ``minimum_detectable_effect(sd, n)`` is detected by a paired t test at 5% in about 80%
    of simulated experiments of n pairs (a smaller n detects only a larger effect)."""
    from scipy import stats

    from primacy.report.stats import minimum_detectable_effect

    n, sd = 15, 1.0
    mde = minimum_detectable_effect(sd, n)
    rng = np.random.default_rng(0)
    d = rng.normal(mde, sd, size=(4000, n))
    power = np.mean(stats.ttest_1samp(d, 0.0, axis=1).pvalue < 0.05)
    assert 0.76 < power < 0.84
    assert minimum_detectable_effect(sd, 5) > 1.9 * mde


def test_the_share_of_better_run_pairs_has_no_interval_and_counts_ties_half():
    from primacy.report.stats import pair_fraction

    assert pair_fraction([3.0, 4.0, 5.0], [1.0, 2.0, 3.0]) == pytest.approx(8.5 / 9)
    assert pair_fraction([1.0], [2.0]) == 0.0


def test_one_pair_has_no_interval_and_no_test():
    from primacy.report.stats import paired_test

    assert paired_test([1.0], [0.5]).text(".2f") == "+0.50, n = 1 pair: no interval, no test"
    fifteen = paired_test([2.0 * i + 1.0 + 0.1 * (i % 3) for i in range(15)], [2.0 * i for i in range(15)])
    assert "6.1e-05 (sign-flip; its floor at n = 15: 6.1e-05)" in fifteen.text()  # all 15 agree: not "0.000"
