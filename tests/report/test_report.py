"""`primacy report` end to end on a synthetic table9 sweep (metrics written by hand)."""

import json
import re

import pytest

from primacy.cli import main

TASKS = ("Hopper-v5", "Walker2d-v5")


def _sweep(root, preset="table9-smoke", seeds=(0, 1, 2), targets=("none", "model")):
    runs = []
    for task in TASKS:
        for target, bonus in (("none", 0.0), ("model", 100.0)):
            if target not in targets:
                continue
            for seed in seeds:
                name = f"mbpo-{task}-model.utd_mult=10,reset.target={target}-s{seed}"
                d = root / "runs" / name
                d.mkdir(parents=True)
                lines = ["env_step,eval_return,model_mmse_uniform"]
                for i, step in enumerate(range(1000, 8001, 1000)):
                    lines.append(f"{step},{100 * i + bonus + 10 * seed},{1.0 / (i + 1)}")
                (d / "metrics.csv").write_text("\n".join(lines) + "\n")
                (d / "done.json").write_text("{}")
                runs.append({"name": name, "group": "mbpo", "algo": "mbpo", "task": task, "seed": seed,
                             "axes": {"model.utd_mult": 10, "reset.target": target}, "settings": [], "after": []})
    (root / "manifest.json").write_text(json.dumps({"preset": preset, "runs": runs, "overrides": []}))
    return root


def test_report_writes_curves_tables_aggregates_and_html(tmp_path, capsys):
    sweep = _sweep(tmp_path / "sweep")
    out = tmp_path / "report"
    main(["report", str(sweep), "-o", str(out), "--last", "3", "--resamples", "1000"])
    assert "report:" in capsys.readouterr().out
    for task in TASKS:
        for kind in ("return", "mmse_uniform"):
            assert (out / "curves" / f"{task}-{kind}.png").stat().st_size > 1000
            assert (out / "curves" / f"{task}-{kind}.svg").exists()
    md = (out / "tables.md").read_text()
    # seeds score mean(500, 600, 700) + 10*seed -> 600, 610, 620 without reset: mean 610; three seeds: each shown
    assert re.search(r"\| mbpo model.utd_mult=10 reset.target=none \| 610 \[600–620\] n=3: 600 / 610 / 620 \| "
                     r"2631\(1935,3120\) \|", md), md
    assert "**710 [700–720] n=3: 700 / 710 / 720**" in md and "3123(3024,3361)" in md  # ours bolded, Table 9(d)
    assert r"\textbf{710 [700–720] n=3: 700 / 710 / 720}" in (out / "tables.tex").read_text()
    agg = (out / "aggregates.md").read_text()
    assert "IQM" in agg and "P(X > Y)" in agg and "no interval" in agg
    # the paired comparison on the common seeds: every difference -100, the sign-flip floor at n = 3
    assert "| Hopper-v5 | mbpo model.utd_mult=10 reset.target=none | mbpo model.utd_mult=10 reset.target=model | -100" \
        in agg and "0.250 (sign-flip; its floor at n = 3: 0.250)" in agg
    summary = json.loads((out / "summary.json").read_text())
    with_reset = summary["final"]["mbpo model.utd_mult=10 reset.target=model"]["Hopper-v5"]
    assert with_reset["scores"] == [700.0, 710.0, 720.0] and with_reset["paper"]["row"] == "with reset"
    poi = summary["probability_of_improvement"]
    assert poi["mbpo model.utd_mult=10 reset.target=none > mbpo model.utd_mult=10 reset.target=model"][0] == 0.0
    page = (out / "index.html").read_text()
    assert page.count("data:image/png;base64,") == 5  # 2 tasks x 2 + panels
    assert "<b>710 [700–720] n=3: 700 / 710 / 720</b>" in page
    assert (out / "curves" / "panels-return.png").stat().st_size > 1000  # one panel per task (as Fig. 15)



