"""A run of several seeds (seeds=0,1): one SAC config in one process, each seed in its own run directory."""

import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from primacy import api
from primacy.agents.offpolicy import OffPolicyLearner
from primacy.cli import main
from primacy.report.load import load_runs
from primacy.run.launch import Interrupted
from primacy.run.logger import read_metrics
from primacy.run.rundir import RunDir

# an agent reset every 300 steps; checkpoints at 300, 600 and 900 (tiny overlay)
SETTINGS = ["overlay=tiny", "reset.target=agent", "total_steps=900", "run.tensorboard=false"]
SEEDS = [0, 1]


def _metrics(run_dir: Path) -> list[dict[str, str]]:
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(run_dir / "metrics.csv")]


def _agent(run_dir: Path) -> dict:
    return RunDir(run_dir).load_checkpoint()["parts"]["agent"]


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> list[Path]:
    base = tmp_path_factory.mktemp("ref")
    return api.train("sac", [*SETTINGS, "seeds=0,1", f"run.dir={base}"])


def _crash_at(monkeypatch, step: int) -> None:
    original = OffPolicyLearner.update

    def crash(self, n, batches=None):
        if self.shells[0].step >= step:
            raise KeyboardInterrupt
        return original(self, n, batches)

    monkeypatch.setattr(OffPolicyLearner, "update", crash)


def _same_as_reference(dirs: list[Path], reference: list[Path], assert_same_state) -> None:
    for mine, ref in zip(dirs, reference, strict=True):
        assert _metrics(mine) == _metrics(ref)
        assert (mine / "reset_events.jsonl").read_text() == (ref / "reset_events.jsonl").read_text()
        assert_same_state(_agent(mine), _agent(ref))


def test_each_seed_has_a_run_directory_of_its_own(reference):
    s0, s1 = reference
    assert s0.name == "s0" and s1.name == "s1"
    for d, seed in zip(reference, SEEDS, strict=True):
        assert RunDir(d).read_config()["seed"] == seed and (d / "done.json").exists() and (d / "policy.pt").exists()
        assert [int(float(r["env_step"])) for r in read_metrics(d / "metrics.csv")] == [200, 400, 600, 800]
        events = [json.loads(ln)["env_step"] for ln in (d / "reset_events.jsonl").read_text().splitlines()]
        assert events == [300, 600]  # where a single run resets (none at the last step, 900)
    assert _metrics(s0) != _metrics(s1)
    runs = load_runs(reference)
    assert sorted(r.seed for r in runs) == SEEDS and len({r.setting for r in runs}) == 1


def test_a_seed_starts_as_its_single_run_and_checkpoints_in_its_format(tmp_path, assert_same_state):
    """Seed 1 of a run of two seeds has the single run's env, initial weights and D_env draws: before the first
    update every metric equals the single run's, and its checkpoint holds a one-agent SAC of the same shapes."""
    settings = [*SETTINGS, "total_steps=150", "eval.every=150"]
    group = api.train("sac", [*settings, "seeds=0,1", f"run.dir={tmp_path}/group-s{{seed}}"])
    [single] = api.train("sac", [*settings, "seed=1", f"run.dir={tmp_path / 'single'}"])
    assert group[1].name == "group-s1"
    assert _metrics(group[1]) == _metrics(single) and _metrics(group[0]) != _metrics(single)
    # no update yet (warm-up): the same tensors, shapes and optimizer states
    assert_same_state(_agent(group[1]), _agent(single))


def test_group_resume_after_a_crash_is_bit_identical(reference, tmp_path, monkeypatch, assert_same_state):
    _crash_at(monkeypatch, 650)
    with pytest.raises(Interrupted):
        api.train("sac", [*SETTINGS, "seeds=0,1", f"run.dir={tmp_path}"])
    monkeypatch.undo()
    dirs = [tmp_path / "s0", tmp_path / "s1"]
    assert all(RunDir(d).load_checkpoint()["step"] == 600 for d in dirs)
    api.resume(dirs[1])  # any member continues the whole group
    _same_as_reference(dirs, reference, assert_same_state)


