from primacy.api import open_run
from primacy.config import build_config
from primacy.mbpo.cadence import Cadence


def _cadence(*overrides: str) -> Cadence:
    cfg = build_config("mbpo", ["env=Hopper-v5", *overrides], check=False)
    model = cfg.model.interval
    reset = 0 if cfg.reset.target == "none" else cfg.reset.interval
    return Cadence.build(cfg.warmup_steps, model, cfg.rollout_interval, reset, cfg.total_steps)


def test_model_trains_at_warmup_end_then_every_interval():
    c = _cadence()
    due = [s for s in range(1, 6001) if c.model(s)]
    assert due == [5000, 5250, 5500, 5750, 6000]


def test_utd_mult_divides_the_interval():
    c = _cadence("model.utd_mult=10")
    assert c.model.every == 25
    assert sum(c.model(s) for s in range(5000, 6000)) == 40


def test_coupled_rollouts_follow_model_training():
    coupled = _cadence("model.utd_mult=5")
    assert coupled.rollout.every == coupled.model.every == 50
    decoupled = _cadence("model.utd_mult=5", "rollout.coupled=false", "rollout.every=250")
    assert decoupled.rollout.every == 250 and decoupled.model.every == 50


def test_reset_every_interval_only_when_enabled():
    off = _cadence()
    assert not any(off.reset(s) for s in range(1, 100_001))
    c = _cadence("reset.target=model", "reset.interval=20000", "total_steps=100000")
    assert [s for s in range(1, 100_001) if c.reset(s)] == [20000, 40000, 60000, 80000]  # none at the last step


def test_reset_never_during_warmup():
    c = _cadence("reset.target=model", "reset.interval=1000")
    assert not any(c.reset(s) for s in range(1, 5000))
    assert c.reset(5000)


def test_the_run_builds_the_same_cadence(tmp_path):
    run = open_run("mbpo", ["overlay=tiny", "reset.target=model", "reset.interval=130", f"run.dir={tmp_path}",
                            "run.tensorboard=false"])
    run.shells[0].close()
    assert run.cadence == Cadence.build(200, 100, 100, 130, run.cfg.total_steps)


def test_humanoid_rolls_out_at_every_model_training_with_official_mbpos_model_buffer():
    from primacy.mbpo.rollout import model_buffer_capacity, rollout_batch

    for mult in (1, 10):
        cfg = build_config("mbpo", ["env=Humanoid-v5", f"model.utd_mult={mult}"], check=False)
        c = _cadence("env=Humanoid-v5", f"model.utd_mult={mult}")
        window = range(10_001, 11_001)
        assert sum(c.rollout(s) for s in window) == sum(c.model(s) for s in window) == 4 * mult
        per_event = rollout_batch(cfg.rollout, c.rollout.every)
        assert per_event * 4 * mult == 100_000  # 100k start states per 1000-step epoch, as official MBPO
        assert model_buffer_capacity(25, cfg.rollout, c.rollout.every) == 12_500_000