def test_aggregates_print_intervals_from_five_runs_a_task_and_no_block_for_one_setting(tmp_path):
    """Below 5 runs a task the aggregate table prints no interval (a bootstrap over fewer is no 95% CI); from 5 on
    rliable's intervals; one setting divided by its own mean is 1 everywhere, so it gets no aggregate block."""
    few = tmp_path / "few"
    main(["report", str(_sweep(tmp_path / "s3")), "-o", str(few), "--resamples", "200"])
    agg = (few / "aggregates.md").read_text()
    assert "n = 3 runs a task: no intervals below 5" in agg
    assert re.search(r"reset.target=none \| [0-9.]+ \| [0-9.]+ \| [0-9.]+ \|", agg), agg
    many = tmp_path / "many"
    main(["report", str(_sweep(tmp_path / "s5", seeds=range(5))), "-o", str(many), "--resamples", "200"])
    agg = (many / "aggregates.md").read_text()
    assert "stratified bootstrap 95% CIs" in agg and re.search(r"reset.target=none \| [0-9.]+ \([0-9.]+, ", agg)
    one = tmp_path / "one"
    main(["report", str(_sweep(tmp_path / "s1", targets=("none",))), "-o", str(one), "--resamples", "200"])
    assert "Aggregates over tasks" not in (one / "aggregates.md").read_text()

def test_unfinished_runs_are_left_out_unless_partial(tmp_path):
    from primacy.report.build import write_report

    sweep = _sweep(tmp_path / "sweep")
    unfinished = sweep / "runs" / "mbpo-Hopper-v5-model.utd_mult=10,reset.target=none-s0"
    (unfinished / "done.json").unlink()
    write_report([sweep], tmp_path / "r1", last=3, resamples=200)
    summary = json.loads((tmp_path / "r1" / "summary.json").read_text())
    assert summary["final"]["mbpo model.utd_mult=10 reset.target=none"]["Hopper-v5"]["scores"] == [610.0, 620.0]
    write_report([sweep], tmp_path / "r2", last=3, resamples=200, partial=True)
    assert "PARTIAL" in (tmp_path / "r2" / "tables.md").read_text()


def test_report_of_loose_run_dirs_labels_by_differing_keys(tmp_path):
    from primacy.report.load import load_runs

    for i, target in enumerate(("none", "model")):
        d = tmp_path / f"r{i}"
        d.mkdir()
        (d / "config.yaml").write_text(f"env: Hopper-v5\nseed: 0\nreset:\n  target: {target}\nrun:\n  dir: r{i}\n")
        (d / "metrics.csv").write_text("env_step,eval_return\n1000,1\n")
        (d / "done.json").write_text("{}")
    runs = load_runs([tmp_path / "r0", tmp_path / "r1"])
    assert [r.setting for r in runs] == ["reset.target=none", "reset.target=model"]


def test_report_of_nothing_is_one_line_exit_2(tmp_path, capsys):
    import pytest

    with pytest.raises(SystemExit) as exc:
        main(["report", str(tmp_path / "missing")])
    assert exc.value.code == 2 and len(capsys.readouterr().err.strip().splitlines()) == 1


def test_the_report_says_which_overlay_a_cell_used(tmp_path):
    from primacy.report.load import load_runs

    root = _sweep(tmp_path / "sweep")
    manifest = json.loads((root / "manifest.json").read_text())
    manifest["overrides"] = ["overlay=paper_code"]
    (root / "manifest.json").write_text(json.dumps(manifest))
    labels = {r.setting for r in load_runs([root])}
    assert labels == {"mbpo model.utd_mult=10 reset.target=none (overlay=paper_code)",
                      "mbpo model.utd_mult=10 reset.target=model (overlay=paper_code)"}


