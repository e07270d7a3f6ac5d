"""Sweeps: preset expansion, the local pool (failures, restart, resume) and the Ray backend."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from primacy.api import program
from primacy.cli import main
from primacy.config import ConfigError
from primacy.drivers.sweep.runner import run_sweep
from primacy.drivers.sweep.spec import expand, list_presets
from primacy.errors import RunError

PAPER = ["fig2", "fig3", "fig4", "sec42", "table9", "table11", "table12", "table13", "table14"]


def test_every_paper_preset_and_its_smoke_variant_expand_and_validate():
    from primacy.drivers.sweep.runner import validate_runs

    assert set(list_presets()) >= {*PAPER, *(f"{p}-smoke" for p in PAPER)}
    sizes = {"fig2": 20, "fig3": 50, "fig4": 10, "sec42": 44, "table9": 160, "table11": 160, "table12": 80,
             "table13": 100, "table14": 320}
    for name, n in sizes.items():
        assert len(expand(name).runs) == n, name
        smoke = expand(f"{name}-smoke")
        assert 0 < len(smoke.runs) <= 12 and {r.seed for r in smoke.runs} <= {0, 1}
        assert all("overlay=tiny" in r.settings for r in smoke.runs)
        validate_runs(smoke)
    fig15 = expand("fig15")  # per task: 1 baseline, 1 controller training, 5 driven runs, 5 reset runs
    assert len(fig15.runs) == 48 and {r.algo for r in fig15.runs} == {"mbpo", "autombpo"}
    with pytest.raises(ConfigError, match="unknown algorithm 'autombpo'"):  # a driver: the registry lacks it
        validate_runs(expand("fig15-smoke"))
    validate_runs(expand("fig15-smoke"), program)  # the command line's lookup knows the drivers
    parity = expand("bf16")  # 2 tasks x (fp32, bf16) x 5 seeds; both precisions of agent and model together
    assert len(parity.runs) == 20 and {r.group for r in parity.runs} == {"fp32", "bf16"}
    for run in parity.runs:
        assert {f"agent.precision={run.group}", f"model.precision={run.group}"} <= set(run.settings)
    validate_runs(expand("bf16-smoke"))


def test_fig15_smoke_chains_baseline_controller_training_and_driven_runs(tmp_path):
    status = run_sweep(expand("fig15-smoke", sweep_dir=tmp_path), tmp_path, jobs=2, echo=lambda s: None, lookup=program)
    assert {s["state"] for s in status.values()} == {"done"} and len(status) == 4
    runs = tmp_path / "runs"
    assert (runs / "controller-Hopper-v5-s0" / "controller.pt").exists()
    assert [p.name for p in (runs / "controller-Hopper-v5-s0" / "stages" / "stage-01" / "runs").iterdir()] == ["run00"]
    decisions = json.loads((runs / "autombpo-Hopper-v5-s0" / "autombpo_decisions.json").read_text())
    assert decisions["decisions"] and decisions["horizon"] == 600  # the training runs' length
    assert (runs / "reset-Hopper-v5-s0" / "reset_events.jsonl").read_text().strip()


def test_names_settings_and_order():
    spec = expand("fig3", ["eval.episodes=3"], sweep_dir="/x")
    run = next(r for r in spec.runs if r.name == "model_utd-Hopper-v5-model.utd_mult=10-s4")
    assert run.algo == "mbpo" and run.seed == 4 and run.axes == {"model.utd_mult": 10}
    assert run.settings == ["env=Hopper-v5", "model.utd_mult=10", "eval.episodes=3", "seed=4"]
    assert run.label() == "model_utd model.utd_mult=10"
    preinit = next(r for r in expand("fig4", sweep_dir="/x").runs if r.group == "preinit" and r.seed == 2)
    assert "init.policy=/x/runs/random-Hopper-v5-s2" in preinit.settings and preinit.after == ["random"]
    linked = next(r for r in expand("table11").runs if "1+1" in r.name)
    assert "model.members=1" in linked.settings and "model.elites=1" in linked.settings


def test_bad_sweeps_are_refused(tmp_path):
    with pytest.raises(ConfigError, match="unknown sweep preset"):
        expand("fig99")
    with pytest.raises(ConfigError, match="is an axis of sweep"):
        expand("fig3", ["agent.utd=3"])
    for key in ("env=Walker2d-v5", "seed=3", "run.dir=x"):
        with pytest.raises(ConfigError, match="is set per run by the sweep"):
            expand("fig4", [key])
    bad = {"cycle.yaml": "groups:\n  a: {after: [b]}\n  b: {after: [a]}\n",
           "yaml.yaml": "groups: [unclosed\n",
           "seeds.yaml": "seeds: 3\ngroups:\n  a: {}\n",
           "placeholder.yaml": "groups:\n  a: {settings: ['init.policy={nope}']}\n",
           "linked.yaml": "groups:\n  a: {axes: {model.members+model.elites: ['3+2']}}\n",
           "plan_keys.yaml": "groups:\n  a: {}\nplan: {score: s, test: t}\n",
           "plan_label.yaml": "groups:\n  a: {axes: {agent.utd: [1, 2]}}\nplan: {score: s, test: t, power: p, "
                              "compare: [[a agent.utd=1, a agent.utd=3]]}\n"}
    messages = ["circular `after`", "not valid YAML", "seeds must be", "unknown placeholder", "list of 2 values",
                "plan needs exactly score, test, power and compare",
                "plan.compare names 'a agent.utd=3', which is no setting's label; the labels are: a agent.utd=1; "
                "a agent.utd=2"]
    for (name, text), message in zip(bad.items(), messages, strict=True):
        (tmp_path / name).write_text(text)
        with pytest.raises(ConfigError, match=message):
            expand(str(tmp_path / name))


def test_dry_run_writes_nothing(tmp_path, capsys):
    main(["sweep", "fig2-smoke", "--dir", str(tmp_path / "s"), "--dry-run"])
    out = capsys.readouterr().out
    assert "8 runs" in out and "[new   ] sac-Hopper-v5-reset.target=agent-s1" in out
    assert not (tmp_path / "s").exists()


def test_bad_setting_exits_2_before_any_run(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["sweep", "fig2-smoke", "--dir", str(tmp_path / "s"), "model.hiden=3"])
    assert exc.value.code == 2 and not (tmp_path / "s").exists()
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


PRESET = """
seeds: [0, 1]
settings: [overlay=tiny, run.tensorboard=false]
groups:
  ok:
    algo: sac
    tasks: [InvertedPendulum-v5]
  broken:                 # its saved policy does not exist: each run fails at start
    algo: sac
    tasks: [InvertedPendulum-v5]
    after: [ok]
    settings: ["init.policy={sweep}/runs/nothing-{seed}"]
