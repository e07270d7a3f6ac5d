"""The primacy-bias probe (issue 24): MBPO's model training along a recorded stream, resumable, refused clearly."""

import json
import subprocess
import sys
import time

import pytest
import torch

from primacy import api
from primacy.api import open_run
from primacy.config import ConfigError, build_config
from primacy.data.replay_file import load_replay
from primacy.mbpo.cadence import Cadence
from primacy.mbpo.config import MBPOConfig
from primacy.mbpo.dynamics import ProbabilisticEnsemble
from primacy.mbpo.trainer import make_optimizer, train_ensemble
from primacy.nn.reset import reset_
from primacy.run.logger import read_metrics
from primacy.run.seeding import Seeds, init_per_seed

TINY = ["env=Hopper-v5", "overlay=tiny", "run.tensorboard=false"]


@pytest.fixture(scope="module")
def stream(tmp_path_factory):
    """A recorded stream: the 600-transition D_env of a tiny SAC run on Hopper, oldest first."""
    d = tmp_path_factory.mktemp("stream")
    run = open_run("sac", ["env=Hopper-v5", "overlay=tiny", "total_steps=600", "replay.save=true", f"run.dir={d}",
                           "run.tensorboard=false"])
    run.train()
    run.shells[0].close()
    return d / "replay.npz"


def _probe(tmp_path, stream, *extra: str):
    run = open_run("probe", [*TINY, f"stream={stream}", f"run.dir={tmp_path}", *extra])
    run.train()
    run.shells[0].close()
    return run


def test_the_probe_trains_the_model_as_mbpo_does_on_the_same_d_env(tmp_path, stream):
    """The probe's model after the stream equals MBPO's training functions called by hand on the stream's
    prefixes at MBPO's cadence (same init, generator, trainer, reset operator), bit for bit."""
    run = _probe(tmp_path, stream, "reset.target=model")
    cfg = run.cfg
    mbpo = MBPOConfig(warmup_steps=cfg.warmup_steps, model=cfg.model)
    cadence = Cadence.build(mbpo.warmup_steps, mbpo.model.interval, 0, cfg.reset.every, cfg.total_steps)
    data, _ = load_replay(stream)
    model = ProbabilisticEnsemble(data["obs"].shape[1], data["act"].shape[1], cfg.model, seeds=1)
    optim = make_optimizer(model, cfg.model)
    init_per_seed([cfg.seed], model.init_seed)
    gen = Seeds(cfg.seed, torch.device("cpu"))["main"]
    trainings = resets = 0
    for step in range(1, cfg.total_steps + 1):
        if cadence.model(step):
            train_ensemble(model, optim, [{k: v[:step] for k, v in data.items()}], cfg.model, [gen])
            trainings += 1
        if cadence.reset(step):
            reset_(model.net, cfg.reset, generator=gen, optimizer=optim, block=(0, cfg.model.members))
            resets += 1
    assert (trainings, resets) == (4, 1)  # at 100, 200, 300, 400; a reset at 200 (none at the last step, 400)
    mine, theirs = run.model.state_dict(), model.state_dict()
    assert mine.keys() == theirs.keys() and all(torch.equal(mine[k], theirs[k]) for k in mine)
    rows = read_metrics(tmp_path / "metrics.csv")
    assert [int(r["env_step"]) for r in rows] == [100, 200, 300, 400]
    assert [int(r["model_trainings"]) for r in rows] == [1, 2, 3, 4]
    assert rows[-1]["reset_count"] == "1" and rows[1]["reset_events"] and not rows[2]["reset_events"]
    assert not rows[3]["reset_events"]
    for r in rows:
        for key in ("model_mse_new", "model_mmse_new", "model_mse_buffer", "model_mmse_buffer", "model_srank"):
            assert float(r[key]) > 0, key
        assert float(r["model_mmse_new"]) > float(r["model_mse_new"])  # sampling adds the model's noise


def test_the_newest_window_is_the_next_stretch_of_the_stream(tmp_path, stream):
    """model_mse_new scores exactly stream[step : step + window] with the model as it stands."""
    run = _probe(tmp_path, stream, "total_steps=100")
    data, _ = load_replay(stream)
    window = {k: v[100:150] for k, v in data.items()}
    with torch.no_grad():
        mean, _ = run.model(window["obs"], window["act"], seed=0)
    expected = (window["obs"].unsqueeze(0) + mean[..., 1:] - window["next_obs"]).square().sum(-1).mean()
    row = read_metrics(tmp_path / "metrics.csv")[-1]
    assert float(row["model_mse_new"]) == pytest.approx(float(expected), rel=1e-6)
    assert run.summary({"model_mse_new": float(row["model_mse_new"]), "model_mse_buffer": 0.5, "reset_count": 0}
                       ).startswith("model mse new ")
    assert run.summary({}).startswith("model not trained yet (first training at step ")  # no "nan" before it