def test_dmc_report_has_raw_aggregates_the_best_over_utd_view_and_the_papers_numbers(tmp_path):
    from primacy.report.build import write_report

    root, runs = tmp_path / "sweep", []
    score = {("1", "none"): 500, ("5", "none"): 400, ("1", "model"): 450, ("5", "model"): 600}
    for task in ("dmc/cartpole-balance", "dmc/walker-walk"):
        for (utd, target), base in score.items():
            for seed in (0, 1, 2):
                name = f"dreamer-{task.replace('/', '-')}-utd_mult={utd},reset.target={target}-s{seed}"
                d = root / "runs" / name
                d.mkdir(parents=True)
                rows = [f"{step},{base + seed}" for step in range(10_000, 60_001, 10_000)]
                (d / "metrics.csv").write_text("env_step,eval_return\n" + "\n".join(rows) + "\n")
                (d / "done.json").write_text("{}")
                runs.append({"name": name, "group": "dreamer", "algo": "dreamer", "task": task, "seed": seed,
                             "axes": {"utd_mult": int(utd), "reset.target": target}, "settings": [], "after": []})
    (root / "manifest.json").write_text(json.dumps({"preset": "dmc-utd", "runs": runs, "overrides": []}))
    write_report([root], tmp_path / "report", last=2, resamples=200)
    agg = (tmp_path / "report" / "aggregates.md").read_text()
    assert "raw DMC returns" in agg
    # 3 runs a task: our aggregates are printed without an interval (the paper's keep theirs)
    assert agg.count("n = 3 runs a task: no intervals below 5") == 2, agg
    # per ratio, with the paper's Table 10 beside: 1x without reset is 687 (669, 720) there
    assert re.search(r"\| dreamer utd_mult=1 reset.target=none \| 501 \| .*\| 687 \(669, 720\) \|", agg), agg
    # best over ratios: without reset 1x (500s), with reset 5x (600s); the paper's main-text DMC table beside
    assert re.search(r"\| dreamer reset.target=none \(best utd_mult\) \| 501 \| .*\| 762 \(716, 796\)", agg)
    assert re.search(r"\| dreamer reset.target=model \(best utd_mult\) \| 601 \| .*\| 783 \(732, 805\)", agg)
    assert "disagree" in agg


def test_fig15_report_draws_the_controller_training_apart_from_the_returns(tmp_path):
    from primacy.report.build import write_report

    root = _sweep(tmp_path / "sweep", preset="fig15-smoke")
    manifest = json.loads((root / "manifest.json").read_text())
    d = root / "runs" / "controller-Hopper-v5-s0"
    d.mkdir(parents=True)
    (d / "metrics.csv").write_text("env_step,stage_score,stage_score_std\n1,-0.5,0.1\n2,0.25,0.2\n3,0.5,0.1\n")
    (d / "done.json").write_text("{}")
    manifest["runs"].append({"name": d.name, "group": "controller", "algo": "autombpo", "task": "Hopper-v5",
                             "seed": 0, "axes": {}, "settings": [], "after": []})
    (root / "manifest.json").write_text(json.dumps(manifest))
    write_report([root], tmp_path / "report", last=2, resamples=200)
    out = tmp_path / "report"
    assert (out / "curves" / "Hopper-v5-controller.png").stat().st_size > 1000
    assert "controller" not in (out / "tables.md").read_text()  # no eval returns: not a row of the table
    assert (out / "curves" / "panels-return.png").exists()


def _atari_sweep(root, score_last):
    """Two Atari games, evaluations every 10k agent steps whose last one jumps: the rule decides the score."""
    runs = []
    for game in ("atari/pong", "atari/breakout"):
        for seed in (0, 1):
            name = f"dreamer-{game.replace('/', '-')}-reset.target=none-s{seed}"
            d = root / "runs" / name
            d.mkdir(parents=True)
            returns = [0, 0, 0, 0, 0, 0, 0, 0, 0, 50 + seed]  # the evaluations at 10k .. 100k agent steps
            rows = [f"{10_000 * (i + 1)},{r}" for i, r in enumerate(returns)]
            (d / "metrics.csv").write_text("env_step,eval_return\n" + "\n".join(rows) + "\n")
            (d / "done.json").write_text("{}")
            runs.append({"name": name, "group": "dreamer", "algo": "dreamer", "task": game, "seed": seed,
                         "axes": {"reset.target": "none"}, "settings": [], "after": []})
    manifest = {"preset": "atari100k", "runs": runs, "overrides": []}
    if score_last is not None:
        manifest["score_last"] = score_last
    (root / "manifest.json").write_text(json.dumps(manifest))
    return root


