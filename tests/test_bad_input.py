"""Every class of bad input: exit status 2, one clear line, no traceback, nothing written or changed."""

import json
import shutil
from pathlib import Path

import pytest

from primacy.cli import main


def _run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    return exc.value.code, capsys.readouterr()


def _one_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("primacy: error:"), err
    assert "Traceback" not in err
    return lines[0]


def _tree(d: Path) -> dict[str, bytes]:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


@pytest.mark.parametrize(
    "algo, args, needle",
    [
        ("mbpo", ["agent.lr=nan"], "agent.lr must be a finite number"),
        ("mbpo", ["agent.lr=inf"], "agent.lr must be a finite number"),
        ("mbpo", ["model.lr=0"], "model.lr must be positive"),
        ("sac", ["agent.lr=-0.001"], "agent.lr must be positive"),
        ("mbpo", ["model.weight_decay=[1e-4,-1e-5]"], "model.weight_decay must be >= 0"),
        ("mbpo", ["model.act=gelu"], "expected one of [relu, swish"),
        ("sac", ["agent.act=gelu"], "expected one of [relu, swish"),
        ("mbpo", ["model.init=xavier"], "expected one of [trunc_normal, uniform]"),
        ("mbpo", ["seed=-1"], "seed must be in [0, 2**32)"),
        ("sac", ["seed=4294967296"], "seed must be in [0, 2**32)"),
        ("mbpo", ["total_steps=100000000000"], "the buffers need"),
        ("mbpo", ["rollout.batch=100000000000"], "D_model"),
        ("sac", ["env=CartPole-v1"], "Discrete actions"),
        ("mbpo", ["env=CartPole-v1"], "Discrete actions"),
        ("mbpo", ["model.hidden=[1,"], "cannot parse model.hidden=[1,"),
        ("mbpo", ["reset.layers=last:1"], "applies to reset.target=model only"),
        ("mbpo", ["reset.target=agent", "reset.alpha=0.5"], "reset.alpha applies to reset.target=model only"),
        ("mbpo", ["reset.target=model", "reset.optimizer=fresh", "reset.members=3"], "optimizer=fresh"),
        ("mbpo", ["agent.gamma=0"], "agent.gamma must be in (0.0, 1.0]"),
        ("mbpo", ["eval.episodes=0"], "eval.episodes must be positive"),
        ("mbpo", ["device=tpu"], "expected one of [auto, cpu, cuda]"),
        ("mbpo", ["cuda_graphs=true", "device=cpu"], "cuda_graphs=true needs a CUDA device"),
        ("sac", ["cuda_graphs=true", "device=cpu"], "cuda_graphs=true needs a CUDA device"),
        ("mbpo", ["env=Hopper-v4"], "no termination function for Hopper-v4"),  # no gymnasium warning lines
        ("mbpo", ["run.threads=100000"], "run.threads=100000 is more than this machine's"),
        ("dreamer", ["env=walker-walk"], "env for dreamer is dmc/DOMAIN-TASK, atari/GAME or gym/ID"),
        ("dreamer", ["env=dmc/walker-fly"], "unknown dmc task 'walker-fly'"),
        ("dreamer", ["env=dmc/walker"], "must be DOMAIN-TASK"),
        ("dreamer", ["env=atari/notagame"], "unknown atari game 'notagame'"),
        ("dreamer", ["env=atari/pong", "obs=state"], "obs=state exists only for dmc/ and gym/ envs"),
        ("dreamer", ["reset.target=model", "reset.layers=transition_predictor.nope"], "the RSSM has no module"),
        ("dreamer", ["reset.layers=last:1"], "reset.layers for dreamer takes module names"),
        ("dreamer", ["reset.unit=days"], "expected one of [env_steps, frames, agent_steps]"),
        ("dreamer", ["reset.alpha=1.5"], "alpha must be in [0, 1]"),
        ("dreamer", ["reset.alpha=0.5"], "reset.alpha applies to reset.target=model only"),
        ("dreamer", ["utd_mult=0"], "utd_mult must be > 0"),
        ("dreamer", ["prefill=5"], "prefill must be >= 10"),
        ("dreamer", ["behaviour.discount=1.5"], "behaviour.discount must be in"),
        ("dreamer", ["dmc.size=84"], "dmc.size must be 64"),
        ("mbpo", ["autombpo.epsilon=0.5"], "autombpo.epsilon applies only to a controller-driven run"),
        ("mbpo", ["autombpo.controller=/nonexistent/ctl"], "no controller there"),
        ("mbpo", ["autombpo.controller=/nonexistent/ctl", "autombpo.interval=0"], "autombpo.interval must be positive"),
        ("autombpo", [], "baseline is required"),
        ("autombpo", ["baseline=/nonexistent/run"], "no metrics.csv there"),
        ("autombpo", ["baseline=/x", "mbpo=[seed=3]"], "seed is set by the controller training"),
        ("autombpo", ["baseline=/x", "ppo.clip=0"], "ppo.clip must be positive"),
        ("autombpo", ["baseline=/x", "device=cuda"], "the controller trains on the CPU"),
        ("autombpo", ["baseline=/x", "mbpo=[model.hidden=[64,64]]"], "quote list items that hold brackets"),
    ],
)
def test_bad_settings(algo, args, needle, tmp_path, capsys):
    run_dir = tmp_path / "run"
    code, out = _run(["train", algo, "overlay=tiny", f"run.dir={run_dir}", *args], capsys)
    assert code == 2
    assert needle in _one_line(out.err)
    assert not run_dir.exists()


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A tiny finished SAC run (checkpoint at step 600)."""
    run_dir = tmp_path_factory.mktemp("finished") / "run"
    main(["train", "sac", "overlay=tiny", f"run.dir={run_dir}", "run.tensorboard=false"])
    return run_dir


def _break_empty(d):
    (d / "checkpoints/latest.pt").write_bytes(b"")


def _break_truncated(d):
    p = d / "checkpoints/latest.pt"
    p.write_bytes(p.read_bytes()[:2000])


def _break_garbage(d):
    (d / "checkpoints/latest.pt").write_bytes(b"not a checkpoint\n" * 10)


def _break_directory(d):
    (d / "checkpoints/latest.pt").unlink()
    (d / "checkpoints/latest.pt").mkdir()


def _break_config(d):
    (d / "config.yaml").write_text("env: [unclosed\n")


def _break_meta(d):
    (d / "meta.json").write_text("{not json")


def _edit_env(d):
    (d / "config.yaml").write_text((d / "config.yaml").read_text().replace("InvertedPendulum-v5", "Hopper-v5"))


def _edit_env_of_an_old_run(d):  # a run from before meta.json recorded its settings
    _edit_env(d)
    meta = json.loads((d / "meta.json").read_text())
    del meta["settings"]
    (d / "meta.json").write_text(json.dumps(meta))


def _wrong_algo(d):
    (d / "meta.json").write_text('{"algo": "mbpo"}')  # a SAC checkpoint with an MBPO label


@pytest.mark.parametrize(
    "damage, args, needle",
    [
        (_break_empty, [], "is empty"),
        (_break_truncated, [], "unreadable"),
        (_break_garbage, [], "unreadable"),
        (_break_directory, [], "is a directory"),
        (_break_config, [], "config.yaml is broken"),
        (_break_meta, [], "meta.json is broken"),
        (_wrong_algo, [], "cannot resume"),
        (_edit_env, [], "config.yaml was edited (env: 'InvertedPendulum-v5' at the start, 'Hopper-v5' now)"),
        (_edit_env_of_an_old_run, [], "does not fit this config"),
        (None, ["total_steps=300"], "below the checkpoint's env step 600"),
        (None, ["seed=3"], "cannot change 'seed' on resume"),
        (None, ["run.threads=-1"], "run.threads must be >= 0"),
    ],
)
def test_bad_resume_changes_nothing(finished, damage, args, needle, tmp_path, capsys):
    run_dir = tmp_path / "run"
    shutil.copytree(finished, run_dir)
    if damage is not None:
        damage(run_dir)
    before = _tree(run_dir)
    code, out = _run(["resume", str(run_dir), *args], capsys)
    assert code == 2
    assert needle in _one_line(out.err)
    assert _tree(run_dir) == before  # config.yaml, metrics.csv, the checkpoint: all as they were


def test_a_foreign_run_dir_is_refused_and_left_alone(tmp_path, capsys):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "metrics.csv").write_text("my own numbers\n")
    (mine / "policy.pt").write_text("my own policy\n")
    before = _tree(mine)
    code, out = _run(["train", "sac", "overlay=tiny", f"run.dir={mine}"], capsys)
    assert code == 2 and "not a primacy run's" in _one_line(out.err)
    assert _tree(mine) == before


@pytest.mark.parametrize("where", ["file", "unwritable"])
def test_run_sweep_and_report_dirs_that_cannot_be_written(where, finished, tmp_path, capsys):
    target = tmp_path / "a-file" if where == "file" else Path("/proc/primacy-cannot-write-here")
    if where == "file":
        target.write_text("x")
    for argv in (["train", "sac", "overlay=tiny", f"run.dir={target}"],
                 ["sweep", "fig2-smoke", "--dir", str(target)],
                 ["report", str(finished), "-o", str(target)]):
        code, out = _run(argv, capsys)
        line = _one_line(out.err)
        assert code == 2 and ("is a file" in line or "not writable" in line), line
    assert where != "file" or target.read_text() == "x"


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--only", "nope"], "unknown benchmark 'nope'"),
        (["--seconds", "-1"], "--seconds must be a positive number"),
        (["--seconds", "nan"], "--seconds must be a positive number"),
        (["--threads", "-2"], "--threads must be >= 0"),
        (["--device", "tpu"], "--device must be cpu or cuda"),
        (["--only", "sac", "agent.utd=4"], "settings apply to the loop benchmark only"),
        (["--only", "loop", "model.hiden=[3]"], "hiden"),
    ],
)
def test_bad_bench_arguments(args, needle, capsys):
    code, out = _run(["bench", *args], capsys)
    assert code == 2 and needle in _one_line(out.err)


@pytest.mark.skipif(__import__("torch").cuda.is_available(), reason="checks the error without CUDA")
def test_bench_on_a_missing_device(capsys):
    code, out = _run(["bench", "--device", "cuda", "--only", "sac"], capsys)
    assert code == 2 and "no CUDA device" in _one_line(out.err)


@pytest.mark.parametrize(
    "algo, args, needle",
    [
        ("mbpo", ["env=NoSuchEnv-v0"], "unknown environment id 'NoSuchEnv-v0'"),
        ("mbpo", ["run.threads=100000"], "run.threads=100000 is more than this machine's"),
        ("sac", ["env=CartPole-v1"], "Discrete actions"),
    ],
)
def test_config_checks_what_a_run_would(algo, args, needle, capsys):
    """``primacy config`` refuses what ``primacy train`` would refuse, before printing anything."""
    code, out = _run(["config", algo, *args], capsys)
    assert code == 2
    assert needle in _one_line(out.err)
    assert out.out == ""
