"""SweepDir: the sweep layout on disk, written and read back by the report."""

import json

from primacy.config import run_path_keys
from primacy.drivers.sweep.runner import _Status, _write_manifest, finished_runs
from primacy.drivers.sweep.spec import RunSpec, SweepSpec, expand
from primacy.drivers.sweep.sweepdir import SweepDir
from primacy.report.load import load_runs
from primacy.report.paper import utd_axes
from primacy.run.rundir import RunDir


def test_the_layout_keeps_its_file_names(tmp_path):
    sweep = SweepDir(tmp_path)
    assert sweep.manifest == tmp_path / "manifest.json" and sweep.status == tmp_path / "status.json"
    assert sweep.run_dir("a-s0") == tmp_path / "runs" / "a-s0"
    assert sweep.log("a-s0") == tmp_path / "runs" / "a-s0" / "log.txt"
    assert not SweepDir.holds_sweep(tmp_path)


def _spec() -> SweepSpec:
    runs = [RunSpec(f"g-Hopper-v5-model.utd_mult={u}-s{s}", "g", "mbpo", "Hopper-v5", s, {"model.utd_mult": u},
                    [f"model.utd_mult={u}", f"seed={s}"]) for u in (1, 10) for s in (0, 1)]
    return SweepSpec("toy", "a toy sweep", runs)


def _write(sweep: SweepDir, run: RunSpec, final: float, done: bool = True) -> None:
    d = RunDir(sweep.run_dir(run.name))
    d.path.mkdir(parents=True)
    d.write_config(f"env: {run.task}\nseed: {run.seed}\nmodel: {{utd_mult: {run.axes['model.utd_mult']}}}\n")
    d.write_meta(run.algo)
    d.file(RunDir.METRICS).write_text(f"env_step,eval_return\n1000,0.0\n2000,{final}\n")
    if done:
        d.write_done(2000, 1.0)


def test_a_sweep_written_is_read_back_by_the_report(tmp_path):
    spec, sweep = _spec(), SweepDir(tmp_path / "toy")
    _write_manifest(spec, sweep.path, ["overlay=tiny"])
    for i, run in enumerate(spec.runs):
        _write(sweep, run, 100.0 * i, done=i < len(spec.runs) - 1)  # the last one never finished
    status = _Status(sweep)
    status.set(spec.runs[0].name, state="done")
    assert SweepDir.holds_sweep(sweep.path) and json.loads(sweep.manifest.read_text())["preset"] == "toy"
    assert _Status(sweep).data[spec.runs[0].name]["state"] == "done"
    runs = load_runs([sweep.path])
    assert [r.name for r in runs] == [r.name for r in spec.runs[:-1]]
    assert runs[2].setting == "g model.utd_mult=10 (overlay=tiny)" and runs[2].seed == 0
    assert runs[2].run_dir == sweep.run_dir(spec.runs[2].name) and list(runs[2].col("eval_return")) == [0.0, 200.0]
    assert [r.name for r in load_runs([sweep.path], partial=True)] == [r.name for r in spec.runs]
    assert set(finished_runs(sweep.path).values()) == {sweep.run_dir(r.name).resolve() for r in spec.runs[:-1]}


def test_a_sweep_dir_of_the_old_format_still_reads(tmp_path):
    d = tmp_path / "runs" / "g-x-s0"  # written by hand, as sweeps before SweepDir wrote it
    d.mkdir(parents=True)
    (d / "metrics.csv").write_text("env_step,eval_return\n1,5.0\n")
    (d / "done.json").write_text("{}")
    run = {"name": "g-x-s0", "group": "g", "algo": "sac", "task": "x", "seed": 0, "axes": {}, "settings": []}
    (tmp_path / "manifest.json").write_text(json.dumps({"preset": "p", "runs": [run], "overrides": []}))
    (tmp_path / "status.json").write_text(json.dumps({"g-x-s0": {"state": "done"}}))
    sweep = SweepDir(tmp_path)
    assert sweep.read_manifest()["runs"] == [run] and sweep.read_status()["g-x-s0"]["state"] == "done"
    assert [r.run_dir for r in load_runs([tmp_path])] == [d]


def test_settings_naming_another_runs_files_are_declared_by_the_configs():
    """What ``validate_runs`` leaves for a run's start: fields marked ``setting(..., run_path=True)``."""
    assert run_path_keys() == {"init.policy", "diag.reserved_buffer", "autombpo.controller", "stream"}  # registered
    runs = {r.group: r for r in expand("fig15").runs}
    assert runs["controller"].algo == "autombpo" and runs["reset"].algo == "mbpo"


def test_the_report_asks_the_registry_for_the_model_utd_axes():
    assert utd_axes() == {"model.utd_mult": "1", "utd_mult": "1"}


def test_a_kept_config_missing_a_later_setting_is_keyed_at_that_settings_default(tmp_path):
    import yaml

    from primacy.algos import algorithm
    from primacy.config import build_config, to_yaml
    from primacy.drivers.sweep.runner import _key_of

    spec, sweep = _spec(), SweepDir(tmp_path / "old")
    _write_manifest(spec, sweep.path, [])
    run = spec.runs[2]
    again = RunSpec(run.name, "g", "mbpo", "Hopper-v5", 0, run.axes, ["env=Hopper-v5", "model.utd_mult=10", "seed=0"])
    kept = yaml.safe_load(to_yaml(build_config(algorithm("mbpo"), again.settings, check=False)))
    del kept["diag"]["reserved_last"]  # a setting added after the run was kept (its default: the old behaviour)
    d = RunDir(sweep.run_dir(run.name))
    d.path.mkdir(parents=True)
    d.write_config(yaml.safe_dump(kept))
    d.write_meta("mbpo")
    d.write_done(2000, 1.0)
    index = finished_runs(tmp_path / "new")  # a sibling sweep's index
    assert index[_key_of(again)] == d.path.resolve()
    other = RunSpec(run.name, "g", "mbpo", "Hopper-v5", 0, run.axes, ["env=Hopper-v5", "model.utd_mult=5", "seed=0"])
    assert _key_of(other) not in index