def test_the_atari_sweep_is_scored_by_its_declared_rule_and_the_report_says_so(tmp_path):
    from primacy.drivers.sweep.spec import expand
    from primacy.report.build import write_report

    assert expand("atari100k").score_last == 1 and expand("atari100k-smoke").score_last == 1
    assert expand("dmc").score_last == 1 and expand("table9").score_last is None  # MBPO: the default mean of 5
    write_report([_atari_sweep(tmp_path / "sweep", 1)], tmp_path / "report", resamples=200)
    summary = json.loads((tmp_path / "report" / "summary.json").read_text())
    assert summary["final"]["dreamer reset.target=none"]["atari/pong"]["scores"] == [50.0, 51.0]  # the last row
    md = (tmp_path / "report" / "tables.md").read_text()
    assert "the last evaluation of each run (the scoring rule of sweep preset atari100k)" in md
    assert "the last evaluation of each run" in (tmp_path / "report" / "index.html").read_text()
    # an explicit --last wins and says so; a sweep that declares nothing keeps the mean of the last 5
    write_report([tmp_path / "sweep"], tmp_path / "r5", last=5, resamples=200)
    assert json.loads((tmp_path / "r5" / "summary.json").read_text())["final"]["dreamer reset.target=none"][
        "atari/pong"]["scores"] == [10.0, 10.2]
    assert "(--last 5)" in (tmp_path / "r5" / "tables.md").read_text()
    write_report([_atari_sweep(tmp_path / "old", None)], tmp_path / "r0", resamples=200)
    assert "the mean of the last 5 evaluations of each run (the default)" in (tmp_path / "r0" / "tables.md").read_text()


def test_a_sweeps_plan_is_printed_and_only_its_pairs_are_tested_in_its_order(tmp_path):
    """A manifest's plan (the preset's ``plan:``) is printed above the paired table, which tests its pairs as
    X − Y in the plan's order (here the reset first: +100, not the −100 of every pair) with the detectable
    effect at n beside it."""
    sweep = _sweep(tmp_path / "sweep")
    manifest = json.loads((sweep / "manifest.json").read_text())
    manifest["plan"] = {"score": "the mean of the last 3.", "test": "paired t and sign flips.",
                        "power": "3 pairs detect 3.1 sd.",
                        "compare": [["mbpo model.utd_mult=10 reset.target=model",
                                     "mbpo model.utd_mult=10 reset.target=none"]]}
    (sweep / "manifest.json").write_text(json.dumps(manifest))
    main(["report", str(sweep), "-o", str(tmp_path / "out"), "--last", "3", "--resamples", "200"])
    agg = (tmp_path / "out" / "aggregates.md").read_text()
    assert ("**Plan** (sweep preset table9-smoke, fixed before the runs). Score: the mean of the last 3. Test: "
            "paired t and sign flips. Power: 3 pairs detect 3.1 sd.") in agg
    rows = [ln for ln in agg.splitlines() if ln.startswith("| Hopper-v5 | mbpo")]
    assert len(rows) == 1 and rows[0].startswith(
        "| Hopper-v5 | mbpo model.utd_mult=10 reset.target=model | mbpo model.utd_mult=10 reset.target=none | +100 ")
    assert "| 0 | 1.00 (3 × 3 runs) |" in rows[0]  # every difference 100: no spread, any effect detectable


def test_the_plasticity_test_is_tabled_per_step_and_paired_over_seeds(tmp_path):
    """Runs with the probe's ``refit_*`` columns get a table: per test step the continued and the fresh model's
    error (each seed's value) and continued − fresh paired over seeds; then the mean over the steps."""
    root = tmp_path / "sweep"
    runs = []
    for seed in (0, 1, 2):
        name = f"fixed-Hopper-v5-model.utd_mult=10-s{seed}"
        d = root / "runs" / name
        d.mkdir(parents=True)
        lines = ["env_step,model_mse_new,refit_step,refit_continued_mse_new,refit_fresh_mse_new,"
                 "refit_continued_holdout_mse,refit_fresh_holdout_mse"]
        for step in (100, 200, 300, 400):
            tested = step if step in (200, 400) else 200  # the row after a test repeats its numbers
            lines.append(f"{step},{1.0},{tested},{0.5 + tested / 1000 + seed / 100},{0.4 + seed / 100},0.2,0.1")
        (d / "metrics.csv").write_text("\n".join(lines) + "\n")
        (d / "done.json").write_text("{}")
        runs.append({"name": name, "group": "fixed", "algo": "probe", "task": "Hopper-v5", "seed": seed,
                     "axes": {"model.utd_mult": 10}, "settings": [], "after": []})
    (root / "manifest.json").write_text(json.dumps({"preset": "toy", "runs": runs, "overrides": []}))
    main(["report", str(root), "-o", str(tmp_path / "out"), "--resamples", "200"])
    agg = (tmp_path / "out" / "aggregates.md").read_text()
    assert "**Plasticity test: MSE on the next window**" in agg and "**Plasticity test: holdout MSE (D_env)**" in agg
    assert "| Hopper-v5 | fixed model.utd_mult=10 | 200 | 0.71 (0.7 / 0.71 / 0.72) | 0.41 (0.4 / 0.41 / 0.42) | +0.3 " \
        in agg, agg
    assert "| Hopper-v5 | fixed model.utd_mult=10 | 400 | 0.91 (0.9 / 0.91 / 0.92) |" in agg
    assert "| Hopper-v5 | fixed model.utd_mult=10 | mean of the 2 | 0.81 (0.8 / 0.81 / 0.82) | 0.41 " in agg
    assert "0.250 (sign-flip; its floor at n = 3: 0.250)" in agg


