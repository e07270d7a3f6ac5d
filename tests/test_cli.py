import subprocess
import sys

import pytest

from primacy.cli import main


def _run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    return exc.value.code, capsys.readouterr()


@pytest.mark.parametrize(
    "args",
    [
        ["model.hiden=3"],
        ["seed=abc"],
        ["env=NoSuchEnv-v0"],
        ["reset.interval=-1"],
        ["reset.layers=last:9"],
        ["reset.target=critic"],
        ["justaword"],
    ],
)
def test_bad_input_one_line_exit_2_no_run_dir(args, tmp_path, capsys):
    run_dir = tmp_path / "run"
    code, out = _run(["train", "mbpo", f"run.dir={run_dir}", *args], capsys)
    assert code == 2
    lines = [ln for ln in out.err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("primacy: error:"), out.err
    assert not run_dir.exists()


def test_unknown_algorithm_and_missing_run_dir(tmp_path, capsys):
    code, out = _run(["train", "ppo"], capsys)
    assert code == 2 and len(out.err.strip().splitlines()) == 1
    code, out = _run(["resume", str(tmp_path / "nothing")], capsys)
    assert code == 2 and "not a resumable run directory" in out.err


def test_config_prints_every_key_with_help(capsys):
    main(["config", "mbpo", "env=Hopper-v5", "model.utd_mult=10"])
    out = capsys.readouterr().out
    assert 'env="Hopper-v5"' in out and "model.utd_mult=10.0" in out
    assert all("#" in line for line in out.splitlines())


def test_config_of_the_controller_training_needs_no_finished_baseline(capsys):
    """``primacy config autombpo`` prints the resolved settings before the baseline run exists; training
    checks the baseline when it starts (tests/test_bad_input.py)."""
    main(["config", "autombpo", "env=Hopper-v5"])
    out = capsys.readouterr().out
    assert 'env="Hopper-v5"' in out and 'baseline=""' in out and "ppo.clip=" in out


def test_seeds_is_a_config_value(capsys):
    main(["config", "sac", "seeds=3,4"])
    out = capsys.readouterr().out
    assert "seeds=[3, 4]" in out and "seed=0" in out


def test_console_script_runs():
    for module in ("primacy.cli", "primacy"):
        exe = [sys.executable, "-m", module, "config", "mbpo", "--yaml"]
        out = subprocess.run(exe, capture_output=True, text=True, check=True).stdout
        assert "total_steps:" in out


def test_interrupt_says_how_to_resume(tmp_path, capsys, monkeypatch):
    import primacy.mbpo.loop as loop

    def interrupted(run):
        run.learner.env_step()
        raise KeyboardInterrupt

    monkeypatch.setattr(loop, "train", interrupted)
    code, out = _run(["train", "mbpo", "overlay=tiny", f"run.dir={tmp_path / 'r'}"], capsys)
    assert code == 130
    assert f"primacy resume {tmp_path / 'r'}" in out.err
    assert (tmp_path / "r" / "config.yaml").exists()


@pytest.fixture(scope="module")
def saved_run(tmp_path_factory):
    """A tiny SAC run on InvertedPendulum that kept its replay buffer and policy."""
    run_dir = tmp_path_factory.mktemp("saved") / "sac"
    main(["train", "sac", "overlay=tiny", "total_steps=300", "replay.save=true", f"run.dir={run_dir}",
          "run.tensorboard=false"])
    return run_dir


def test_sac_run_leaves_replay_and_policy(saved_run):
    from primacy.agents.policy_file import policy_meta
    from primacy.data.replay_file import replay_meta

    meta = replay_meta(saved_run, env="InvertedPendulum-v5", dims=(4, 1))
    assert meta["size"] == 300 and meta["env_step"] == 300
    assert policy_meta(saved_run)["env_step"] == 300


def _bad_replay(tmp_path):
    import numpy as np

    from primacy.data.replay import ReplayBuffer
    from primacy.data.replay_file import save_replay

    buf = ReplayBuffer(3, 1, 4)
    buf.add(np.zeros(3), np.zeros(1), 0.0, np.zeros(3), 0.0)
    save_replay(tmp_path / "replay.npz", buf, "InvertedPendulum-v5", env_step=1)
    return tmp_path


@pytest.mark.parametrize(
    ("algo", "args", "message"),
    [
        ("mbpo", ["diag.reserved_buffer={missing}"], "no replay.npz there"),
        ("mbpo", ["diag.reserved_buffer={saved}", "env=Hopper-v5"], "is from InvertedPendulum-v5, but this run is"),
        ("mbpo", ["diag.reserved_buffer={bad}"], "has obs/act sizes 3/1, but InvertedPendulum-v5 has 4/1"),
        ("mbpo", ["init.policy={missing}"], "no policy.pt there"),
        ("mbpo", ["init.policy={saved}", "env=Hopper-v5"], "policy.pt is from InvertedPendulum-v5"),
        ("sac", ["init.steps=100"], "init.steps needs init.policy"),
        ("sac", ["reset.target=model"], "expected one of [none, agent]"),
        ("sac", ["diag.reserved_buffer={saved}"], "reserved_buffer"),
        ("sac", ["reset.layers=last:2"], "reset.layers"),
    ],
)
def test_bad_artifacts_one_line_exit_2(algo, args, message, saved_run, tmp_path, capsys):
    names = {"missing": tmp_path / "nowhere", "saved": saved_run, "bad": _bad_replay(tmp_path)}
    run_dir = tmp_path / "run"
    args = [a.format(**names) for a in args]
    code, out = _run(["train", algo, f"run.dir={run_dir}", *args], capsys)
    assert code == 2, out.err
    lines = [ln for ln in out.err.splitlines() if ln.strip()]
    assert len(lines) == 1 and message in lines[0], out.err
    assert not run_dir.exists()


def test_mbpo_measures_model_error_on_a_reserved_buffer(saved_run, tmp_path, capsys):
    from primacy.run.logger import read_metrics

    run_dir = tmp_path / "mbpo"
    main(["train", "mbpo", "overlay=tiny", "total_steps=400", f"diag.reserved_buffer={saved_run}",
          f"init.policy={saved_run}", "init.steps=100", f"run.dir={run_dir}", "run.tensorboard=false"])
    rows = read_metrics(run_dir / "metrics.csv")
    trained = [r for r in rows if r["model_trainings"] not in ("", "0")]
    assert trained and all(float(r["model_mmse_reserved"]) >= 0 and r["model_vme_reserved"] for r in trained)
    assert rows[-1]["model_mmse_reserved"] != rows[-1]["model_mmse_uniform"]
