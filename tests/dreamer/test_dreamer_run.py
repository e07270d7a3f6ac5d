"""DreamerV2 runs on the shell: tiny DMC and Atari runs, exact resume, the reset schedule's units."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from primacy.api import open_run
from primacy.dreamer.loop import Dreamer
from primacy.run.logger import read_metrics

DMC = ["env=dmc/cartpole-swingup", "overlay=tiny", "total_steps=160", "prefill=40", "eval.every=80",
       "reset.target=model", "reset.interval=200", "run.checkpoint_every=40", "run.tensorboard=false",
       "run.progress=false"]  # reset every 200 env steps = every 100 agent steps at action repeat 2
ATARI = ["env=atari/breakout", "overlay=tiny", "total_steps=200", "prefill=40", "max_episode_steps=60",
         "eval.every=100", "reset.target=model", "reset.interval=400", "run.checkpoint_every=50",
         "run.tensorboard=false", "run.progress=false"]  # every 400 frames = 100 agent steps at frame skip 4


def _train(run_dir: Path, settings: list[str]) -> Dreamer:
    run = open_run("dreamer", [*settings, f"run.dir={run_dir}"])
    try:
        run.train()
    finally:
        run.shell.close()
    return run


def _events(run_dir: Path) -> list[dict]:
    return [json.loads(line) for line in (run_dir / "reset_events.jsonl").read_text().splitlines()]


def _metrics(run_dir: Path) -> list[dict[str, str]]:
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(run_dir / "metrics.csv")]


@pytest.fixture(scope="module")
def dmc_reference(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("dmc")
    run = _train(run_dir, DMC)
    return run_dir, run


def test_tiny_dmc_run_learns_on_the_shell_and_resets_on_schedule(dmc_reference):
    run_dir, run = dmc_reference
    rows = read_metrics(run_dir / "metrics.csv")
    assert [int(r["env_step"]) for r in rows] == [80, 160] and int(rows[-1]["env_frames"]) == 320
    # pretrain 2 at step 40, then one update per 5 agent steps: 2 + (160 - 40) / 5
    assert run.counters.updates == 2 + 24 and int(rows[-1]["updates"]) == 26
    events = _events(run_dir)
    assert [e["env_step"] for e in events] == [100] and "transition_predictor.hidden.0" in events[0]["what"]
    assert events[0]["predictor_param_norm_before"] != events[0]["predictor_param_norm_after"]
    assert float(rows[-1]["reset_count"]) == 1 and np.isfinite(float(rows[-1]["model_loss"]))
    assert {"predictor_dormant", "predictor_srank", "prior_entropy", "kl"} <= rows[-1].keys()
    chunks = sorted(p.name for p in (run_dir / "replay").glob("*.obs.npy"))
    assert chunks[:2] == ["0000000.obs.npy", "0000001.obs.npy"]  # the replay lives in the run directory


def test_tiny_dmc_run_resumes_exactly_after_a_crash(dmc_reference, tmp_path, monkeypatch):
    ref_dir, _ = dmc_reference
    real = Dreamer.update

    def crash(self):
        if self.shell.step == 110:  # after the reset at 100 and the checkpoint at 80
            raise KeyboardInterrupt
        return real(self)

    monkeypatch.setattr(Dreamer, "update", crash)
    with pytest.raises(KeyboardInterrupt):
        _train(tmp_path, DMC)
    monkeypatch.setattr(Dreamer, "update", real)
    run = open_run("dreamer", [*DMC, f"run.dir={tmp_path}"], resume=True)
    assert run.shell.step == 80
    run.train()
    run.shell.close()
    assert _metrics(tmp_path) == _metrics(ref_dir)
    assert (tmp_path / "reset_events.jsonl").read_text().count("\n") == 1


def _sigkill_then_resume(ref_dir: Path, run_dir: Path, settings: list[str], seed: int) -> None:
    """Start a CLI run, SIGKILL it at a random moment, resume it, and compare with the reference."""
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    cmd = [sys.executable, "-m", "primacy.cli", "train", "dreamer", *settings, f"run.dir={run_dir}", "run.threads=1"]
    delay = __import__("random").Random(int(time.time()) + seed).uniform(6.0, 10.0)  # start-up ~4 s, run ~10 s
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(delay)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    if (run_dir / "checkpoints" / "latest.pt").exists():
        cmd = [sys.executable, "-m", "primacy.cli", "resume", str(run_dir), "run.threads=1"]
    subprocess.run(cmd, env=env, check=True, capture_output=True)
    assert _metrics(run_dir) == _metrics(ref_dir)
    assert (run_dir / "reset_events.jsonl").read_text() == (ref_dir / "reset_events.jsonl").read_text()
    assert not list(run_dir.glob("**/*.tmp")), "a temporary file was left behind"


def test_tiny_dmc_run_resumes_bit_for_bit_after_sigkill(dmc_reference, tmp_path):
    _sigkill_then_resume(dmc_reference[0], tmp_path / "run", DMC, 0)


def test_tiny_atari_run_resumes_bit_for_bit_after_sigkill(tmp_path):
    ref_dir = tmp_path / "ref"
    _train(ref_dir, ATARI)
    assert [e["env_step"] for e in _events(ref_dir)] == [100]  # not at the last step (200)
    _sigkill_then_resume(ref_dir, tmp_path / "run", ATARI, 1)


@pytest.mark.parametrize("env, unit, interval, fires", [
    ("dmc/cartpole-swingup", "env_steps", 200, [100, 200]),  # action repeat 2; none at the last step
    ("dmc/cartpole-swingup", "agent_steps", 200, [200]),
    ("atari/breakout", "frames", 200_000, [50_000]),  # Atari 100k: 2e5 frames fire once, at agent step 50k
    ("atari/breakout", "agent_steps", 200_000, []),  # ... and never when counted in agent steps
])
def test_reset_schedule_fires_where_its_unit_says(tmp_path, env, unit, interval, fires):
    total = 100_000 if env.startswith("atari") else 300
    run = open_run("dreamer", [f"env={env}", "overlay=tiny", "reset.target=model", f"reset.unit={unit}",
                               f"reset.interval={interval}", f"total_steps={total}", f"run.dir={tmp_path}",
                               "run.tensorboard=false"])
    fired = []
    for step in range(1, total + 1):
        run.shell.step = step
        if run.reset_due():
            fired.append(step)
            run.counters.resets += 1
    assert fired == fires
    run.shell.close()
