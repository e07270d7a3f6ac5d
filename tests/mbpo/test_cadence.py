from primacy.config import build_config
from primacy.mbpo.cadence import Cadence


def _cadence(*overrides: str) -> Cadence:
    return Cadence.from_config(build_config("mbpo", ["env=Hopper-v5", *overrides]))


def test_model_trains_at_warmup_end_then_every_interval():
    c = _cadence()
    due = [s for s in range(1, 6001) if c.model_due(s)]
    assert due == [5000, 5250, 5500, 5750, 6000]


def test_utd_mult_divides_the_interval():
    c = _cadence("model.utd_mult=10")
    assert c.model == 25
    assert sum(c.model_due(s) for s in range(5000, 6000)) == 40


def test_coupled_rollouts_follow_model_training():
    coupled = _cadence("model.utd_mult=5")
    assert coupled.rollout == coupled.model == 50
    decoupled = _cadence("model.utd_mult=5", "rollout.coupled=false", "rollout.every=250")
    assert decoupled.rollout == 250 and decoupled.model == 50


def test_reset_every_interval_only_when_enabled():
    off = _cadence()
    assert not any(off.reset_due(s) for s in range(1, 100_001))
    c = _cadence("reset.target=model", "reset.interval=20000")
    assert [s for s in range(1, 100_001) if c.reset_due(s)] == [20000, 40000, 60000, 80000, 100000]


def test_reset_never_during_warmup():
    c = _cadence("reset.target=model", "reset.interval=1000")
    assert not any(c.reset_due(s) for s in range(1, 5000))
    assert c.reset_due(5000)