def test_probe_runs_of_several_groups_get_a_figure_per_group_and_one_against_compute(tmp_path):
    root = tmp_path / "sweep"
    runs = []
    for group in ("fixed", "early"):
        for seed in (0, 1):
            name = f"{group}-Hopper-v5-model.utd_mult=10-s{seed}"
            d = root / "runs" / name
            d.mkdir(parents=True)
            rows = [f"{s},{1.0 / s + seed},{s * 10}" for s in (100, 200, 300)]
            (d / "metrics.csv").write_text("env_step,model_mse_new,model_updates_total\n" + "\n".join(rows) + "\n")
            (d / "done.json").write_text("{}")
            runs.append({"name": name, "group": group, "algo": "probe", "task": "Hopper-v5", "seed": seed,
                         "axes": {"model.utd_mult": 10}, "settings": [], "after": []})
    (root / "manifest.json").write_text(json.dumps({"preset": "toy", "runs": runs, "overrides": []}))
    main(["report", str(root), "-o", str(tmp_path / "out"), "--resamples", "200"])
    drawn = {p.name for p in (tmp_path / "out" / "curves").glob("*.png")}
    assert {"Hopper-v5-mse_new-fixed.png", "Hopper-v5-mse_new-early.png", "Hopper-v5-mse_new-by-compute.png"} <= drawn
    assert "Hopper-v5-mse_new.png" not in drawn


def test_a_groups_figure_draws_the_baselines_its_plan_compares_it_against(tmp_path):
    """A group whose setting the plan compares against a setting of another group draws that baseline in its own
    figure too (after its own settings); a group with no such pair draws only itself."""
    from primacy.report.build import figure_parts
    from primacy.report.figures import settings_by_task
    from primacy.report.load import load_runs

    root = tmp_path / "sweep"
    runs = []
    for group, target in (("fixed", "none"), ("fixed", "model"), ("layers", "model")):
        name = f"{group}-Hopper-v5-reset.target={target}-s0"
        d = root / "runs" / name
        d.mkdir(parents=True)
        (d / "metrics.csv").write_text("env_step,model_mse_new\n100,1.0\n200,0.5\n")
        (d / "done.json").write_text("{}")
        runs.append({"name": name, "group": group, "algo": "probe", "task": "Hopper-v5", "seed": 0,
                     "axes": {"reset.target": target}, "settings": [], "after": []})
    plan = {"score": "s.", "test": "t.", "power": "p.",
            "compare": [["layers reset.target=model", "fixed reset.target=model"],
                        ["fixed reset.target=model", "fixed reset.target=none"]]}
    (root / "manifest.json").write_text(json.dumps({"preset": "toy", "runs": runs, "overrides": [], "plan": plan}))
    settings = settings_by_task(load_runs([root]))["Hopper-v5"]
    parts = dict(figure_parts(settings, plan))
    assert list(parts) == ["-fixed", "-layers"]
    assert list(parts["-layers"]) == ["layers reset.target=model", "fixed reset.target=model"]
    assert list(parts["-fixed"]) == ["fixed reset.target=none", "fixed reset.target=model"]
    assert list(dict(figure_parts(settings, None))["-layers"]) == ["layers reset.target=model"]


