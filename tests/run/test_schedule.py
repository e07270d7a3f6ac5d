"""The one reset schedule and the one update rate fire exactly where the three schedulers they replace did."""

import itertools
import math

from primacy.run.schedule import Ratio, ResetSchedule, ResetUnit, aligned

INTERVALS = [1, 2, 3, 7, 100, 130, 300]
WARMUPS = [0, 1, 5, 200, 250]
TOTALS = [1, 7, 600, 601, 1000]


def _mbpo_and_sac_before(interval: int, warmup: int, total: int) -> list[int]:
    """MBPO's ``Cadence.reset`` and SAC alone's ``reset_due``: ``aligned(interval, max(warmup, 1))``."""
    due = aligned(interval, max(warmup, 1))
    return [s for s in range(1, total + 1) if due(s)]


def _dreamer_before(interval: int, factor: int, total: int) -> list[int]:
    """Dreamer's ``reset_due``: never at the last step, else ``step * factor // interval > resets``."""
    fired, resets = [], 0
    for step in range(1, total + 1):
        if step < total and step * factor // interval > resets:
            fired.append(step)
            resets += 1
    return fired


def test_mbpo_and_sac_reset_at_the_multiples_from_the_first_learning_step_never_at_the_last():
    for interval, warmup, total in itertools.product(INTERVALS, WARMUPS, TOTALS):
        when = ResetSchedule(interval, total, start=max(warmup, 1))
        fired = [s for s in range(1, total + 1) if when(s)]
        expected = [s for s in _mbpo_and_sac_before(interval, warmup, total) if s < total]
        assert fired == expected, (interval, warmup, total)
    assert ResetSchedule(300, 900, start=200)(600) and not ResetSchedule(300, 600, start=200)(600)


def test_dreamer_resets_in_its_unit_never_at_the_last_step():
    for interval, factor, total in itertools.product(INTERVALS, [1, 2, 4], TOTALS):
        when = ResetSchedule(interval, total, factor=factor)
        stateless = [s for s in range(1, total + 1) if when(s)]
        counted, resets = [], 0
        for step in range(1, total + 1):
            if when(step, done=resets):
                counted.append(step)
                resets += 1
        assert counted == stateless == _dreamer_before(interval, factor, total), (interval, factor, total)


def test_a_reset_withheld_at_the_last_step_comes_at_the_next_step_of_a_resumed_run():
    first = ResetSchedule(100, 100, factor=2)  # due at agent steps 50 and 100; 100 is the last step
    assert first(50, done=0) and not first(100, done=1)
    resumed = ResetSchedule(100, 200, factor=2)  # resumed with total_steps=200, the counter at 1
    assert resumed(101, done=1) and not resumed(101)  # made up at once, as Dreamer's counter rule always did


def test_never_without_an_interval_and_nothing_before_start():
    assert not any(ResetSchedule(0, 1000)(s) for s in range(1, 1000))
    when = ResetSchedule(1000, 9000, start=5000)
    assert when.count(4999) == 0 and [s for s in range(1, 8001) if when(s)] == [5000, 6000, 7000, 8000]


def test_units_per_agent_step():
    assert [u.per_step(4) for u in ResetUnit] == [4, 4, 1]


def test_ratio_gives_mbpos_rounded_period_and_dreamers_carried_count():
    prefill, pretrain = 40, 100
    for every, mult in itertools.product([1, 5, 16, 100, 250, 1000], [0.3, 0.5, 1.0, 1.5, 2.0, 3.0, 10.0, 1000.0]):
        rate = Ratio(every, mult)
        assert rate.period == max(1, round(every / mult))  # MBPO's model.interval
        for step in range(400):  # Dreamer's updates_due
            done = step - prefill
            before = 0 if done < 0 else pretrain + math.floor(done * mult / every)
            assert (0 if done < 0 else pretrain + rate.count(done)) == before, (every, mult, step)
    assert [Ratio(1, 2.0).count(s) for s in range(4)] == [0, 2, 4, 6]  # two per step at 2x


def test_utd_mult_sets_both_algorithms_rates():
    from primacy.config import build_config

    assert build_config("mbpo", ["model.utd_mult=3"]).model.interval == Ratio(250, 3.0).period == 83
    assert build_config("mbpo", ["model.utd_mult=1000"]).model.interval == 1
