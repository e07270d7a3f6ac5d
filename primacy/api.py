"""Train and resume from Python, with the same run directories as the command line.

>>> run_dir = primacy.train("mbpo", ["env=InvertedPendulum-v5", "overlay=tiny"])  # doctest: +SKIP
>>> primacy.resume(run_dir)  # doctest: +SKIP

A run directory made here is one ``primacy resume`` and ``primacy report`` read.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Any

from primacy.algos import ALGORITHMS, Algorithm, algorithm
from primacy.config import build_config, describe, to_yaml
from primacy.errors import ConfigError
from primacy.run import launch
from primacy.run.launch import group_members, seed_run_dir
from primacy.run.rundir import RunDir

__all__ = ["RESUME_KEYS", "open_run", "program", "programs", "resume", "train"]

RESUME_KEYS = ("total_steps", "device", "run.threads", "run.progress", "run.checkpoint_every")


def _declare_artifacts(entry: Algorithm) -> None:
    """Declare the artifacts ``entry`` lists (``Algorithm.artifacts``) to :class:`RunDir` before a run
    directory is checked, so a directory of an unfinished run of ours holding them is recognised."""
    for name in entry.artifact_names():
        RunDir.declare(name)


def _drivers() -> dict[str, Algorithm]:
    from primacy.autombpo.training import CONTROLLER_TRAINING

    return {CONTROLLER_TRAINING.name: CONTROLLER_TRAINING}


def programs() -> dict[str, Algorithm]:
    """Everything ``primacy train`` runs: the registry's algorithms and the drivers above it."""
    return {**ALGORITHMS, **_drivers()}


def program(name: str) -> Algorithm:
    """The entry ``primacy train NAME`` runs (``ConfigError`` when there is none)."""
    found = programs().get(name)
    if found is None:
        return algorithm(name)  # its one-line error
    return found


FIXED = "settings"
"""``meta.json``: the run's settings that a resume may not change (every key but :data:`RESUME_KEYS`)."""


def fixed_settings(cfg: Any) -> dict[str, Any]:
    """Every setting of ``cfg`` but :data:`RESUME_KEYS` (and ``run.dir``), as plain JSON values."""
    return {k: v for k, v, _ in describe(cfg) if k not in RESUME_KEYS and k != "run.dir"}


def check_unedited(run_dir: RunDir, cfg: Any) -> None:
    """``ConfigError`` when ``config.yaml`` no longer holds the settings the run started with (it was edited
    by hand); runs made before ``meta.json`` recorded them are not checked here."""
    started = run_dir.read_meta().get(FIXED)
    if started is None:
        return
    now = fixed_settings(cfg)
    for key in sorted(started.keys() | now.keys()):
        if started.get(key) != now.get(key):
            raise ConfigError(f"cannot resume {run_dir.path}: its config.yaml was edited ({key}: "
                              f"{started.get(key)!r} at the start, {now.get(key)!r} now); a resume may change only "
                              f"{', '.join(RESUME_KEYS)}, on the command line")


def default_run_dir(algo: str, cfg: Any) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    return Path("runs") / f"{algo}-{cfg.env.replace('/', '_')}-s{cfg.seed}-{stamp}"


def _members(algo: str, entry: Algorithm, cfg: Any) -> tuple[list[Any], list[RunDir]]:
    """The configs and run directories of the run of ``cfg``: itself, or with ``seeds=`` one per seed (its
    seed, ``run.dir`` with ``{seed}`` filled in or ``run.dir/s<seed>``)."""
    seeds = list(getattr(cfg, "seeds", None) or [])
    if not seeds:
        return [cfg], [RunDir(cfg.run.dir or default_run_dir(algo, cfg))]
    if len(seeds) > 1 and not entry.seed_axis:
        raise ConfigError(f"seeds= (several seeds in one process) is not built for {algo}; "
                          "train one seed per process (seed=N, or a sweep)")
    stamp = time.strftime("%Y%m%d-%H%M%S")
    pattern = cfg.run.dir or str(Path("runs") / f"{algo}-{cfg.env.replace('/', '_')}-s{{seed}}-{stamp}")
    cfgs = [dataclasses.replace(cfg, seed=s, seeds=[], run=dataclasses.replace(cfg.run, dir=seed_run_dir(pattern, s)))
            for s in seeds]
    dirs = [RunDir(c.run.dir) for c in cfgs]
    if len({d.path.resolve() for d in dirs}) < len(dirs):
        raise ConfigError(f"run.dir={cfg.run.dir} gives two seeds one directory")
    return cfgs, dirs


def _check_inputs(entry: Algorithm, cfgs: list[Any]) -> None:
    """The entry's checks of what its runs read from other runs (``Algorithm.check_inputs``)."""
    if entry.check_inputs is not None:
        for cfg in cfgs:
            entry.check_inputs(cfg)


def train(algo: str, settings: list[str] | None = None) -> Path | list[Path]:
    """Run ``algo`` with ``key=value`` settings to the end; returns the run directory, or with ``seeds=``
    (several seeds in one process) each seed's, in seed order.

    With ``seeds=``, ``run.dir`` may hold ``{seed}`` (each seed's directory); without it each seed goes
    to ``run.dir/s<seed>``, and without ``run.dir`` to ``runs/<algo>-<env>-s<seed>-<timestamp>``.

    Raises:
        ConfigError: bad settings or run directories (nothing was written).
    """
    entry = program(algo)
    cfg = build_config(entry, settings)
    cfgs, dirs = _members(algo, entry, cfg)
    _check_inputs(entry, cfgs)
    _declare_artifacts(entry)
    launch.start(algo, entry.build, cfgs, [to_yaml(c) for c in cfgs], dirs, [{FIXED: fixed_settings(c)} for c in cfgs])
    return [d.path for d in dirs] if getattr(cfg, "seeds", None) else dirs[0].path


def resume(run_dir: str | Path, settings: list[str] | None = None) -> Path:
    """Continue the run in ``run_dir`` from its last checkpoint, exactly (a member of a run of several seeds:
    every member); returns the run directory.

    Only :data:`RESUME_KEYS` may be changed. ``config.yaml`` is rewritten only once the
    checkpoint has loaded and the changed settings are known to be valid.
    """
    rd = RunDir(run_dir)
    rd.check_resumable()
    for item in settings or []:
        key = item.split("=", 1)[0]
        if key not in RESUME_KEYS:
            raise ConfigError(f"cannot change {key!r} on resume; allowed: {', '.join(RESUME_KEYS)}")
    entry = program(rd.read_meta()["algo"])
    members = group_members(rd)
    cfgs = [build_config(entry, settings, base=m.read_config()) for m in members]
    for m, c in zip(members, cfgs, strict=True):
        check_unedited(m, c)
    _check_inputs(entry, cfgs)
    launch.resume(entry.build, cfgs, [to_yaml(c) for c in cfgs], members)
    return rd.path


def open_run(algo: str, settings: list[str] | None = None, resume: bool = False) -> Any:
    """A run object ready to step or ``train()``, for notebooks and tests.

    Unlike :func:`train` it takes no lock and writes no ``config.yaml``/``meta.json``/
    ``done.json``: the caller drives it (``run.train()``) and closes its shells (``run.shells``).
    With ``resume`` it is restored from ``run.dir``'s checkpoint. One seed.
    """
    entry = program(algo)
    cfg = build_config(entry, settings)
    _check_inputs(entry, [cfg])
    run_dir = RunDir(cfg.run.dir or default_run_dir(algo, cfg))
    run = entry.build([cfg], [run_dir], [run_dir.load_checkpoint()] if resume else None)
    run.start()
    return run
