"""``primacy bench --only loop``: the Hopper preset's real loop over its first two model intervals
after warm-up, each precision in a process of its own, as one table (:func:`loop_table`)."""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from typing import Any

import torch

from primacy.bench.common import mbpo_run, peak_rss_mb, sync
from primacy.config import build_config

__all__ = ["LOOP_ROWS", "bench_loop", "bench_loop_process", "loop_table", "print_loop"]


def bench_loop(device: torch.device, env: str = "Hopper-v5", precision: str = "fp32", intervals: int = 2,
               settings: tuple[str, ...] = ()) -> dict[str, float]:
    """The real loop (``mbpo.loop.train``) over ``intervals`` model intervals right after warm-up, by phase.

    The window starts at the first model training (from scratch, on the warm-up transitions)
    and covers ``intervals`` model trainings and rollout events and ``interval × utd`` SAC
    updates each: the loop's cycle in the paper's preset. Each step of the run is wrapped in a
    timer; the loop itself is the one training runs. Besides env steps/s and the share of each
    phase, it gives the SAC update and the model iteration as they cost inside the loop (the
    first training, on the warm-up data, apart from the later ones), one rollout event per
    100,000 start states, and the process's peak RSS. ``settings`` go on top of the preset (tests).
    """
    from primacy.mbpo.loop import train

    with tempfile.TemporaryDirectory() as tmp:
        base = build_config("mbpo", [f"env={env}", *settings], check=False)
        steps = intervals * base.model.interval
        cfg, run = mbpo_run([f"env={env}", *settings, f"device={device.type}", f"agent.precision={precision}",
                             f"model.precision={precision}", f"total_steps={base.warmup_steps - 1 + steps}",
                             f"eval.every={10 * base.total_steps}"], tmp)
        calls: dict[str, list[tuple[float, float]]] = {k: [] for k in ("env", "model", "rollout", "agent")}
        start, end = [0.0], [0.0]

        def timed(name: str, fn: Callable, count: Callable[[tuple, Any], float]) -> Callable:
            """``fn`` recording, from the warm-up's end, its seconds and what it did (``count``) per call."""
            def wrapped(*a, **kw):
                t0 = time.perf_counter()
                out = fn(*a, **kw)
                sync(device)
                if run.shell.step >= cfg.warmup_steps:
                    end[0] = time.perf_counter()
                    calls[name].append((end[0] - t0, count(a, out)))
                    start[0] = start[0] or t0
                return out
            return wrapped

        def once(a: tuple, out: Any) -> float:
            return 1.0

        run.learner.env_step = timed("env", run.learner.env_step, once)
        run.train_model = timed("model", run.train_model, lambda a, out: out["model_updates"])  # iterations
        run.rollout = timed("rollout", run.rollout, once)
        run.update_agent = timed("agent", run.update_agent, lambda a, out: a[0])  # SAC updates
        train(run)
        total = end[0] - start[0]
        run.shell.close()
    spent = {k: sum(sec for sec, _ in c) for k, c in calls.items()}
    done = {k: sum(n for _, n in c) for k, c in calls.items()}
    first, later = calls["model"][0], calls["model"][1:] or calls["model"]
    out = {"steps_per_s": steps / total, "steps": steps, "seconds": total,
           "sac_ms": 1e3 * spent["agent"] / done["agent"],
           "model_first_ms": 1e3 * first[0] / first[1],
           "model_later_ms": 1e3 * sum(sec for sec, _ in later) / sum(n for _, n in later),
           "first_training_s": first[0], "model_iterations": done["model"], "trainings": len(calls["model"]),
           "sac_updates": done["agent"], "rollout_events": len(calls["rollout"]),
           "rollout_s_per_100k": spent["rollout"] / len(calls["rollout"]) * 1e5 / cfg.rollout.batch,
           "peak_rss_mb": peak_rss_mb()}
    out.update({f"share_{k}": v / total for k, v in spent.items()})
    return out


def bench_loop_process(device: torch.device, precision: str, threads: int, graphs: bool = False,
                       settings: tuple[str, ...] = ()) -> dict[str, float]:
    """:func:`bench_loop` in a process of its own, so its peak RSS is the loop's alone; ``graphs``:
    with ``cuda_graphs=true``; ``settings``: MBPO ``key=value`` settings on top of the Hopper preset."""
    settings = (*settings, "cuda_graphs=true") if graphs else tuple(settings)
    code = (f"import json, torch; from primacy.bench.loop import bench_loop; torch.set_num_threads({threads}); "
            f"torch.set_flush_denormal(True); print(json.dumps(bench_loop(torch.device({str(device)!r}), "
            f"precision={precision!r}, settings={settings!r})))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    if out.returncode:
        raise RuntimeError(f"the loop benchmark ({precision}) failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.splitlines()[-1])


LOOP_ROWS = (("steps_per_s", "full loop, env steps/s after warm-up", "{:.2f}"),
             ("sac_ms", "SAC update in the loop (ms)", "{:.2f}"),
             ("model_first_ms", "model iteration, first training (ms)", "{:.2f}"),
             ("model_later_ms", "model iteration, later trainings (ms)", "{:.2f}"),
             ("first_training_s", "first model training (s)", "{:.1f}"),
             ("rollout_s_per_100k", "rollout of 100k states, k = 1 (s)", "{:.3f}"),
             ("peak_rss_mb", "peak RSS (MB)", "{:.0f}"),
             ("share_env", "share: env steps", "{:.1%}"),
             ("share_model", "share: model training", "{:.1%}"),
             ("share_rollout", "share: rollouts", "{:.1%}"),
             ("share_agent", "share: SAC updates", "{:.1%}"))


def loop_table(results: dict[str, dict[str, float]]) -> str:
    """The loop's quantities (rows) for each precision (columns)."""
    precs = list(results)
    lines = [f"{'loop (Hopper preset, 2 model intervals after warm-up)':48s}" + "".join(f"{p:>12s}" for p in precs)]
    for key, what, fmt in LOOP_ROWS:
        lines.append(f"  {what:46s}" + "".join(f"{fmt.format(results[p][key]):>12s}" for p in precs))
    return "\n".join(lines)


def print_loop(dev: torch.device, precisions: tuple[str, ...], settings: tuple[str, ...] = ()) -> None:
    """The loop table of each precision (and, on CUDA, each with CUDA graphs), ``settings`` on top of
    the Hopper preset, with all of this process's threads."""
    runs = {p: (p, False) for p in precisions}
    if dev.type == "cuda":
        runs.update({f"{p}+graph": (p, True) for p in precisions})
    if settings:
        print(f"loop settings (on top of the Hopper preset): {' '.join(settings)}")
    print(loop_table({k: bench_loop_process(dev, p, torch.get_num_threads(), g, settings)
                      for k, (p, g) in runs.items()}))