def test_runs_of_the_model_alone_get_their_secondary_errors_on_the_plans_pairs(tmp_path):
    """The probe's other errors (sampled MMSE, the error on D_env) are compared on the plan's pairs and the
    score's rows, labelled as not the score; a column no run logged gets no column in the table."""
    root = tmp_path / "sweep"
    runs = []
    for target, shift in (("none", 0.0), ("model", 0.1)):
        for seed in (0, 1, 2):
            name = f"fixed-Hopper-v5-reset.target={target}-s{seed}"
            d = root / "runs" / name
            d.mkdir(parents=True)
            lines = ["env_step,model_mse_new,model_mmse_new,model_mse_buffer,model_mmse_buffer,model_mse_reserved"]
            for step in (100, 200, 300):
                # the last 2 rows are scored (the first is far off): there the reset arm's mmse_buffer is 0.1 above
                lines.append(f"{step},1.0,2.0,0.5,{0.3 + (shift + seed / 100 if step > 100 else 5.0)},")
            (d / "metrics.csv").write_text("\n".join(lines) + "\n")
            (d / "done.json").write_text("{}")
            runs.append({"name": name, "group": "fixed", "algo": "probe", "task": "Hopper-v5", "seed": seed,
                         "axes": {"reset.target": target}, "settings": [], "after": []})
    plan = {"score": "s.", "test": "t.", "power": "p.",
            "compare": [["fixed reset.target=model", "fixed reset.target=none"]]}
    (root / "manifest.json").write_text(json.dumps({"preset": "toy", "runs": runs, "overrides": [], "plan": plan,
                                                    "score_last": 2}))
    main(["report", str(root), "-o", str(tmp_path / "out"), "--last", "2", "--resamples", "200"])
    agg = (tmp_path / "out" / "aggregates.md").read_text()
    assert "**Secondary errors** (not the plan's score" in agg, agg
    head = next(ln for ln in agg.splitlines() if ln.startswith("| task | X | Y | sampled MMSE"))
    assert "sampled MMSE on D_env (Fig. 7): X − Y" in head and "reserved" not in head  # never logged
    row = next(ln for ln in agg.splitlines() if ln.startswith("| Hopper-v5 | fixed reset.target=model |")
               and "n = 3, p =" in ln)
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[3] == "+0 (+0, +0), n = 3, p = 1.00 / 1.000"  # sampled MMSE on the next window: equal
    assert cells[5].startswith("+0.1 (+0.1, +0.1), n = 3, p = 0.00 / 0.250"), cells  # the scored rows only


def test_a_plan_may_score_another_error_of_its_runs(tmp_path):
    """``plan.column`` scores the plan's pairs on another logged error (here the reserved buffer's): the table and
    the paired comparison read that column, and the algorithm's own score becomes a secondary error."""
    root = tmp_path / "sweep"
    runs = []
    for target, shift in (("none", 0.0), ("model", -0.2)):
        for seed in (0, 1, 2):
            name = f"fixed-Hopper-v5-reset.target={target}-s{seed}"
            d = root / "runs" / name
            d.mkdir(parents=True)
            rows = [f"{step},1.0,{0.9 + shift + seed / 100}" for step in (100, 200)]
            (d / "metrics.csv").write_text("env_step,model_mse_new,model_mse_reserved\n" + "\n".join(rows) + "\n")
            (d / "done.json").write_text("{}")
            runs.append({"name": name, "group": "fixed", "algo": "probe", "task": "Hopper-v5", "seed": seed,
                         "axes": {"reset.target": target}, "settings": [], "after": []})
    stream = root / "runs" / "stream-Hopper-v5-s0"  # a SAC run beside them keeps its own score, the return
    stream.mkdir(parents=True)
    (stream / "metrics.csv").write_text("env_step,eval_return\n100,5.0\n200,7.0\n")
    (stream / "done.json").write_text("{}")
    runs.append({"name": stream.name, "group": "stream", "algo": "sac", "task": "Hopper-v5", "seed": 0, "axes": {},
                 "settings": [], "after": []})
    plan = {"column": "model_mse_reserved", "score": "s.", "test": "t.", "power": "p.",
            "compare": [["fixed reset.target=model", "fixed reset.target=none"]]}
    (root / "manifest.json").write_text(json.dumps({"preset": "toy", "runs": runs, "overrides": [], "plan": plan}))
    main(["report", str(root), "-o", str(tmp_path / "out"), "--last", "2", "--resamples", "200"])
    md = (tmp_path / "out" / "tables.md").read_text()
    assert "| stream | **6 n=1** |" in md, md
    assert "**Final MSE on the reserved buffer (lower is better)" in md, md
    assert "| fixed reset.target=model | **0.71 [0.7–0.72] n=3: 0.7 / 0.71 / 0.72** |" in md, md
    agg = (tmp_path / "out" / "aggregates.md").read_text()
    paired = next(ln for ln in agg.splitlines() if ln.startswith("| Hopper-v5 | fixed reset.target=model |"))
    assert paired.split("|")[4].strip().startswith("-0.2 (t 95%: -0.2, -0.2), n = 3 pairs"), paired
    head = next(ln for ln in agg.splitlines() if ln.startswith("| task | X | Y |") and "X − Y |" in ln
                and "MSE on the next window" in ln)
    assert "reserved" not in head  # the score is not among its own secondary errors