"""


def test_failed_runs_are_reported_and_do_not_stop_the_others_then_restart_skips(tmp_path):
    preset = tmp_path / "mini.yaml"
    preset.write_text(PRESET)
    sweep_dir = tmp_path / "sweep"
    lines: list[str] = []
    status = run_sweep(expand(str(preset), sweep_dir=sweep_dir), sweep_dir, jobs=2, threads=1, echo=lines.append)
    assert {k: v["state"] for k, v in status.items()} == {
        "ok-InvertedPendulum-v5-s0": "done", "ok-InvertedPendulum-v5-s1": "done",
        "broken-InvertedPendulum-v5-s0": "failed", "broken-InvertedPendulum-v5-s1": "failed"}
    assert "no policy.pt there" in status["broken-InvertedPendulum-v5-s0"]["error"]
    assert (sweep_dir / "runs" / "ok-InvertedPendulum-v5-s0" / "done.json").exists()
    manifest = json.loads((sweep_dir / "manifest.json").read_text())
    assert [r["name"] for r in manifest["runs"]][:2] == ["ok-InvertedPendulum-v5-s0", "ok-InvertedPendulum-v5-s1"]
    lines.clear()
    status = run_sweep(expand(str(preset), sweep_dir=sweep_dir), sweep_dir, jobs=2, threads=1, echo=lines.append)
    assert status["ok-InvertedPendulum-v5-s1"]["note"] == "finished earlier; skipped"
    assert not any("start" in ln and "ok-" in ln for ln in lines)
    with pytest.raises(ConfigError, match="holds another sweep"):
        run_sweep(expand(str(preset), ["eval.episodes=1"], sweep_dir=sweep_dir), sweep_dir, ["eval.episodes=1"])


def test_runs_start_seed_by_seed_so_a_stopped_sweep_has_every_setting():
    from primacy.drivers.sweep.runner import launch_order

    spec = expand("table9-smoke")  # preset order: every seed of a setting, then the next setting
    assert [r.seed for r in spec.runs[:4]] == [0, 1, 0, 1]
    states = ["new"] * len(spec.runs)
    states[-1] = "resume"  # an interrupted run goes first
    order = [r for r, _ in launch_order(list(zip(spec.runs, states, strict=True)))]
    assert order[0] is spec.runs[-1]
    seeds = [r.seed for r in order[1:]]
    assert seeds == sorted(seeds)  # then seed 0 of every setting before any seed 1
    assert [r.name for r in order[1:] if r.seed == 0] == [r.name for r in spec.runs[:-1] if r.seed == 0]


def test_after_waits_for_its_dependency_and_skips_when_it_failed(tmp_path):
    preset = tmp_path / "chain.yaml"
    preset.write_text("""
