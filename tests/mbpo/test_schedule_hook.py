"""MBPO's schedule hook (mbpo/schedule_hook.py) with a plug-in of the test's own: when it is called,
what it sees, and that what it sets is what MBPO uses; its state is checkpointed under its name."""

from dataclasses import replace
from typing import Any

from primacy.config import build_config
from primacy.mbpo.loop import MBPO
from primacy.mbpo.schedule_hook import Knobs
from primacy.run.metrics import Metric
from primacy.run.rundir import RunDir
from primacy.run.shell import end_steps

SETTINGS = ["env=InvertedPendulum-v5", "overlay=tiny", "total_steps=400", "run.tensorboard=false"]


class Fixed:
    """Sets agent UTD 3, rollout length 2 and real ratio 0.5 at its first decision (step 250)."""

    def __init__(self, run: MBPO):
        self.knobs = Knobs(run.cfg.real_ratio, run.cfg.agent.utd, run.cfg.rollout.min_length)
        self.calls: list[tuple[int, bool]] = []
        self.saves = 0

    def due(self, step: int) -> bool:
        return step >= 250 and step % 50 == 0

    def decide(self, step: int, run: MBPO, metrics: dict[str, Any]) -> dict[str, Any]:
        self.calls.append((step, "model_train_loss" in metrics))
        self.knobs = replace(self.knobs, agent_utd=3, rollout_length=2, real_ratio=0.5)
        return {"fixed_decisions": len(self.calls)}

    def after_save(self) -> None:
        self.saves += 1

    def state_dict(self) -> dict[str, Any]:
        return {"calls": list(self.calls)}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.calls = list(state["calls"])


class FixedPlugin:
    name = "fixed"
    metrics = [Metric("fixed_decisions", "decisions of the test's plug-in")]

    def build(self, run: MBPO) -> Fixed:
        return Fixed(run)


def test_a_plugin_moves_utd_rollout_length_and_ratio_after_the_model_training(tmp_path):
    cfg = build_config("mbpo", [*SETTINGS, f"run.dir={tmp_path}"])
    run = MBPO([cfg], [RunDir(tmp_path)], None, FixedPlugin())
    run.start()
    before = {}
    try:
        while run.step < 300:  # up to the first decision's step
            metrics = run.learner.env_step()
            if run.step == 250:
                before = run.learner.counters[0].updates
            step = run.step
            if run.cadence.model(step):
                metrics |= run.train_model()
            if run.schedule.due(step):
                metrics |= [run.schedule.decide(step, run, metrics[0])]
            if run.cadence.rollout(step):
                metrics |= run.rollout()
            if run.cadence.learning(step):
                metrics |= run.update_agent(run.agent_utd)
            end_steps(run.shells, metrics, run.evaluate)
        assert run.schedule.calls == [(250, False), (300, True)]  # 300: right after that step's model training
        assert run.learner.counters[0].updates - before == 51 * 3  # agent UTD 3 from the decision at 250 on
        assert run.mixers[0].real_ratio == 0.5
        assert metrics[0]["rollout_length"] == 2
        run.train()  # the rest, through the loop itself
    finally:
        run.shells[0].close()
    assert run.schedule.calls[-1] == (400, True)
    assert run.schedule.saves >= 1
    saved = RunDir(tmp_path).load_checkpoint()["parts"]["fixed"]
    assert [tuple(c) for c in saved["calls"]] == run.schedule.calls
    assert "fixed_decisions" in (tmp_path / "metrics.csv").read_text().splitlines()[0]
