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


def _finished(path, config):
    import json

    import yaml

    path.mkdir(parents=True)
    (path / RunDir.CONFIG).write_text(yaml.safe_dump(config))
    (path / RunDir.META).write_text(json.dumps({"algo": "sac"}))
    (path / RunDir.DONE).write_text(json.dumps({"env_step": 1, "wall_s": 1.0}))
    return path


def test_a_setting_naming_a_finished_run_keys_by_that_runs_result_not_its_path(tmp_path):
    from primacy.run.rundir import result_key

    stream = _finished(tmp_path / "a" / "runs" / "stream", {"seed": 0, "total_steps": 100})
    other = _finished(tmp_path / "c" / "runs" / "stream", {"seed": 1, "total_steps": 100})
    (tmp_path / "b" / "runs").mkdir(parents=True)
    link = tmp_path / "b" / "runs" / "stream"
    link.symlink_to(stream)
    copy = _finished(tmp_path / "d" / "runs" / "stream", {"seed": 0, "total_steps": 100})  # the same run elsewhere

    def key(path):
        return result_key("probe", {"stream": str(path), "seed": 0, "run": {"dir": "anywhere"}})

    assert key(stream) == key(link) == key(copy)  # one recorded run, whoever's directory names it
    assert key(stream / "replay.npz") == key(link / "replay.npz") != key(stream)  # a file of it: the file's name too
    assert key(other) != key(stream)  # another run's result: another key
    missing = tmp_path / "e" / "runs" / "stream"
    assert key(missing) != key(stream) and key(missing) == key(missing)  # not a finished run: its path


def test_meta_names_the_machine_a_run_ran_on(tmp_path):
    import torch

    d = _ours(tmp_path / "run")
    machine = d.read_meta()["machine"]
    assert machine["torch"] == torch.__version__ and machine["cpu"] and machine["cores"] >= 1
    assert machine["cpu_capability"] == torch.backends.cpu.get_cpu_capability()