def test_the_reserved_buffer_is_scored_on_the_same_fixed_transitions_every_row(tmp_path, stream):
    """diag.reserved_buffer (Sec. 4.2): model_mse_reserved is the model's error on diag.batch transitions of that
    buffer drawn once from the run's seed; without it the column stays empty."""
    from primacy.data.replay_file import fixed_subset

    run = _probe(tmp_path / "with", stream, "total_steps=200", f"diag.reserved_buffer={stream.parent}")
    fixed = fixed_subset(stream.parent, "Hopper-v5", (11, 3), run.cfg.seed, run.cfg.diag.batch)
    with torch.no_grad():
        mean, _ = run.model(fixed["obs"], fixed["act"], seed=0)
    expected = (fixed["obs"].unsqueeze(0) + mean[..., 1:] - fixed["next_obs"]).square().sum(-1).mean()
    rows = read_metrics(tmp_path / "with" / "metrics.csv")
    assert len(rows) == 2 and all(float(r["model_mmse_reserved"]) > 0 for r in rows)
    assert float(rows[-1]["model_mse_reserved"]) == pytest.approx(float(expected), rel=1e-6)
    assert rows[-1]["model_mse_reserved"] != rows[-1]["model_mse_buffer"]  # its own fixed draw, not D_env's
    _probe(tmp_path / "without", stream, "total_steps=200")
    assert {r.get("model_mse_reserved", "") for r in read_metrics(tmp_path / "without" / "metrics.csv")} == {""}


def test_the_reserved_buffer_can_be_its_runs_last_transitions_only(tmp_path, stream, capsys):
    """diag.reserved_last=N draws the reserved transitions from the buffer's newest N only (a run's near-optimal
    end), scored as such; more than the buffer holds is refused with one line before anything runs."""
    from primacy.data.replay_file import fixed_subset, load_replay

    data, _ = load_replay(stream)
    tail = fixed_subset(stream.parent, "Hopper-v5", (11, 3), 0, 50, last=100)
    newest = {tuple(o.tolist()) for o in data["obs"][-100:]}
    assert len(tail["obs"]) == 50 and all(tuple(o.tolist()) in newest for o in tail["obs"])
    assert len(fixed_subset(stream.parent, "Hopper-v5", (11, 3), 0, 500, last=100)["obs"]) == 100
    run = _probe(tmp_path / "tail", stream, "total_steps=200", f"diag.reserved_buffer={stream.parent}",
                 "diag.reserved_last=100")
    fixed = fixed_subset(stream.parent, "Hopper-v5", (11, 3), run.cfg.seed, run.cfg.diag.batch, last=100)
    with torch.no_grad():
        mean, _ = run.model(fixed["obs"], fixed["act"], seed=0)
    expected = (fixed["obs"].unsqueeze(0) + mean[..., 1:] - fixed["next_obs"]).square().sum(-1).mean()
    assert float(read_metrics(tmp_path / "tail" / "metrics.csv")[-1]["model_mse_reserved"]) == pytest.approx(
        float(expected), rel=1e-6)
    from primacy.cli import main

    capsys.readouterr()  # the run's own lines
    with pytest.raises(SystemExit) as exc:
        main(["train", "probe", *TINY, f"stream={stream}", "total_steps=200", f"diag.reserved_buffer={stream.parent}",
              "diag.reserved_last=601", f"run.dir={tmp_path / 'never'}"])
    err = capsys.readouterr().err.strip()
    assert exc.value.code == 2 and "diag.reserved_last=601 is more than the 600 transitions" in err, err
    assert len(err.splitlines()) == 1 and not (tmp_path / "never").exists()


