"""A run killed at any moment and resumed gives the same metrics and weights, bit for bit."""

import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

from primacy.api import open_run
from primacy.mbpo.loop import MBPO
from primacy.run.logger import read_metrics

ORIGINAL_UPDATE_AGENT = MBPO.update_agent
SETTINGS = ["overlay=tiny", "reset.target=model", "reset.interval=300", "total_steps=600"]


def _open(run_dir: Path, *extra: str, resume: bool = False) -> MBPO:
    return open_run("mbpo", [*SETTINGS, f"run.dir={run_dir}", "run.tensorboard=false", *extra], resume=resume)


def _train(run_dir: Path, *extra: str) -> MBPO:
    run = _open(run_dir, *extra)
    try:
        run.train()
    finally:
        run.shells[0].close()
    return run


def _metrics(run_dir: Path) -> list[dict[str, str]]:
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(run_dir / "metrics.csv")]


def _params(run: MBPO) -> dict[str, torch.Tensor]:
    state = {f"model.{k}": v for k, v in run.model.state_dict().items()}
    state.update({f"actor.{k}": v for k, v in run.learner.agent.actor.state_dict().items()})
    state.update({f"critic.{k}": v for k, v in run.learner.agent.critic.state_dict().items()})
    return state


def _crash_at(monkeypatch, step: int) -> None:
    original = MBPO.update_agent

    def crash(self, n):
        if self.step == step:
            raise KeyboardInterrupt("simulated crash")
        return original(self, n)

    monkeypatch.setattr(MBPO, "update_agent", crash)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("reference")
    run = _train(run_dir)
    return run_dir, _params(run)


def test_same_seed_same_metrics(reference, tmp_path):
    ref_dir, ref_params = reference
    run = _train(tmp_path)
    assert _metrics(tmp_path) == _metrics(ref_dir)
    assert len(_metrics(ref_dir)) == 6
    for k, v in _params(run).items():
        assert torch.equal(v, ref_params[k]), k


def test_different_seed_differs(reference, tmp_path):
    ref_dir, _ = reference
    _train(tmp_path, "seed=1")
    assert _metrics(tmp_path) != _metrics(ref_dir)


@pytest.mark.parametrize("crash, resumed_at", [(450, 400), (301, 200)])
def test_crash_between_checkpoints_then_resume(reference, tmp_path, monkeypatch, crash, resumed_at):
    # 301: the step right after the reset at 300, so the resume replays the reset from step 200
    ref_dir, ref_params = reference
    _crash_at(monkeypatch, crash)
    with pytest.raises(KeyboardInterrupt):
        _train(tmp_path)
    monkeypatch.undo()
    run = _open(tmp_path, resume=True)
    assert run.step == resumed_at
    run.train()
    run.shells[0].close()
    assert _metrics(tmp_path) == _metrics(ref_dir)
    for k, v in _params(run).items():
        assert torch.equal(v, ref_params[k]), k
    events = (tmp_path / "reset_events.jsonl").read_text().splitlines()
    assert events == (ref_dir / "reset_events.jsonl").read_text().splitlines()


def test_resume_from_a_checkpoint_taken_right_after_a_reset(reference, tmp_path, monkeypatch):
    # checkpoints every 300 steps coincide with the reset at step 300: the model is stale in it
    ref_dir, _ = reference
    _crash_at(monkeypatch, 450)
    with pytest.raises(KeyboardInterrupt):
        _train(tmp_path, "run.checkpoint_every=300")
    monkeypatch.undo()
    run = _open(tmp_path, "run.checkpoint_every=300", resume=True)
    assert run.step == 300 and run.model_learner.counters[0].stale
    run.train()
    run.shells[0].close()
    assert _metrics(tmp_path) == _metrics(ref_dir)


def test_buffers_in_many_small_chunks_train_and_resume_as_one(reference, tmp_path, monkeypatch):
    # chunks of 1000 bytes (~22 transitions): D_env and D_model span dozens of chunks
    import primacy.data.replay as replay

    ref_dir, ref_params = reference
    monkeypatch.setattr(replay, "CHUNK_BYTES", 1000)
    _crash_at(monkeypatch, 450)
    with pytest.raises(KeyboardInterrupt):
        _train(tmp_path)
    monkeypatch.setattr(MBPO, "update_agent", ORIGINAL_UPDATE_AGENT)  # no more crash; chunks stay small
    run = _open(tmp_path, resume=True)
    assert len(run.model_buffers[0].chunks) >= 10 and len(run.learner.env_buffers[0].chunks) >= 10
    run.train()
    run.shells[0].close()
    assert _metrics(tmp_path) == _metrics(ref_dir)
    for k, v in _params(run).items():
        assert torch.equal(v, ref_params[k]), k


