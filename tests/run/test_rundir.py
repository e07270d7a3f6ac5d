"""RunDir: artifact names declared by the parts, and what a new run may go into."""

import pytest

from primacy.errors import ConfigError
from primacy.run.rundir import RunDir


@pytest.fixture
def declared(monkeypatch):
    monkeypatch.setattr(RunDir, "_artifacts", set(RunDir._artifacts))
    return RunDir.declare("thing.bin")


def _ours(path):
    d = RunDir(path)
    path.mkdir()
    d.write_meta("anything")
    return d


def test_a_declared_artifact_is_a_runs_own(declared, tmp_path):
    assert declared == "thing.bin" and declared in RunDir.own_names()
    d = _ours(tmp_path / "run")
    (d.path / declared).write_text("left by a run that never checkpointed")
    d.check_new()


def test_an_undeclared_file_or_a_foreign_directory_is_refused(declared, tmp_path):
    d = _ours(tmp_path / "run")
    (d.path / "notes.txt").write_text("mine")
    with pytest.raises(ConfigError, match="not a primacy run's"):
        d.check_new()
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / declared).write_text("a user's own file of that name")  # no meta.json of ours
    with pytest.raises(ConfigError, match="not a primacy run's"):
        RunDir(mine).check_new()


def test_a_driver_log_alone_is_a_run_before_its_start(tmp_path):
    d = RunDir(tmp_path / "run")
    d.path.mkdir()
    d.file(RunDir.LOG).write_text("$ primacy train ...\n")
    d.check_new()


@pytest.mark.parametrize("name", ["", "a/b", ".hidden", RunDir.META, RunDir.CHECKPOINTS])
def test_declare_refuses_generic_and_nested_names(name, declared):
    with pytest.raises(ValueError):
        RunDir.declare(name)