def test_a_plan_column_no_run_logs_is_refused(tmp_path):
    from primacy.drivers.sweep.spec import expand
    from primacy.errors import ConfigError

    preset = tmp_path / "toy.yaml"
    preset.write_text("seeds: [0]\ntasks: [Hopper-v5]\ngroups:\n  fixed:\n    algo: probe\n"
                      "plan: {column: eval_return, score: s, test: t, power: p, compare: [[fixed, fixed]]}\n")
    with pytest.raises(ConfigError, match="plan.column 'eval_return' is no error its runs' algorithms log"):
        expand(str(preset), sweep_dir=tmp_path / "x")


def test_the_plasticity_tests_gap_is_compared_across_the_plans_pairs(tmp_path):
    """Under each plasticity table, for the plan's pairs, X's continued − fresh minus Y's per seed (each run's mean
    over its test steps), paired over seeds: here 10x's gap is 0.1 below 1x's on every seed."""
    root = tmp_path / "sweep"
    runs = []
    for utd, gap in ((1, 0.0), (10, -0.1)):
        for seed in (0, 1, 2):
            name = f"fixed-Hopper-v5-model.utd_mult={utd}-s{seed}"
            d = root / "runs" / name
            d.mkdir(parents=True)
            lines = ["env_step,model_mse_new,refit_step,refit_continued_mse_new,refit_fresh_mse_new,"
                     "refit_continued_holdout_mse,refit_fresh_holdout_mse"]
            for step in (200, 400):
                lines.append(f"{step},1.0,{step},{0.5 + gap + seed / 100},0.5,0.2,0.2")
            (d / "metrics.csv").write_text("\n".join(lines) + "\n")
            (d / "done.json").write_text("{}")
            runs.append({"name": name, "group": "fixed", "algo": "probe", "task": "Hopper-v5", "seed": seed,
                         "axes": {"model.utd_mult": utd}, "settings": [], "after": []})
    plan = {"score": "s.", "test": "t.", "power": "p.",
            "compare": [["fixed model.utd_mult=10", "fixed model.utd_mult=1"]]}
    (root / "manifest.json").write_text(json.dumps({"preset": "toy", "runs": runs, "overrides": [], "plan": plan}))
    main(["report", str(root), "-o", str(tmp_path / "out"), "--resamples", "200"])
    agg = (tmp_path / "out" / "aggregates.md").read_text()
    pair = "| Hopper-v5 | fixed model.utd_mult=10 | fixed model.utd_mult=1 |"
    rows = [ln for ln in agg.splitlines() if ln.startswith(pair) and "n = 3 pairs" in ln and ln.count("|") == 5]
    assert len(rows) == 2, agg  # one under each measure's table
    assert rows[0].split("|")[4].strip().startswith("-0.1 (t 95%: -0.1, -0.1), n = 3 pairs"), rows[0]
    assert rows[1].split("|")[4].strip().startswith("+0 "), rows[1]  # the holdout gaps are equal