def _sigkill_at_random_points(ref_dir: Path, run_dir: Path, algo: str, settings: list[str], kills: list[float]):
    """Start a CLI run, SIGKILL it after each delay in ``kills`` (resuming in between), finish it,
    and compare with the reference."""
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    first = [sys.executable, "-m", "primacy.cli", "train", algo, *settings, f"run.dir={run_dir}", "run.threads=1"]
    again = [sys.executable, "-m", "primacy.cli", "resume", str(run_dir), "run.threads=1"]
    cmd = first
    for delay in kills:
        proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        if (run_dir / "checkpoints" / "latest.pt").exists():
            cmd = again
    subprocess.run(cmd, env=env, check=True, capture_output=True)
    assert _metrics(run_dir) == _metrics(ref_dir)
    assert (run_dir / "reset_events.jsonl").read_text() == (ref_dir / "reset_events.jsonl").read_text()
    assert not list(run_dir.glob("**/.*.tmp")), "a temporary file was left behind"


def test_sigkill_at_random_points_then_cli_resume(reference, tmp_path):
    ref_dir, _ = reference
    rng = __import__("random").Random(int(time.time()))
    kills = [rng.uniform(3.0, 9.0), rng.uniform(1.0, 5.0)]  # start-up ~3 s; the tiny run takes ~5-8 s more
    _sigkill_at_random_points(ref_dir, tmp_path / "run", "mbpo", SETTINGS, kills)


def test_sigkill_mid_checkpoint_keeps_the_previous_checkpoint(reference, tmp_path):
    """A kill while a checkpoint is being written (here: frozen inside the write) leaves the old one."""
    ref_dir, _ = reference
    run_dir = tmp_path / "run"
    code = (
        "import sys, time, primacy.run.checkpoint as c\n"
        "orig = c.atomic_write\n"
        "def slow(path, write):\n"
        "    if str(path).endswith('latest.pt') and (path.parent / 'latest.pt').exists():\n"
        "        def w(f):\n"
        "            write(f); f.flush(); print('WRITING', flush=True); time.sleep(60)\n"
        "        return orig(path, w)\n"
        "    return orig(path, write)\n"
        "c.atomic_write = slow\n"
        "from primacy.cli import main\n"
        f"main(['train', 'mbpo', *{SETTINGS!r}, 'run.dir={run_dir}', 'run.threads=1', 'run.progress=false'])\n"
    )
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    assert proc.stdout.readline().strip() == b"WRITING"  # the second checkpoint (step 400) is half written
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert list((run_dir / "checkpoints").glob(".*.tmp")), "the kill should land inside the write"
    subprocess.run([sys.executable, "-m", "primacy.cli", "resume", str(run_dir), "run.threads=1"], env=env,
                   check=True, capture_output=True)
    assert _metrics(run_dir) == _metrics(ref_dir)
    assert not list((run_dir / "checkpoints").glob(".*.tmp"))


@pytest.fixture(scope="module")
def artifacts(tmp_path_factory):
    """A tiny SAC run on InvertedPendulum that left replay.npz and policy.pt."""
    run_dir = tmp_path_factory.mktemp("artifacts")
    run = open_run("sac", ["overlay=tiny", "total_steps=300", "replay.save=true", f"run.dir={run_dir}",
                           "run.tensorboard=false"])
    run.train()
    run.shells[0].close()
    return run_dir


def test_resume_with_sampled_init_policy_and_reserved_buffer(artifacts, tmp_path, monkeypatch):
    # the saved policy acts (sampling) for the first 500 steps, so the resume at 400 continues inside them
    extra = [f"init.policy={artifacts}", "init.steps=500", f"diag.reserved_buffer={artifacts}"]
    ref = tmp_path / "ref"
    _train(ref, *extra)
    run_dir = tmp_path / "crashed"
    _crash_at(monkeypatch, 450)
    with pytest.raises(KeyboardInterrupt):
        _train(run_dir, *extra)
    monkeypatch.undo()
    run = _open(run_dir, *extra, resume=True)
    assert run.step == 400
    run.train()
    run.shells[0].close()
    rows = _metrics(run_dir)
    assert rows == _metrics(ref) and rows[-1]["model_mmse_reserved"]


def test_a_run_directory_in_use_is_refused(tmp_path, capsys):
    from primacy.cli import main
    from primacy.run.lock import hold_lock

    lock = hold_lock(tmp_path)
    try:
        with pytest.raises(SystemExit) as exc:
            main(["train", "mbpo", "overlay=tiny", f"run.dir={tmp_path}"])
    finally:
        lock.close()
    assert exc.value.code == 2 and "in use by another run" in capsys.readouterr().err


