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


def test_console_script_runs():
    exe = [sys.executable, "-m", "primacy.cli", "config", "mbpo", "--yaml"]
    out = subprocess.run(exe, capture_output=True, text=True, check=True).stdout
    assert "total_steps:" in out


def test_interrupt_says_how_to_resume(tmp_path, capsys, monkeypatch):
    import primacy.mbpo.loop as loop

    def interrupted(run):
        run.env_step()
        raise KeyboardInterrupt

    monkeypatch.setattr(loop, "train", interrupted)
    code, out = _run(["train", "mbpo", "overlay=tiny", f"run.dir={tmp_path / 'r'}"], capsys)
    assert code == 130
    assert f"primacy resume {tmp_path / 'r'}" in out.err
    assert (tmp_path / "r" / "config.yaml").exists()
