"""AutoMBPO inside MBPO and its controller training, on tiny InvertedPendulum runs."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import torch

from primacy import api
from primacy.api import open_run
from primacy.autombpo.controller import Controller
from primacy.autombpo.controller_file import read_controller, write_controller
from primacy.autombpo.knobs import HEADS, KnobBounds, Knobs, apply_actions
from primacy.autombpo.schedule import DECISIONS_FILE
from primacy.autombpo.state import RETURN_SCALE, STATE_NAMES
from primacy.drivers import autombpo_training as training
from primacy.drivers.autombpo_episodes import Curve, read_episode
from primacy.errors import RunError
from primacy.mbpo.loop import MBPO
from primacy.run.logger import read_metrics

ENV = "InvertedPendulum-v5"
TINY = ["overlay=tiny", "autombpo.max_utd=3", "run.tensorboard=false"]  # tiny: warm-up 200, epochs of 100


def _controller_file(path: Path, horizon: int = 600, raise_ratio: bool = False) -> Path:
    torch.manual_seed(0)
    net = Controller(8)
    if raise_ratio:  # always "x1.2" on the real-ratio head
        with torch.no_grad():
            net.heads["real_ratio"][2].bias.copy_(torch.tensor([-50.0, -50.0, 50.0]))
    write_controller(path, net, horizon=horizon, env=ENV, stage=0)
    return path


def _train(run_dir: Path, *extra: str) -> MBPO:
    run = open_run("mbpo", [*TINY, f"run.dir={run_dir}", *extra])
    try:
        run.train()
    finally:
        for shell in run.shells:
            shell.close()
    return run


def _decisions(run_dir: Path) -> list[dict]:
    return json.loads((run_dir / DECISIONS_FILE).read_text())["decisions"]


def _rows(run_dir: Path) -> list[dict[str, str]]:
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(run_dir / "metrics.csv")]


@pytest.fixture(scope="module")
def driven(tmp_path_factory):
    """A tiny MBPO run driven by a fresh controller, a decision every 25 steps."""
    d = tmp_path_factory.mktemp("driven")
    ctl = _controller_file(d / "controller.pt")
    _train(d / "run", f"autombpo.controller={ctl}", "autombpo.interval=25")
    return d / "run", ctl


def test_state_vector_matches_hand_computed_values(driven):
    run_dir, _ = driven
    decisions, rows = _decisions(run_dir), read_metrics(run_dir / "metrics.csv")
    assert [d["step"] for d in decisions] == list(range(200, 601, 25))
    # tiny: batch 64, k from 1 to 3; the agent UTD starts at the original's 10, within max_utd = 3
    bounds, knobs = KnobBounds(64, 3, 3), Knobs(0.05, 3, 1)
    for d in decisions:
        before = [r for r in rows if int(r["env_step"]) < d["step"]]  # rows written before this decision
        same = [r for r in rows if int(r["env_step"]) <= d["step"] and r["model_holdout_mse"]]
        eval_return = float(before[-1]["eval_return"]) if before else 0.0
        model_loss = float(same[-1]["model_holdout_mse"]) if same else 0.0  # trainings fall on row steps here
        raw = d["raw"]
        assert raw["eval_return"] == pytest.approx(eval_return, abs=1e-9)
        assert raw["model_loss"] == pytest.approx(model_loss, rel=1e-6)
        assert Knobs(**d["before"]) == knobs
        expected = [(d["step"] - 200) / (600 - 200), model_loss / 0.01, raw["q_loss"] / 100, raw["policy_shift"] / 10,
                    eval_return / RETURN_SCALE, knobs.agent_utd / 3, knobs.real_ratio, knobs.rollout_length / 3]
        assert d["state"] == pytest.approx([max(-1.0, min(1.0, x)) for x in expected], abs=1e-6)
        assert raw["q_loss"] > 0
        knobs = apply_actions(knobs, dict(zip(HEADS, d["actions"], strict=True)), bounds, d["first_of_epoch"])
    assert [d["step"] for d in decisions if d["first_of_epoch"]] == [200, 300, 400, 500, 600]
    shifts = [d["raw"]["policy_shift"] for d in decisions]
    assert all(s > 0 for s in shifts)  # measured at each epoch's first decision, the first included
    for a, b in zip(decisions, decisions[1:], strict=False):
        if not b["first_of_epoch"]:
            assert b["raw"]["policy_shift"] == a["raw"]["policy_shift"]
    last = rows[-1]
    assert [float(last[f"autombpo_state_{n}"]) for n in STATE_NAMES] == pytest.approx(decisions[-1]["state"])
    assert float(last["autombpo_real_ratio"]) == pytest.approx(knobs.real_ratio)
    assert int(float(last["autombpo_agent_utd"])) == knobs.agent_utd
    assert int(float(last["autombpo_rollout_length"])) == knobs.rollout_length


def test_the_controlled_settings_are_the_ones_the_run_uses(driven, tmp_path, monkeypatch):
    _, ctl = driven
    seen: list[tuple[int, int, float, int]] = []
    update, rollout = MBPO.update_agent, MBPO.rollout

    def spy_update(self, n):
        out = update(self, n)  # the ratio the mixer drew this step's batches with
        assert len(self.mixers) == 1  # a controller drives a run of one seed
        seen.append((self.step, n, self.mixers[0].real_ratio, self.schedule.knobs.rollout_length))
        return out

    lengths: list[tuple[int, int]] = []

    def spy_rollout(self):
        out = rollout(self)  # one metrics dict per seed
        lengths.append((self.step, out[0]["rollout_length"]))
        return out

    monkeypatch.setattr(MBPO, "update_agent", spy_update)
    monkeypatch.setattr(MBPO, "rollout", spy_rollout)
    run = _train(tmp_path / "run", f"autombpo.controller={ctl}", "autombpo.interval=25")
    knobs_at = {}
    for d in _decisions(tmp_path / "run"):
        knobs_at[d["step"]] = apply_actions(Knobs(**d["before"]), dict(zip(HEADS, d["actions"], strict=True)),
                                            run.schedule.bounds, d["first_of_epoch"])
    current = None
    for step, n, ratio, _ in seen:
        current = knobs_at.get(step, current)
        assert (n, ratio) == (current.agent_utd, current.real_ratio)
    current = None
    for step, k in lengths:
        current = knobs_at.get(step, current)
        assert k == current.rollout_length
    assert len({n for _, n, _, _ in seen}) > 1  # the controller did move the agent UTD


def test_a_controller_that_always_says_raise_drives_the_real_ratio_to_its_cap(tmp_path):
    ctl = _controller_file(tmp_path / "raise.pt", raise_ratio=True)
    run = _train(tmp_path / "run", f"autombpo.controller={ctl}", "autombpo.interval=20")
    decisions = _decisions(tmp_path / "run")
    assert len(decisions) == 21 and all(d["actions"][0] == 2 for d in decisions)
    after = [Knobs(**d["before"]).real_ratio for d in decisions[1:]] + [run.schedule.knobs.real_ratio]
    assert after == pytest.approx([min(1.0, 0.05 * 1.2 ** (i + 1)) for i in range(21)], rel=1e-12)
    assert after[16:] == [1.0] * 5  # capped at the 17th decision, and no further
    assert run.mixers[0].real_ratio == 1.0
    assert float(read_metrics(tmp_path / "run" / "metrics.csv")[-1]["autombpo_real_ratio"]) == 1.0


@pytest.mark.parametrize("controller", ["fresh", "raise"])
def test_resume_inside_a_controller_driven_run_is_bit_identical(driven, tmp_path, monkeypatch, controller):
    ref, ctl = driven
    if controller == "raise":  # the real ratio at the checkpoint is far from its start
        ctl = _controller_file(tmp_path / "raise.pt", raise_ratio=True)
        ref = tmp_path / "ref"
        _train(ref, f"autombpo.controller={ctl}", "autombpo.interval=25")
    original = MBPO.update_agent

    def crash(self, n):
        if self.step == 450:
            raise KeyboardInterrupt("simulated crash")
        return original(self, n)

    monkeypatch.setattr(MBPO, "update_agent", crash)
    with pytest.raises(KeyboardInterrupt):
        _train(tmp_path / "run", f"autombpo.controller={ctl}", "autombpo.interval=25")
    assert [d["step"] for d in _decisions(tmp_path / "run")][-1] == 400  # the log matches the checkpoint
    monkeypatch.setattr(MBPO, "update_agent", original)
    run = open_run("mbpo", [*TINY, f"run.dir={tmp_path / 'run'}", f"autombpo.controller={ctl}",
                            "autombpo.interval=25"], resume=True)
    assert run.step == run.shells[0].step == 400
    try:
        run.train()
    finally:
        run.shells[0].close()
    assert _rows(tmp_path / "run") == _rows(ref)
    assert _decisions(tmp_path / "run") == _decisions(ref)


def test_reward_to_go_by_hand(tmp_path):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "metrics.csv").write_text("env_step,eval_return\n100,5\n200,40\n300,70\n400,100\n")
    decisions = [{"step": s, "state": [0.0] * 8, "actions": [1, 1, 1], "logp": [-1.0] * 3} for s in (200, 250, 300)]
    bounds = {"batch_size": 256, "max_utd": 20, "max_length": 1}
    (run_dir / DECISIONS_FILE).write_text(json.dumps({"bounds": bounds, "decisions": decisions}))
    baseline = Curve(np.array([0.0, 400.0]), np.array([0.0, 40.0]))  # 10 per 100 steps
    ep = read_episode(run_dir, baseline, warmup=100, reward_scale=10.0)
    rewards = [(40 - 20) / 10, (70 - 30) / 10, (100 - 40) / 10]  # evaluations at 200, 300, 400
    assert ep.score == pytest.approx(sum(rewards))
    # the decision at 200 is followed by the evaluations at 300 and 400; at 250 and 300 by 300/400 and 400
    assert ep.advantages.tolist() == pytest.approx([rewards[1] + rewards[2], rewards[1] + rewards[2], rewards[2]])
    assert ep.movable == ("real_ratio", "agent_utd")  # k has one allowed value: the rollout head is not trained


@pytest.fixture(scope="module")
def baseline(tmp_path_factory):
    d = tmp_path_factory.mktemp("baseline") / "run"
    api.train("mbpo", [f"env={ENV}", "overlay=tiny", "model.utd_mult=10", f"run.dir={d}", "run.tensorboard=false"])
    return d


def _train_controller(baseline: Path, run_dir: Path) -> Path:
    [trained] = api.train("autombpo", [f"env={ENV}", "overlay=tiny", f"baseline={baseline}", "epochs=2", "runs=1",
                                       f"run.dir={run_dir}", "jobs=1", "run.tensorboard=false"])
    return trained


@pytest.fixture(scope="module")
def trained(baseline, tmp_path_factory):
    return _train_controller(baseline, tmp_path_factory.mktemp("trained") / "ctl")


def test_controller_training_runs_stages_and_keeps_the_best_exploration_free_controller(baseline, trained, tmp_path):
    out = trained
    rows = read_metrics(out / "metrics.csv")
    assert [float(r["stage_epsilon"]) for r in rows] == [1.0, 0.0]
    stage0, stage1 = (out / "stages" / f"stage-0{k}" for k in (0, 1))
    for run in sorted((stage0 / "runs").iterdir()):  # epsilon 1: every action uniform, logged as such
        logp = [x for d in _decisions(run) for x in d["logp"]]
        assert logp and all(x == pytest.approx(math.log(1 / 3), abs=1e-12) for x in logp)
    first, second = read_controller(stage0), read_controller(stage1)
    assert any(not torch.equal(first.state[k], second.state[k]) for k in first.state)  # PPO moved it
    assert first.horizon == 200 + 2 * 100 and first.env == ENV
    kept = read_controller(out)
    assert kept.stage == 1 and all(torch.equal(kept.state[k], second.state[k]) for k in kept.state)
    curve = training.baseline_curve(baseline, ENV, 400)
    scores = [read_episode(r, curve, 200, 300.0).score for r in sorted((stage1 / "runs").iterdir())]
    assert float(rows[1]["stage_score"]) == pytest.approx(np.mean(scores), rel=1e-6)
    assert int(float(rows[1]["best_stage"])) == 1
    # an evaluation run with the trained controller (its run dir given)
    ev = tmp_path / "eval"
    _train(ev, f"autombpo.controller={out}")
    assert _decisions(ev) and all(d["epsilon"] == 0.0 for d in _decisions(ev))


def test_a_failing_run_is_retried_once_then_stops_the_training(baseline, tmp_path, monkeypatch):
    calls = []

    def failing(spec, folder, **kw):
        calls.append(folder)
        return {r.name: {"state": "failed", "error": "boom"} for r in spec.runs}

    monkeypatch.setattr(training, "run_sweep", failing)
    with pytest.raises(RunError, match=r"stage 0: run run00 failed twice \(boom\).*primacy resume"):
        api.train("autombpo", [f"env={ENV}", "overlay=tiny", f"baseline={baseline}", "epochs=2",
                               f"run.dir={tmp_path / 'ctl'}", "run.tensorboard=false"])
    assert len(calls) == 2
    assert (tmp_path / "ctl" / "checkpoints").exists()  # resumable from the first stage


def test_a_controller_training_killed_in_a_stage_resumes_to_the_same_controller(baseline, trained, tmp_path,
                                                                                monkeypatch):
    ppo = training.ControllerTraining._ppo

    def crash(self, episodes):
        if self.shell.step == 1:
            raise KeyboardInterrupt("simulated crash")
        return ppo(self, episodes)

    monkeypatch.setattr(training.ControllerTraining, "_ppo", crash)
    with pytest.raises(KeyboardInterrupt):
        _train_controller(baseline, tmp_path / "ctl")
    monkeypatch.setattr(training.ControllerTraining, "_ppo", ppo)
    api.resume(tmp_path / "ctl")  # stage 1's runs finished before the crash: they are not run again
    assert all(s["note"] == "finished earlier; skipped" for s in
               json.loads((tmp_path / "ctl" / "stages" / "stage-01" / "status.json").read_text()).values())
    assert _rows(tmp_path / "ctl") == _rows(trained)
    kept, ref = read_controller(tmp_path / "ctl"), read_controller(trained)
    assert all(torch.equal(kept.state[k], ref.state[k]) for k in ref.state)