def test_members_saved_apart_resume_from_the_step_they_share(reference, tmp_path, monkeypatch, assert_same_state):
    """A kill between two members' saves leaves them at different steps: both resume from the earlier one."""
    _crash_at(monkeypatch, 650)
    with pytest.raises(Interrupted):
        api.train("sac", [*SETTINGS, "seeds=0,1", f"run.dir={tmp_path}"])
    monkeypatch.undo()
    s0, s1 = tmp_path / "s0", tmp_path / "s1"
    shutil.copy(s1 / RunDir.PREVIOUS, s1 / RunDir.CHECKPOINT)  # s1 as if killed before its save at 600
    assert RunDir(s0).load_checkpoint()["step"] == 600 and RunDir(s1).load_checkpoint()["step"] == 300
    api.resume(s0)
    _same_as_reference([s0, s1], reference, assert_same_state)


def test_members_without_a_shared_step_are_refused(tmp_path, monkeypatch):
    _crash_at(monkeypatch, 650)
    with pytest.raises(Interrupted):
        api.train("sac", [*SETTINGS, "seeds=0,1", f"run.dir={tmp_path}"])
    monkeypatch.undo()
    s0, s1 = tmp_path / "s0", tmp_path / "s1"
    shutil.copy(s1 / RunDir.PREVIOUS, s1 / RunDir.CHECKPOINT)
    (s0 / RunDir.PREVIOUS).unlink()
    with pytest.raises(api.ConfigError, match="no checkpoint at env step 300"):
        api.resume(s1)


@pytest.mark.parametrize(("args", "message"), [
    (["train", "dreamer", "seeds=0,1"], "not built for dreamer"),
    (["train", "mbpo", "seeds=0,1", "autombpo.controller=/x/controller.pt"], "seeds= with an AutoMBPO controller"),
    (["train", "sac", "seeds=0,4294967296"], "seeds must be in [0, 2**32)"),
    (["train", "sac", "seeds=0,0"], "repeats a seed"),
    (["train", "sac", "seeds=0,1", "seed=3"], "not both"),
    (["train", "sac", "seeds=a,b"], "comma-separated integers"),
    (["train", "sac", "seeds="], "at least one seed"),
    (["train", "sac", "seeds=0,1", "run.dir=x/same"], None),
])
def test_bad_seed_axes_are_refused_before_anything_is_written(tmp_path, monkeypatch, capsys, args, message):
    monkeypatch.chdir(tmp_path)
    if message is None:  # a run dir without {seed}: one sub-directory per seed; here one seed's dir is taken
        (tmp_path / "x" / "same" / "s1").mkdir(parents=True)
        (tmp_path / "x" / "same" / "s1" / "notes.txt").write_text("mine")
        message = "not a primacy run's"
    with pytest.raises(SystemExit) as exc:
        main(args)
    err = capsys.readouterr().err
    assert exc.value.code == 2 and message in err and err.count("\n") == 1
    assert not list(tmp_path.glob("**/meta.json"))


def test_sigkill_a_seed_axis_at_random_points_then_cli_resume(reference, tmp_path, assert_same_state):
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    run_dir = tmp_path / "run"
    first = [sys.executable, "-m", "primacy.cli", "train", "sac", "seeds=0,1", *SETTINGS, f"run.dir={run_dir}",
             "run.threads=1"]
    again = [sys.executable, "-m", "primacy.cli", "resume", str(run_dir / "s1"), "run.threads=1"]
    rng = random.Random(int(time.time()) + 2)
    cmd = first
    for delay in (rng.uniform(4.0, 10.0), rng.uniform(2.0, 6.0)):  # start-up ~3 s; the run ~10 s more
        proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        if all((run_dir / s / RunDir.CHECKPOINT).exists() for s in ("s0", "s1")):
            cmd = again
    subprocess.run(cmd, env=env, check=True, capture_output=True)
    _same_as_reference([run_dir / "s0", run_dir / "s1"], reference, assert_same_state)
    assert not list(run_dir.glob("**/.*.tmp")), "a temporary file was left behind"
