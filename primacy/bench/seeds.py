"""``primacy bench --only seeds``: S seeds in one process (the seed axis) against S single-seed processes.

For each seed count S (1, 2 and 5) and each config (:data:`SEED_CONFIGS`) it measures aggregate
env steps/s: for SAC alone, of its loop past the warm-up for ``seconds`` (act, env step, store,
the UTD updates); for MBPO, of its real loop over its second model interval after the warm-up
(the env steps with their UTD updates, one model training and its rollouts):

- **one process**: a run of S seeds (:class:`~primacy.modelfree.loop.SACAlone` with S configs)
  with all ``threads``;
- **S processes**: S single runs (:class:`~primacy.modelfree.loop.SACAlone`) side by side, each
  with ``max(1, threads // S)`` threads; they start timing together (a file barrier) and their
  rates are summed.

Each measurement is a process of its own, so none inherits another's warm caches or slow start.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

__all__ = ["SEED_CONFIGS", "bench_seeds", "measure", "measure_interval", "seeds_table"]

SEED_CONFIGS = {
    "SAC alone, Hopper-v5 default (3x256, UTD 32)": ("sac", ["env=Hopper-v5"]),
    "SAC alone, InvertedPendulum-v5 CI overlay (2x64, UTD 4)": ("sac", ["env=InvertedPendulum-v5", "overlay=ci"]),
    "MBPO, Hopper-v5 CI overlay (5 x 3x128 model, SAC 2x64 at UTD 5), one model interval":
        ("mbpo", ["env=Hopper-v5", "overlay=ci"]),
}
_WARMUP = 1000  # random-action steps before timing (D_env needs enough rows to sample batches)


def _wait_for(ready: Path | None, parties: int, index: int) -> None:
    """A barrier between ``parties`` processes: each leaves a file, then waits for all of them."""
    if ready is None:
        return
    (ready / f"{index}.ready").touch()
    while len(list(ready.glob("*.ready"))) < parties:
        time.sleep(0.01)


def _configs(algo: str, settings: list[str], seeds: int, index: int, tmp: str, device: str, threads: int,
             extra: list[str]) -> tuple[list[Any], list[Any]]:
    """``seeds`` configs of ``algo`` (seeds ``index, index + 1, ...``) and their run dirs under ``tmp``,
    quiet (no progress bar, TensorBoard or periodic checkpoints)."""
    from primacy.config import build_config
    from primacy.run.rundir import RunDir

    cfgs = [build_config(algo, [*settings, f"seed={index + s}", f"run.dir={tmp}/s{s}", f"device={device}", *extra,
                                f"run.threads={threads}", "run.progress=false", "run.tensorboard=false",
                                "run.checkpoint_every=0"], check=False) for s in range(seeds)]
    return cfgs, [RunDir(c.run.dir) for c in cfgs]


def measure(seeds: int, axis: bool, settings: list[str], device: str, seconds: float, threads: int,
            ready: str | None = None, parties: int = 1, index: int = 0) -> dict[str, Any]:
    """Env steps/s of ``seeds`` seeds (summed) of SAC alone in this process, past the warm-up.

    ``axis`` trains them on a seed axis; without it ``seeds`` must be 1 (one single run).
    """
    import torch

    from primacy.modelfree.loop import SACAlone

    if not axis and seeds != 1:
        raise ValueError("a single run has one seed")
    with tempfile.TemporaryDirectory() as tmp:
        cfgs, dirs = _configs("sac", settings, seeds, index, tmp, device, threads,
                              [f"warmup_steps={_WARMUP}", f"total_steps={_WARMUP + 1_000_000}"])
        utd = cfgs[0].agent.utd
        run = SACAlone(cfgs, dirs)  # a run of `seeds` seeds, one process
        run.start()

        def step() -> None:
            run.learner.env_step()
            if run.step > _WARMUP:
                run.learner.update(utd)

        for _ in range(_WARMUP + 2):  # the warm-up, then two learning steps untimed
            step()
        _wait_for(Path(ready) if ready else None, parties, index)
        sync = torch.cuda.synchronize if device.startswith("cuda") else (lambda: None)
        sync()
        n, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            step()
            n += 1
        sync()
        elapsed = time.perf_counter() - t0
        for shell in run.shells:
            shell.close()
    return {"env_steps_per_s": seeds * n / elapsed, "env_steps": seeds * n, "seconds": elapsed}


def measure_interval(seeds: int, axis: bool, settings: list[str], device: str, seconds: float, threads: int,
                     ready: str | None = None, parties: int = 1, index: int = 0) -> dict[str, Any]:
    """Env steps/s of ``seeds`` seeds (summed) of MBPO in this process over its second model interval
    after the warm-up (``interval`` env steps with their UTD updates, one model training and its rollout),
    in the real loop (``MBPO.train``); evaluations and checkpoints are left out.
    ``seconds`` is not used: the window is one model interval."""
    from primacy.config import build_config
    from primacy.mbpo.loop import MBPO

    base = build_config("mbpo", settings, check=False)
    start, window = base.warmup_steps + base.model.interval, base.model.interval
    with tempfile.TemporaryDirectory() as tmp:
        cfgs, dirs = _configs("mbpo", settings, seeds, index, tmp, device, threads,
                              [f"total_steps={start + window}", f"eval.every={10 * (start + window)}"])
        if not axis and seeds != 1:
            raise ValueError("a single run has one seed")
        run = MBPO(cfgs, dirs)  # a run of `seeds` seeds, one process
        shells = run.shells
        for shell in shells:
            shell.write_checkpoint = lambda: None  # no checkpoint inside the window
        run.start()
        marks: dict[str, float] = {}
        advance = shells[0].log.advance

        def timed_advance(n: int) -> None:
            advance(n)
            if shells[0].step == start:
                _wait_for(Path(ready) if ready else None, parties, index)
                marks["t0"] = time.perf_counter()
            elif shells[0].step == start + window:
                marks["t1"] = time.perf_counter()

        shells[0].log.advance = timed_advance
        run.train()
        for shell in shells:
            shell.close()
    elapsed = marks["t1"] - marks["t0"]
    return {"env_steps_per_s": seeds * window / elapsed, "env_steps": seeds * window, "seconds": elapsed}


def _spawn(algo: str, seeds: int, axis: bool, settings: list[str], device: str, seconds: float, threads: int,
           ready: str | None = None, parties: int = 1, index: int = 0) -> subprocess.Popen:
    args = dict(seeds=seeds, axis=axis, settings=settings, device=device, seconds=seconds, threads=threads,
                ready=ready, parties=parties, index=index)
    fn = "measure" if algo == "sac" else "measure_interval"
    code = (f"import json, torch; torch.set_flush_denormal(True); from primacy.bench.seeds import {fn}; "
            f"print(json.dumps({fn}(**json.loads({json.dumps(json.dumps(args))}))))")
    return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _result(proc: subprocess.Popen) -> dict[str, Any]:
    out, err = proc.communicate()
    if proc.returncode:
        raise RuntimeError(f"a seed benchmark process failed:\n{err[-3000:]}")
    return json.loads(out.splitlines()[-1])


def bench_seeds(threads: int, device: str = "cpu", seconds: float = 10.0, counts: tuple[int, ...] = (1, 2, 5),
                configs: dict[str, tuple[str, list[str]]] | None = None) -> dict[str, dict[int, dict[str, float]]]:
    """``{config: {S: {"one_process": steps/s, "processes": steps/s, "threads_each": n}}}`` (see the module)."""
    out: dict[str, dict[int, dict[str, float]]] = {}
    for name, (algo, settings) in (configs or SEED_CONFIGS).items():
        out[name] = {}
        for s in counts:
            one = _result(_spawn(algo, s, True, settings, device, seconds, threads))
            each = max(1, threads // s)
            with tempfile.TemporaryDirectory() as ready:
                procs = [_spawn(algo, 1, False, settings, device, seconds, each, ready, s, i) for i in range(s)]
                many = [_result(p) for p in procs]
            out[name][s] = {"one_process": one["env_steps_per_s"],
                            "processes": sum(r["env_steps_per_s"] for r in many), "threads_each": each}
    return out


def seeds_table(results: dict[str, dict[int, dict[str, float]]], threads: int) -> str:
    """One block per config: S, the seed axis in one process, S single processes, and their ratio."""
    lines = []
    for name, rows in results.items():
        lines.append(f"seeds    {name}: aggregate env steps/s past the warm-up, {threads} threads in all")
        lines.append(f"  {'S':>3s} {'one process':>14s} {'S processes':>14s} {'ratio':>7s}")
        for s, r in rows.items():
            lines.append(f"  {s:>3d} {r['one_process']:>14.2f} {r['processes']:>14.2f} "
                         f"{r['one_process'] / r['processes']:>6.2f}x   ({r['threads_each']:.0f} threads each)")
    return "\n".join(lines)