seeds: [0]
settings: [overlay=tiny, run.tensorboard=false, total_steps=200]
groups:
  first:
    algo: sac
    tasks: [InvertedPendulum-v5]
  second:                    # reads the policy `first` writes: only works if it waited
    algo: sac
    tasks: [InvertedPendulum-v5]
    after: [first]
    settings: ["init.policy={sweep}/runs/first-{task}-s{seed}"]
""")
    sweep_dir = tmp_path / "sweep"
    status = run_sweep(expand(str(preset), sweep_dir=sweep_dir), sweep_dir, jobs=2, threads=1, echo=lambda _: None)
    assert {v["state"] for v in status.values()} == {"done"}
    spec = expand(str(preset), sweep_dir=tmp_path / "s2")
    # a dependency that fails at run time: its policy file is corrupt
    from primacy.drivers.sweep.spec import RunSpec

    bad_first = RunSpec("first-x-s0", "first", "sac", "InvertedPendulum-v5", 0, {},
                        ["env=InvertedPendulum-v5", "overlay=tiny", "total_steps=200", f"init.policy={tmp_path}"])
    chain = [bad_first,
             RunSpec("second-x-s0", "second", "sac", "InvertedPendulum-v5", 0, {}, spec.runs[1].settings, ["first"]),
             RunSpec("third-x-s0", "third", "sac", "InvertedPendulum-v5", 0, {}, spec.runs[0].settings, ["second"])]
    spec.runs = chain
    status = run_sweep(spec, tmp_path / "s2", jobs=1, threads=1, echo=lambda _: None)
    assert status["first-x-s0"]["state"] == "failed" and "no policy.pt there" in status["first-x-s0"]["error"]
    for name in ("second-x-s0", "third-x-s0"):  # not started: down the whole chain
        assert status[name]["state"] == "failed" and "which had failures" in status[name]["error"]
        assert not (tmp_path / "s2" / "runs" / name).exists()


def _one_run_sweep(tmp_path, settings: str) -> tuple[Path, list[str]]:
    """A sweep of one tiny SAC run with ``settings``: its run directory and the CLI command that starts it."""
    preset = tmp_path / "one.yaml"
    preset.write_text(f"seeds: [0]\nsettings: [overlay=tiny, run.tensorboard=false, {settings}]\n"
                      "groups:\n  ok:\n    algo: sac\n    tasks: [InvertedPendulum-v5]\n")
    sweep_dir = tmp_path / "sweep"
    cmd = [sys.executable, "-m", "primacy.cli", "sweep", str(preset), "--dir", str(sweep_dir),
           "--jobs", "1", "--threads", "1"]
    return sweep_dir / "runs" / "ok-InvertedPendulum-v5-s0", cmd


def test_killed_sweep_resumes_its_interrupted_run(tmp_path):
    run, cmd = _one_run_sweep(tmp_path, "total_steps=1200, agent.utd=2")
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env={**os.environ, "OMP_NUM_THREADS": "1"})
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None and not (run / "checkpoints" / "latest.pt").exists():
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its run, mid-run
    proc.wait()
    assert (run / "checkpoints" / "latest.pt").exists() and not (run / "done.json").exists()
    out = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert out.returncode == 0, out.stderr[-2000:]
    assert "[sweep] resume ok-InvertedPendulum-v5-s0" in out.stdout
    assert (run / "done.json").exists()
    assert " resume " in (run / "log.txt").read_text()
    rows = (run / "metrics.csv").read_text().splitlines()
    assert [r.split(",")[0] for r in rows[1:]] == [str(s) for s in range(200, 1201, 200)]


def test_sigterm_stops_the_runs_of_a_sweep_started_in_the_background(tmp_path):
    """A shell's ``sweep ... &`` starts the sweep with SIGINT ignored, which its runs would inherit: SIGTERM
    must still interrupt them as Ctrl-C does (at once, "interrupted at env step"), not wait 30 s to kill them."""
    run, cmd = _one_run_sweep(tmp_path, "total_steps=5000, agent.utd=8")
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env={**os.environ, "OMP_NUM_THREADS": "1"},
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    deadline = time.time() + 120
    while time.time() < deadline and not (run / "metrics.csv").exists():
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=60)
    assert "interrupted at env step" in (run / "log.txt").read_text()  # not SIGKILLed after the 30 s wait
    assert not (run / "done.json").exists()


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"  # a zombie has exited
    except FileNotFoundError:
        return False


def test_sigkill_of_the_sweep_alone_ends_its_run_and_a_locked_run_is_reported(tmp_path):
    from primacy.run.lock import hold_lock

    # eval.every=5000: the run prints nothing for a long while, so only PR_SET_PDEATHSIG (not a broken
    # pipe at its next print) can end it in time
    run, cmd = _one_run_sweep(tmp_path, "total_steps=5000, agent.utd=8, eval.every=5000")
    sweep_dir = run.parent.parent
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    deadline = time.time() + 120
    while time.time() < deadline and not (run / "metrics.csv").exists():
        time.sleep(0.05)
    child = int((run / ".lock").read_text())
    assert child != proc.pid and _alive(child)
    proc.send_signal(signal.SIGKILL)  # the sweep process alone, not its process group
    proc.wait()
    deadline = time.time() + 20
    while time.time() < deadline and _alive(child):
        time.sleep(0.05)
    assert not _alive(child), "the run outlived its sweep"

    lock = hold_lock(run)  # now another process holds the run: a restart must say so
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, env=env)
    finally:
        lock.close()
    assert out.returncode == 1
    assert "REFUSED ok-InvertedPendulum-v5-s0" in out.stdout and "in use by another run" in out.stdout
    status = json.loads((sweep_dir / "status.json").read_text())["ok-InvertedPendulum-v5-s0"]
    assert status["state"] == "failed" and status["error"].startswith("refused: ")


def test_ray_backend_runs_a_smoke_sweep(tmp_path):
    ray = pytest.importorskip("ray")  # in [dev]: CI has it
    preset = tmp_path / "two.yaml"
    preset.write_text("seeds: [0, 1]\nsettings: [overlay=tiny, run.tensorboard=false]\n"
                      "groups:\n  ok:\n    algo: sac\n    tasks: [InvertedPendulum-v5]\n")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        sweep_dir = tmp_path / "sweep"
        status = run_sweep(expand(str(preset), sweep_dir=sweep_dir), sweep_dir, backend="ray", echo=lambda _: None)
    finally:
        ray.shutdown()
    assert {v["state"] for v in status.values()} == {"done"} and len(status) == 2
    for s in (0, 1):
        assert (sweep_dir / "runs" / f"ok-InvertedPendulum-v5-s{s}" / "done.json").exists()


def test_sec42_measures_model_error_on_the_10x_runs():
    from primacy.config import build_config

    mbpo = [r for r in expand("sec42", sweep_dir="/x").runs if r.algo == "mbpo"]
    assert len(mbpo) == 40 and all("model.utd_mult=10" in r.settings for r in mbpo)
    settings = [s for s in mbpo[0].settings if "reserved_buffer" not in s]
    assert build_config("mbpo", settings, check=False).model.interval == 25


def test_rl_compare_pairs_15_seeds_and_resets_the_agent_as_the_authors_code_does():
    from primacy.config import build_config

    spec = expand("rl-compare", sweep_dir="/x")
    by_label: dict[str, set[int]] = {}
    for r in spec.runs:
        by_label.setdefault(r.display, set()).add(r.seed)
    assert by_label == {"MBPO 1× dUTD": set(range(15)), "MBPO 10× dUTD": set(range(15)),
                        "MBPO 10× dUTD + reset": set(range(15)), "MBPO 10× dUTD + agent reset": set(range(8))}
    assert spec.plan is not None and [tuple(p) for p in spec.plan.compare][0] == ("MBPO 10× dUTD + reset",
                                                                                  "MBPO 10× dUTD")
    for r in spec.runs:
        cfg = build_config("mbpo", r.settings, check=False)
        assert cfg.eval.before_reset  # a reset step's evaluation measures the agent before the reset
        assert cfg.model.interval == (250 if "MBPO 1×" in r.display else 25)
        assert cfg.reset.target == {"MBPO 10× dUTD + reset": "model", "MBPO 10× dUTD + agent reset": "agent"}.get(
            r.display, "none")
        assert cfg.reset.agent_parts == ("networks" if r.display.endswith("agent reset") else "all")
    smoke = expand("rl-compare-smoke", sweep_dir="/x")  # the smoke cuts a group's own seeds to its own
    assert {r.seed for r in smoke.runs} == {0, 1} and len(smoke.runs) == 8


def test_every_sweep_preset_accepts_the_paper_code_overlay():
    from primacy.drivers.sweep.runner import validate_runs

    for name in [*PAPER, "probe", "premise", "premise-rules", "premise-plasticity", "premise-walker",  # the probe's
                 "premise-reserved", "premise-size", "premise-interval", "premise-layers", "rl-compare"]:
        spec = expand(f"{name}-smoke", ["overlay=paper_code"])
        validate_runs(spec)
        assert all("overlay=paper_code" in r.settings for r in spec.runs), name


def test_a_finished_run_with_the_same_config_and_seed_is_reused_across_sweeps(tmp_path, capsys):
    base = "seeds: [0]\nsettings: [overlay=tiny, run.tensorboard=false, total_steps=200]\ngroups:\n"
    first = tmp_path / "table9.yaml"
    first.write_text(base + "  mbpo:\n    algo: sac\n    tasks: [InvertedPendulum-v5]\n")
    second = tmp_path / "table11.yaml"  # the same run under another group name, plus one new run
    second.write_text(base + "  shared:\n    algo: sac\n    tasks: [InvertedPendulum-v5]\n"
                      "  new:\n    algo: sac\n    tasks: [InvertedPendulum-v5]\n    settings: [agent.utd=1]\n")
    root = tmp_path / "sweeps"
    run_sweep(expand(str(first), sweep_dir=root / "table9"), root / "table9", jobs=1, threads=1, echo=lambda _: None)
    lines: list[str] = []
    status = run_sweep(expand(str(second), sweep_dir=root / "table11"), root / "table11", jobs=1, threads=1,
                       echo=lines.append)
    link = root / "table11" / "runs" / "shared-InvertedPendulum-v5-s0"
    original = root / "table9" / "runs" / "mbpo-InvertedPendulum-v5-s0"
    assert link.is_symlink() and link.resolve() == original.resolve()
    assert status["shared-InvertedPendulum-v5-s0"]["state"] == "done" and "reused" in status[link.name]["note"]
    assert any(ln.startswith("[sweep] reuse  shared-") for ln in lines)
    assert not any(ln.startswith("[sweep] start  shared-") for ln in lines)
    assert status["new-InvertedPendulum-v5-s0"]["state"] == "done"
    assert not (root / "table11" / "runs" / "new-InvertedPendulum-v5-s0").is_symlink()  # agent.utd differs
    main(["report", str(root / "table11"), "-o", str(tmp_path / "report")])
    assert "shared" in (tmp_path / "report" / "tables.md").read_text()
    fresh = run_sweep(expand(str(second), sweep_dir=root / "again"), root / "again", jobs=1, threads=1,
                      echo=lambda _: None, reuse=False)
    assert "note" not in fresh["shared-InvertedPendulum-v5-s0"]
    assert not (root / "again" / "runs" / "shared-InvertedPendulum-v5-s0").is_symlink()


def test_a_run_a_sweep_beside_it_finished_after_its_start_is_linked_at_launch_not_trained(tmp_path, monkeypatch):
    from primacy.drivers.sweep import runner

    base = "seeds: [0]\nsettings: [overlay=tiny, run.tensorboard=false, total_steps=200]\ngroups:\n"
    first, second = tmp_path / "a.yaml", tmp_path / "b.yaml"
    first.write_text(base + "  mbpo:\n    algo: sac\n    tasks: [InvertedPendulum-v5]\n")
    second.write_text(base + "  shared:\n    algo: sac\n    tasks: [InvertedPendulum-v5]\n")
    root = tmp_path / "sweeps"
    run_sweep(expand(str(first), sweep_dir=root / "a"), root / "a", jobs=1, threads=1, echo=lambda _: None)
    real, calls = runner.finished_runs, []

    def as_at_start(sweep_dir, lookup=runner.algorithm):  # the sweep's start saw no finished sibling
        calls.append(sweep_dir)
        return {} if len(calls) == 1 else real(sweep_dir, lookup)

    monkeypatch.setattr(runner, "finished_runs", as_at_start)
    lines: list[str] = []
    status = run_sweep(expand(str(second), sweep_dir=root / "b"), root / "b", jobs=1, threads=1, echo=lines.append)
    link = root / "b" / "runs" / "shared-InvertedPendulum-v5-s0"
    assert len(calls) == 2 and link.is_symlink()
    assert link.resolve() == (root / "a" / "runs" / "mbpo-InvertedPendulum-v5-s0").resolve()
    assert status[link.name]["state"] == "done" and "finished meanwhile" in status[link.name]["note"]
    assert any(ln.startswith("[sweep] reuse  shared-") for ln in lines)
    assert not any(ln.startswith("[sweep] start  shared-") for ln in lines)


SEED_AXIS_PRESET = """
seeds: [0, 1, 2]
settings: [overlay=tiny, run.tensorboard=false, total_steps=300]
groups:
  sac:
    algo: sac
    tasks: [InvertedPendulum-v5]
    axes: {agent.utd: [1, 2]}
  mbpo:                   # no seed axis yet: one process per seed
    algo: mbpo
    tasks: [InvertedPendulum-v5]
    seeds: [0]