def test_a_killed_probe_resumes_bit_identically(tmp_path, stream):
    ref = tmp_path / "ref"
    settings = [*TINY, f"stream={stream}", "reset.target=model", "seeds=0,1", "run.checkpoint_every=100",
                "refit.at=[200,300]", "refit.max_updates=20"]  # the plasticity test too, on the seed axis
    api.train("probe", [*settings, f"run.dir={ref}/s{{seed}}"])
    run_dir = tmp_path / "run"
    cmd = [sys.executable, "-m", "primacy.cli", "train", "probe", *settings, f"run.dir={run_dir}/s{{seed}}"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    marker = run_dir / "s1" / "checkpoints" / "latest.pt"  # the second seed saves last
    deadline = time.time() + 120
    while time.time() < deadline and not marker.exists():
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    assert not (run_dir / "s0" / "done.json").exists()  # killed part-way (first checkpoint at 100 of 400)
    api.resume(run_dir / "s0", ["run.progress=false"])
    for s in (0, 1):
        mine = [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(run_dir / f"s{s}" / "metrics.csv")]
        theirs = [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(ref / f"s{s}" / "metrics.csv")]
        assert mine == theirs and len(mine) == 4, s
        assert float(mine[-1]["refit_step"]) == 300 and float(mine[-1]["refit_fresh_updates"]) > 0
        assert (run_dir / f"s{s}" / "reset_events.jsonl").read_text() == (ref / f"s{s}" / "reset_events.jsonl"
                                                                           ).read_text()
    assert json.loads((run_dir / "s0" / "done.json").read_text())


def test_bad_streams_are_refused_with_one_line(tmp_path, stream, capsys):
    from primacy.cli import main

    cases = [([], "stream= is required"),
             ([f"stream={tmp_path}"], "no replay.npz there"),
             ([f"stream={stream}", "env=Walker2d-v5"], "is from Hopper-v5, but this run is Walker2d-v5"),
             ([f"stream={stream}", "total_steps=590"], "holds 600 transitions; total_steps=590 and diag.window=50"),
             ([f"stream={stream}", "warmup_steps=500"], "warmup_steps=500 is past total_steps=400")]
    for extra, message in cases:
        settings = [s for s in TINY if not (s.startswith("env=") and any(e.startswith("env=") for e in extra))]
        with pytest.raises(SystemExit) as exc:
            main(["train", "probe", *settings, *extra, f"run.dir={tmp_path / 'never'}"])
        err = capsys.readouterr().err.strip()
        assert exc.value.code == 2 and message in err and len(err.splitlines()) == 1, (extra, err)
    assert not (tmp_path / "never").exists()
    with pytest.raises(ConfigError, match="reset.layers applies to reset.target=model only"):
        build_config("probe", [f"stream={stream}", "reset.layers=last:1"])


def test_the_probe_sweep_records_its_stream_and_reports_error_curves_and_a_table(tmp_path):
    """``primacy sweep probe-smoke``: the SAC run that records the stream, then the probe at 1x / 10x with and
    without reset and the two reset variants at 10x; the report draws the error curves and tables the final
    error on the next window under the preset's labels."""
    from primacy.api import program
    from primacy.drivers.sweep.runner import run_sweep
    from primacy.drivers.sweep.spec import expand
    from primacy.report.build import write_report

    status = run_sweep(expand("probe-smoke", sweep_dir=tmp_path), tmp_path, jobs=2, echo=lambda s: None,
                       lookup=program, seed_axis=True)  # both seeds of a setting in one process
    assert {s["state"] for s in status.values()} == {"done"} and len(status) == 13
    write_report([tmp_path], tmp_path / "report", resamples=200)
    md = (tmp_path / "report" / "tables.md").read_text()
    assert "Final model MSE on the next window" in md
    assert "| SAC (the recorded stream) |" in md, md  # the stream's own run is tabled by its return
    labels = {"model 1× dUTD", "model 1× dUTD + reset", "model 10× dUTD", "model 10× dUTD + reset",
              "model 10× dUTD + reset of all layers", "model 10× dUTD + EMA reset (α = 0.8)"}
    assert set(json.loads((tmp_path / "report" / "summary.json").read_text())["model_only"]["final"]) == labels
    for label in labels:
        assert f"| {label} |" in md, md
    agg = (tmp_path / "report" / "aggregates.md").read_text()
    paired, _, secondary = agg.partition("**Secondary errors**")
    assert paired.count("| Hopper-v5 |") == 15  # every pair of the 6 settings
    assert secondary.count("| Hopper-v5 |") == 15 and "sampled MMSE on D_env (Fig. 7): X − Y" in secondary
    curves = {p.name for p in (tmp_path / "report" / "curves").iterdir()}
    per_group = {f"Hopper-v5-{col}-{group}.png" for col in ("mse_new", "mse_buffer") for group in ("probe", "variant")}
    assert per_group | {"Hopper-v5-mse_new-by-compute.png"} <= curves, curves  # a figure per group, one by compute
    page = (tmp_path / "report" / "index.html").read_text()
    assert "Final model MSE on the next window" in page and "13 runs" in page


def test_a_strided_probe_feeds_every_kth_transition_and_windows_count_fed_ones(tmp_path, stream):
    """``stride=2`` feeds transitions 0, 2, 4, ... of the stream; a stream too short at that stride is refused."""
    run = _probe(tmp_path, stream, "stride=2", "total_steps=250", "warmup_steps=100", "diag.window=25",
                 "diag.every=50")
    data, _ = load_replay(stream)
    fed = run.env_buffers[0].all()
    assert len(run.env_buffers[0]) == 250
    assert all(torch.equal(fed[k], data[k][:500:2]) for k in ("obs", "act", "next_obs"))
    with pytest.raises(ConfigError, match="at stride=3 need"):
        build_config("probe", [*TINY, f"stream={stream}", "stride=3", "total_steps=250", "diag.window=25"])


def _rows(run_dir, prefix: str = "model_") -> list[dict[str, str]]:
    return [{k: v for k, v in r.items() if k.startswith(prefix) or k == "env_step"}
            for r in read_metrics(run_dir / "metrics.csv")]


def test_the_plasticity_test_leaves_the_run_as_it_is_and_scores_the_model_trained_on_and_a_fresh_one(tmp_path,
                                                                                                    stream):
    """``refit.at``: at those fed steps a copy of the run's model and a fresh one train apart from the run (the
    run's rows and final weights are those of a run without the test); the copy starts from the run's weights
    (after one gradient step its error is the run's, the fresh one's is not); each stops at the cap; the same
    run again gives the same numbers."""
    fit = ["reset.target=model", "model.max_epochs=30"]  # a model that has learnt something by step 200
    plain = _probe(tmp_path / "plain", stream, *fit)
    tested = _probe(tmp_path / "tested", stream, *fit, "refit.at=[200,300]", "refit.max_updates=1")
    assert _rows(tmp_path / "plain") == _rows(tmp_path / "tested")
    assert all(torch.equal(a, b) for a, b in zip(plain.model.state_dict().values(),
                                                  tested.model.state_dict().values(), strict=True))
    rows = {int(r["env_step"]): r for r in read_metrics(tmp_path / "tested" / "metrics.csv")}
    assert "refit_step" not in read_metrics(tmp_path / "plain" / "metrics.csv")[0]
    for step in (200, 300):
        row = rows[step]
        assert float(row["refit_step"]) == step
        assert float(row["refit_continued_updates"]) == float(row["refit_fresh_updates"]) == 1
        run_error, continued, fresh = (float(row[k]) for k in ("model_mse_new", "refit_continued_mse_new",
                                                                "refit_fresh_mse_new"))
        assert abs(continued - run_error) < 0.1 * abs(fresh - run_error), (run_error, continued, fresh)
    assert float(rows[400]["refit_step"]) == 300  # the latest test's numbers, said which
    again = _probe(tmp_path / "again", stream, *fit, "refit.at=[200,300]", "refit.max_updates=1")
    assert _rows(tmp_path / "again", "refit_") == _rows(tmp_path / "tested", "refit_")
    assert again.cfg.refit.at == [200, 300]


def test_the_plasticity_test_trains_each_model_to_early_stopping(tmp_path, stream):
    """Without a binding cap each model trains until ``refit.patience`` epochs without a holdout gain: many
    epochs, where the run's own trainings stop at the tiny overlay's 3, so both end well below the run's error."""
    _probe(tmp_path, stream, "refit.at=[400]", "refit.patience=3")
    row = read_metrics(tmp_path / "metrics.csv")[-1]
    epoch = 0.8 * 400 / 64  # one epoch of the tiny model on 400 fed transitions (holdout 20%), about 5 steps
    for who in ("continued", "fresh"):
        assert float(row[f"refit_{who}_updates"]) > 10 * epoch
        assert float(row[f"refit_{who}_mse_new"]) < 0.5 * float(row["model_mse_new"]), row
    assert float(row["refit_fresh_holdout_mse"]) > 0 and float(row["refit_continued_holdout_mse"]) > 0


@pytest.mark.parametrize("bad, match", [("refit.at=[50]", "outside the trained fed steps"),
                                        ("refit.at=[300,200]", "increasing"),
                                        ("refit.patience=0", "refit.patience")])
def test_bad_plasticity_tests_are_refused(stream, bad, match):
    with pytest.raises(ConfigError, match=match):
        build_config("probe", [*TINY, f"stream={stream}", bad])


def test_the_probes_paper_code_overlay_is_mbpos_for_the_model_and_its_reset(stream):
    """``overlay=paper_code`` trains and resets the probe's model as MBPO's overlay does (the same items)."""
    mbpo = build_config("mbpo", ["env=Humanoid-v5", "overlay=paper_code", "reset.target=model"], check=False)
    probe = build_config("probe", ["env=Humanoid-v5", "overlay=paper_code", "reset.target=model"], check=False)
    assert probe.model == mbpo.model
    assert probe.model.utd_rule.value == "repeat" and probe.model.interval == 1000
    for key in ("layers", "init", "optimizer", "members", "alpha"):
        assert getattr(probe.reset, key) == getattr(mbpo.reset, key), key
    assert (probe.reset.layers, probe.reset.init) == ("last:1+head", "torch_default")
    plain = build_config("probe", ["env=Hopper-v5", "overlay=paper_code"], check=False)
    assert plain.reset.layers == build_config("probe", ["env=Hopper-v5"], check=False).reset.layers
