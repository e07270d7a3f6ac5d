"""Reading runs for a report: a sweep directory (its manifest) or plain run directories.

Each run becomes a :class:`RunData` with its *setting* (what it is compared as: the sweep
group and axis values, or for loose run directories the config keys in which they differ),
its task and seed, and its ``metrics.csv`` columns as float arrays.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from primacy.drivers.sweep.sweepdir import SweepDir
from primacy.run.logger import read_metrics
from primacy.run.rundir import RunDir
from primacy.run.score import RETURN, Score

__all__ = ["RunData", "load_runs", "reset_steps"]

IGNORED_KEYS = {"seed", "run.dir", "run.threads", "run.progress", "run.tensorboard", "run.checkpoint_every",
                "device", "env", "total_steps"}


@dataclass
class RunData:
    name: str
    setting: str
    task: str
    seed: int
    run_dir: Path
    columns: dict[str, np.ndarray]
    match: dict[str, str] = field(default_factory=dict)  # group and axis values, for the paper's cells
    preset: str = ""
    finished: bool = True  # the run wrote done.json
    score_last: int | None = None  # its sweep preset's scoring rule (None: a loose run dir or an older sweep)
    resets: list[int] = field(default_factory=list)  # env steps of the rows that logged a reset
    score: Score = RETURN  # what its algorithm's registry entry declares it is judged by
    plan: dict[str, Any] | None = None  # its sweep preset's plan (``plan:``: score, test, power, compare), if any

    def col(self, name: str) -> np.ndarray:
        return self.columns.get(name, np.array([]))


def reset_steps(rows: list[dict[str, str]]) -> list[int]:
    """Env steps of the metrics rows whose ``reset_events`` is not empty (a reset since the row before)."""
    return [int(float(r["env_step"])) for r in rows if r.get("reset_events")]


def _metrics(run_dir: Path) -> tuple[dict[str, np.ndarray], list[int]]:
    """A run's metrics columns as floats (NaN where not a number) and its reset steps, from one read."""
    rows = read_metrics(run_dir / RunDir.METRICS)
    return _columns(rows), reset_steps(rows)


def _columns(rows: list[dict[str, str]]) -> dict[str, np.ndarray]:
    if not rows:
        return {}
    out = {}
    for key in rows[0]:
        vals = []
        for r in rows:
            try:
                vals.append(float(r[key]))
            except (TypeError, ValueError):
                vals.append(np.nan)
        out[key] = np.array(vals)
    return out


def _flat(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _score(algo: str) -> Score:
    """The score the registry entry of ``algo`` declares (the return for a name it does not know)."""
    from primacy.drivers import programs  # the registry and the drivers, below this reader

    entry = programs().get(algo)
    return RETURN if entry is None else entry.score


def _from_sweep(sweep_dir: Path, only: set[str] | None = None) -> list[RunData]:
    """The runs of a sweep, named as its preset names them (all of them, or those in ``only``)."""
    sweep = SweepDir(sweep_dir)
    manifest = sweep.read_manifest()
    overlays = [o.split("=", 1)[1] for o in manifest.get("overrides", []) if o.startswith("overlay=")]
    suffix = f" (overlay={','.join(overlays)})" if overlays else ""  # which overlay every cell used
    runs = []
    for r in manifest["runs"]:
        if only is not None and r["name"] not in only:
            continue
        d = sweep.run_dir(r["name"])
        cols, resets = _metrics(d)
        if not cols:
            continue
        label = (r.get("display") or r["group"] + "".join(f" {k}={v}" for k, v in r["axes"].items())) + suffix
        match = {"group": r["group"], **{k: str(v) for k, v in r["axes"].items()}}
        runs.append(RunData(r["name"], label, r["task"], int(r["seed"]), d, cols, match, manifest.get("preset", ""),
                            (d / RunDir.DONE).exists(), manifest.get("score_last"), resets,
                            _score(r.get("algo", "")).scored_by((manifest.get("plan") or {}).get("column", "")),
                            manifest.get("plan")))
    return runs


def _from_run_dirs(dirs: list[Path]) -> list[RunData]:
    configs = {d: _flat(yaml.safe_load((d / RunDir.CONFIG).read_text())) for d in dirs}
    algos = {d: json.loads((d / RunDir.META).read_text()).get("algo", "") if (d / RunDir.META).exists() else ""
             for d in dirs}
    keys = sorted(set.intersection(*(set(c) for c in configs.values())) - IGNORED_KEYS)  # only keys all runs have
    differing = [k for k in keys if len({json.dumps(c.get(k)) for c in configs.values()}) > 1]
    runs = []
    for d, c in configs.items():
        cols, resets = _metrics(d)
        if not cols:
            continue
        label = " ".join([algos[d]] + [f"{k}={c.get(k)}" for k in differing]).strip() or algos[d] or "run"
        match = {k: str(c.get(k)) for k in differing}
        runs.append(RunData(d.name, label, str(c.get("env", "")), int(c.get("seed", 0)), d, cols, match,
                            finished=(d / RunDir.DONE).exists(), resets=resets, score=_score(algos[d])))
    return runs


def load_runs(paths: list[str | Path], partial: bool = False) -> list[RunData]:
    """Runs of every sweep directory and run directory in ``paths``.

    A run directory of a sweep (``SWEEP/runs/NAME``, listed in its manifest) is named as its
    sweep names it, so a report of some of a sweep's runs keeps the preset's labels; other run
    directories are labelled by the config keys in which they differ. Runs without metrics are
    skipped, and so are unfinished ones (no ``done.json``: still running, interrupted or failed)
    unless ``partial``: their "final" evaluations would be wherever they stopped.
    """
    runs: list[RunData] = []
    loose: list[Path] = []
    in_sweep: dict[Path, list[Path]] = {}  # a sweep directory -> run directories under its runs/, given one by one
    for p in map(Path, paths):
        if SweepDir.holds_sweep(p):
            runs += _from_sweep(p)
        elif (p / RunDir.CONFIG).exists():
            root = p.parent.parent
            if p.parent.name == SweepDir.RUNS and SweepDir.holds_sweep(root):
                in_sweep.setdefault(root, []).append(p)
            else:
                loose.append(p)
        else:
            raise FileNotFoundError(f"{p} is not a sweep directory ({SweepDir.MANIFEST}) or a run directory "
                                    f"({RunDir.CONFIG})")
    seen = {r.run_dir.resolve() for r in runs}
    for root, dirs in in_sweep.items():
        listed = {r["name"] for r in SweepDir(root).read_manifest().get("runs", [])}
        loose += [d for d in dirs if d.name not in listed]  # beside the sweep's runs, but not one of them
        names = {d.name for d in dirs} & listed
        runs += [r for r in _from_sweep(root, names) if r.run_dir.resolve() not in seen]
    if loose:
        runs += _from_run_dirs(loose)
    return runs if partial else [r for r in runs if r.finished]