def test_sac_sigkill_at_random_points_then_cli_resume(tmp_path):
    # tiny SAC: an agent reset every 300 steps and a checkpoint at the same steps (right after the reset)
    settings = ["overlay=tiny", "reset.target=agent", "total_steps=900"]
    ref_dir = tmp_path / "ref"
    run = open_run("sac", [*settings, f"run.dir={ref_dir}", "run.tensorboard=false"])
    run.train()
    run.shells[0].close()
    rng = __import__("random").Random(int(time.time()) + 1)
    kills = [rng.uniform(3.0, 8.0), rng.uniform(1.0, 4.0)]
    _sigkill_at_random_points(ref_dir, tmp_path / "run", "sac", settings, kills)


def test_a_checkpoint_written_before_every_network_had_a_seed_axis_resumes_exactly(tmp_path):
    """``tests/fixtures/mbpo-2834f29``: a tiny MBPO run (model resets) that the code of commit 2834f29, before
    the seed axis became a dimension of every run, checkpointed at step 400 and was then killed, and the
    ``metrics.csv`` of that code's uninterrupted run. Today's code resumes it to the same rows: bit for bit
    until the SAC gradients of later code, which round differently in the 8th digit (the agent's actions,
    so the data, drift by as much); since then the same to 1e-5 relative in every column, and the same
    integers, returns and reset events exactly. A wrong mapping of the old layout misses by far more.

    One rule changed since: no reset fires at a run's last step (that code reset at 600, the last step),
    so the last row has one reset less and its model measurements (taken after that reset then) are not
    compared."""
    from primacy import api

    fixture = Path(__file__).parent.parent / "fixtures" / "mbpo-2834f29"
    run_dir = tmp_path / "run"
    shutil.copytree(fixture / "interrupted", run_dir)
    api.resume(run_dir, ["run.progress=false"])
    mine, theirs = _metrics(run_dir), _metrics(fixture / "uninterrupted")
    assert len(mine) == len(theirs) == 6
    added = {"model_updates_total"}  # a column added since (the model's cumulative gradient steps)
    assert all(r.keys() == t.keys() | added for r, t in zip(mine, theirs, strict=True))
    mine = [{k: v for k, v in r.items() if k not in added} for r in mine]
    after_last_reset = {"model_dormant", "model_param_norm", "model_srank", "reset_count", "reset_events"}
    assert int(mine[-1]["reset_count"]) == int(theirs[-1]["reset_count"]) - 1
    for r, t in zip(mine, theirs, strict=True):
        for key, value in r.items():
            if r is mine[-1] and key in after_last_reset:
                continue
            if not re.fullmatch(r"-?[\d.]+(e-?\d+)?", t[key]) or re.fullmatch(r"-?\d+", t[key]) \
                    or key.startswith("eval_return"):  # text, integers and returns: exactly
                assert value == t[key], (r["env_step"], key)
            else:
                assert math.isclose(float(value), float(t[key]), rel_tol=1e-5, abs_tol=1e-7), (r["env_step"], key)
    events = (fixture / "uninterrupted" / "reset_events.jsonl").read_text().splitlines(keepends=True)
    assert '"env_step": 600' in events[-1]
    assert (run_dir / "reset_events.jsonl").read_text() == "".join(events[:-1])


def test_a_run_resumed_with_a_larger_budget_keeps_every_transition_as_if_started_with_it(tmp_path):
    """``primacy resume RUN total_steps=N`` past a finished run: D_env grows to N (no transition dropped), and
    the run's rows and saved D_env are those of a run started with total_steps=N."""
    from primacy import api
    from primacy.data.replay_file import load_replay

    settings = ["env=InvertedPendulum-v5", "overlay=tiny", "replay.save=true", "run.tensorboard=false"]
    [straight] = api.train("sac", [*settings, "total_steps=600", f"run.dir={tmp_path}/straight"])
    [grown] = api.train("sac", [*settings, "total_steps=400", f"run.dir={tmp_path}/grown"])
    api.resume(grown, ["total_steps=600"])

    def rows(d):
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(d / "metrics.csv")]

    assert rows(grown) == rows(straight) and len(rows(grown)) == 3
    (mine, _), (theirs, _) = load_replay(grown / "replay.npz"), load_replay(straight / "replay.npz")
    assert mine["obs"].shape[0] == 600 and all(torch.equal(mine[k], theirs[k]) for k in theirs)