"""


def test_seed_axis_sweep_trains_the_seeds_of_a_setting_in_one_process(tmp_path, capsys):
    preset = tmp_path / "axis.yaml"
    preset.write_text(SEED_AXIS_PRESET)
    sweep_dir = tmp_path / "sweep"
    main(["sweep", str(preset), "--dir", str(sweep_dir), "--dry-run", "--seed-axis"])
    commands = [ln.split("primacy ", 1)[1] for ln in capsys.readouterr().out.splitlines() if "primacy train" in ln]
    assert len(commands) == 3  # two SAC settings of three seeds each, and the single MBPO run
    assert sum("seeds=0,1,2" in c and "sac-InvertedPendulum-v5-agent.utd=1-s{seed}" in c for c in commands) == 1
    lines: list[str] = []
    status = run_sweep(expand(str(preset), sweep_dir=sweep_dir), sweep_dir, jobs=2, threads=1, echo=lines.append,
                       seed_axis=True)
    assert len(status) == 7 and all(v["state"] == "done" for v in status.values())
    assert sum(ln.startswith("[sweep] start") for ln in lines) == 3
    run = sweep_dir / "runs" / "sac-InvertedPendulum-v5-agent.utd=2-s1"
    assert json.loads((run / "meta.json").read_text())["seed_group"] == [
        "../sac-InvertedPendulum-v5-agent.utd=2-s0", ".", "../sac-InvertedPendulum-v5-agent.utd=2-s2"]
    assert "seed 1 |" in (sweep_dir / "runs" / "sac-InvertedPendulum-v5-agent.utd=2-s0" / "log.txt").read_text()
    # a seed group that was interrupted continues as one process, with or without --seed-axis
    for seed in (0, 1, 2):
        (sweep_dir / "runs" / f"sac-InvertedPendulum-v5-agent.utd=2-s{seed}" / "done.json").unlink()
    main(["sweep", str(preset), "--dir", str(sweep_dir), "--dry-run"])
    out = capsys.readouterr().out
    assert out.count("primacy resume") == 1 and out.count("[resume]") == 3
    lines.clear()
    status = run_sweep(expand(str(preset), sweep_dir=sweep_dir), sweep_dir, jobs=2, threads=1, echo=lines.append)
    assert all(v["state"] == "done" for v in status.values())
    assert [ln.split()[1] for ln in lines if "resume" in ln and "sweep]" in ln] == ["resume"]


def test_a_finished_run_prints_the_sweeps_elapsed_time_and_what_is_left():
    from primacy.drivers.sweep.runner import _eta

    assert _eta(100.0, 2, 3) == ", 0:01:40 elapsed, about 0:02:30 left"  # 50 s a run so far, 3 runs left
    assert _eta(3725.0, 4, 0) == ", 1:02:05 elapsed"


KEPT = ("config.yaml", "metrics.csv", "reset_events.jsonl", "done.json", "meta.json", "manifest.json", "status.json")


def _kept_copy(src: Path, dst: Path) -> None:
    """What a fresh clone holds of a sweep directory whose small files are committed (.gitignore's results/)."""
    for f in src.rglob("*"):
        if f.is_file() and f.name in KEPT:
            (dst / f.relative_to(src)).parent.mkdir(parents=True, exist_ok=True)
            (dst / f.relative_to(src)).write_bytes(f.read_bytes())


def test_a_kept_sweep_continues_in_a_fresh_clone_recording_its_stream_again(tmp_path):
    """A sweep whose small files alone were kept continues: finished runs are skipped, a finished dependency
    whose files later runs read (the stream) is trained again and checked row by row against its kept
    metrics, and a dependency that trains differently now is refused in one error."""
    from primacy.drivers.sweep.runner import kept_only

    first = tmp_path / "first"
    spec = expand("premise-smoke", sweep_dir=first)
    assert all(st["state"] == "done" for st in run_sweep(spec, first, jobs=2, threads=1, echo=lambda s: None).values())
    plan = json.loads((first / "manifest.json").read_text())["plan"]  # the preset's plan, kept with the runs
    assert plan["compare"][0] == ["fixed compute, model 10× dUTD", "fixed compute, model 1× dUTD"]
    clone = tmp_path / "elsewhere" / "clone"  # not beside first: its finished runs would be reused
    _kept_copy(first, clone)
    left = next(r for r in spec.runs if r.group == "fixed")
    for f in (clone / "runs" / left.name).iterdir():  # one run not finished when the files were committed
        f.unlink()
    stream = next(r for r in spec.runs if r.group == "stream")
    lines: list[str] = []
    spec = expand("premise-smoke", sweep_dir=clone)
    assert kept_only(clone, stream)
    status = run_sweep(spec, clone, jobs=2, threads=1, echo=lines.append)
    assert all(st["state"] == "done" for st in status.values())
    assert any("recorded stream-Hopper-v5-s0 again: its 2 rows equal the kept ones" in s for s in lines), lines
    assert (clone / "runs" / stream.name / "replay.npz").exists()
    assert sum(s.startswith("[sweep] done") for s in lines) == 1  # only the run that was left; the rest skipped
    drift = tmp_path / "apart" / "drift"
    _kept_copy(first, drift)
    for f in (drift / "runs" / left.name).iterdir():
        f.unlink()
    metrics = drift / "runs" / stream.name / "metrics.csv"
    rows = metrics.read_text().splitlines()
    metrics.write_text("\n".join([rows[0], rows[1].replace(",", ",1", 1), *rows[2:]]) + "\n")  # another number
    with pytest.raises(RunError, match="gave other metrics than its kept ones"):
        run_sweep(expand("premise-smoke", sweep_dir=drift), drift, jobs=2, threads=1, echo=lambda s: None)


def test_a_kept_only_stream_reused_from_a_sibling_sweep_is_recorded_again_for_the_runs_that_read_it(tmp_path):
    """A new sweep that reuses a committed sibling's stream (its small files only) records it again, row by row
    against the kept metrics, before its own runs read it."""
    first = tmp_path / "a" / "first"
    assert all(st["state"] == "done" for st in run_sweep(expand("premise-smoke", sweep_dir=first), first, jobs=2,
                                                         threads=1, echo=lambda s: None).values())
    kept, new = tmp_path / "b" / "kept", tmp_path / "b" / "new"
    _kept_copy(first, kept)
    lines: list[str] = []
    status = run_sweep(expand("premise-smoke", sweep_dir=new), new, jobs=2, threads=1, echo=lines.append)
    assert all(st["state"] == "done" for st in status.values()), status
    assert any(s.startswith("[sweep] reuse  stream-Hopper-v5-s0") for s in lines), lines
    assert any("recorded stream-Hopper-v5-s0 again: its 2 rows equal the kept ones" in s for s in lines), lines
    assert (kept / "runs" / "stream-Hopper-v5-s0" / "replay.npz").exists()
    probes = [s for s in lines if "fixed-" in s and s.startswith(("[sweep] reuse", "[sweep] start"))]
    assert probes and all(s.startswith("[sweep] reuse") for s in probes)  # fed the same stream: the kept runs
