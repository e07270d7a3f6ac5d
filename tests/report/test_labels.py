"""Sweep presets name their settings in the paper's wording; sweep curves mark the resets."""

import json

import pytest

from primacy.config import ConfigError
from primacy.drivers.sweep.spec import expand
from primacy.report.build import write_report


def test_every_preset_names_every_setting_and_no_two_share_a_name():
    from primacy.drivers.sweep.spec import list_presets

    for name in list_presets():
        spec = expand(name)
        assert all(r.display for r in spec.runs), name
        settings = {(r.group, json.dumps(r.axes, sort_keys=True)): r.display for r in spec.runs}
        assert len(set(settings.values())) == len(settings), (name, settings)
    labels = {r.display for r in expand("table9").runs}
    assert {"MBPO 1× dUTD", "MBPO 10× dUTD + reset"} <= labels
    assert {r.display for r in expand("table12").runs} >= {"MBPO 10× dUTD + reset (last 2 layers)"}


def test_a_label_that_leaves_out_an_axis_is_refused(tmp_path, monkeypatch):
    preset = tmp_path / "mine.yaml"
    preset.write_text("groups:\n  g:\n    axes: {model.utd_mult: [1, 10], reset.target: [none, model]}\n"
                      "labels:\n  g: \"MBPO {model.utd_mult}x\"\n")
    monkeypatch.setattr("primacy.drivers.sweep.spec._preset_dir", lambda: tmp_path)
    with pytest.raises(ConfigError, match=r"labels.g does not name its axis reset.target"):
        expand("mine")


def _synthetic_sweep(root, runs) -> None:
    """table9-smoke runs with made-up curves: +100 with reset, resets logged at 300 and 600."""
    for r in runs:
        d = root / "runs" / r.name
        d.mkdir(parents=True)
        bonus = 100 if r.axes["reset.target"] == "model" else 0
        lines = ["env_step,eval_return,reset_events"]
        for i, step in enumerate(range(100, 601, 100)):
            event = "all 7 members, layers last:2" if bonus and step in (300, 600) else ""
            lines.append(f"{step},{10 * i + bonus + r.seed},{event}")
        (d / "metrics.csv").write_text("\n".join(lines) + "\n")
        (d / "done.json").write_text("{}")
    (root / "manifest.json").write_text(json.dumps({"preset": "table9-smoke", "runs": [r.to_json() for r in runs],
                                                    "overrides": []}))


def test_the_report_uses_the_presets_labels_and_marks_resets(tmp_path):
    root = tmp_path / "sweep"
    _synthetic_sweep(root, [r for r in expand("table9-smoke").runs if r.axes["model.utd_mult"] == 10])
    write_report([root], tmp_path / "report", last=2, resamples=200)
    md = (tmp_path / "report" / "tables.md").read_text()
    assert "| MBPO 10× dUTD + reset |" in md and "| MBPO 10× dUTD |" in md, md
    assert r"MBPO 10$\times$ dUTD + reset" in (tmp_path / "report" / "tables.tex").read_text()
    assert "MBPO 10× dUTD + reset" in (tmp_path / "report" / "index.html").read_text()
    from primacy.report.load import load_runs

    loaded = load_runs([root])
    assert {r.setting: r.resets for r in loaded if r.seed == 0} == {"MBPO 10× dUTD": [],
                                                                    "MBPO 10× dUTD + reset": [300, 600]}
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from primacy.report.figures import _draw, settings_by_task

    fig, ax = plt.subplots()
    assert _draw(ax, settings_by_task(loaded)["Hopper-v5"], "eval_return") == 2
    marks = [line for line in ax.lines if line.get_marker() == "v" and len(line.get_xdata())]
    assert len(marks) == 1 and list(marks[0].get_xdata()) == [300, 600]
    assert [t.get_text() for t in ax.legend().get_texts()][-1] == "reset"
    plt.close(fig)


def test_run_directories_of_a_sweep_keep_its_labels_when_reported_one_by_one(tmp_path):
    """``primacy report SWEEP/runs/NAME ...``: a sweep's runs keep the preset's labels; a run directory that
    no manifest lists keeps the key=value label; a run given twice (its sweep and itself) counts once."""
    from primacy.report.load import load_runs

    root = tmp_path / "sweep"
    runs = [r for r in expand("table9-smoke").runs if r.axes["model.utd_mult"] == 10]
    _synthetic_sweep(root, runs)
    for r in runs:
        (root / "runs" / r.name / "config.yaml").write_text(f"env: {r.task}\nseed: {r.seed}\n")
    stray = root / "runs" / "by-hand"  # beside the sweep's runs, in no manifest
    stray.mkdir()
    (stray / "config.yaml").write_text("env: Hopper-v5\nseed: 0\nreset:\n  target: model\n")
    (stray / "metrics.csv").write_text("env_step,eval_return\n100,1\n")
    (stray / "done.json").write_text("{}")
    with_reset = [root / "runs" / r.name for r in runs if r.axes["reset.target"] == "model"]
    loaded = load_runs([*with_reset, stray])
    assert sorted(r.setting for r in loaded if r.run_dir != stray) == ["MBPO 10× dUTD + reset"] * len(with_reset)
    assert [r.setting for r in loaded if r.run_dir == stray] == ["run"]  # no key differs among loose dirs
    again = load_runs([root, *with_reset])
    assert len(again) == len(runs) and {r.setting for r in again} == {"MBPO 10× dUTD", "MBPO 10× dUTD + reset"}


def test_the_best_over_utd_rows_join_the_settings_labels(tmp_path):
    root = tmp_path / "sweep"
    _synthetic_sweep(root, expand("table9-smoke").runs)
    write_report([root], tmp_path / "report", last=2, resamples=200)
    agg = (tmp_path / "report" / "aggregates.md").read_text()
    assert "| MBPO 1×/10× dUTD (best per task) |" in agg and "| MBPO 1×/10× dUTD + reset (best per task) |" in agg, agg
    assert "reset.target=" not in agg
