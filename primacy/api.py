"""Train and resume from Python, with the same run directories as the command line.

>>> [run_dir] = primacy.train("mbpo", ["env=InvertedPendulum-v5", "overlay=tiny"])  # doctest: +SKIP
>>> primacy.resume(run_dir)  # doctest: +SKIP

A run directory made here is one ``primacy resume`` and ``primacy report`` read.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Any

from primacy.config import build_config, describe, to_yaml
from primacy.drivers import program, programs
from primacy.errors import ConfigError
from primacy.run import launch
from primacy.run.algorithm import Algorithm, several_seeds
from primacy.run.launch import group_members, seed_run_dir
from primacy.run.rundir import RunDir

__all__ = ["RESUME_KEYS", "open_run", "program", "programs", "resume", "run_seeds", "train"]

RESUME_KEYS = ("total_steps", "device", "run.threads", "run.progress", "run.checkpoint_every")


def _declare_artifacts(entry: Algorithm) -> None:
    """Declare the artifacts ``entry`` lists (``Algorithm.artifacts``) to :class:`RunDir` before a run
    directory is checked, so a directory of an unfinished run of ours holding them is recognised."""
    for name in entry.artifact_names():
        RunDir.declare(name)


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
    for key in sorted(started.keys()):  # a setting added since the run started has its `before` value
        if started.get(key) != now.get(key):
            raise ConfigError(f"cannot resume {run_dir.path}: its config.yaml was edited ({key}: "
                              f"{started.get(key)!r} at the start, {now.get(key)!r} now); a resume may change only "
                              f"{', '.join(RESUME_KEYS)}, on the command line")


def _members(algo: str, entry: Algorithm, cfg: Any) -> tuple[list[Any], list[RunDir]]:
    """The configs and run directories of the run of ``cfg``, one per seed of :func:`run_seeds` (``seed=N`` is
    ``seeds=N``): each its seed, and its directory ``run.dir`` with ``{seed}`` filled in; without ``{seed}``,
    ``run.dir`` itself for one seed and ``run.dir/s<seed>`` for several; without ``run.dir``,
    ``runs/<algo>-<env>-s<seed>-<timestamp>``."""
    seeds = run_seeds(cfg)
    if len(seeds) > 1 and not entry.seed_axis:
        raise several_seeds(algo)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    pattern = cfg.run.dir or str(Path("runs") / f"{algo}-{cfg.env.replace('/', '_')}-s{{seed}}-{stamp}")
    dirs_ = [pattern] if len(seeds) == 1 and "{seed}" not in pattern else [seed_run_dir(pattern, s) for s in seeds]
    one: dict[str, Any] = {"seeds": []} if hasattr(cfg, "seeds") else {}  # each member's config is of its seed alone
    cfgs = [dataclasses.replace(cfg, seed=s, run=dataclasses.replace(cfg.run, dir=d), **one)
            for s, d in zip(seeds, dirs_, strict=True)]
    dirs = [RunDir(c.run.dir) for c in cfgs]
    if len({d.path.resolve() for d in dirs}) < len(dirs):
        raise ConfigError(f"run.dir={cfg.run.dir} gives two seeds one directory")
    return cfgs, dirs


def run_seeds(cfg: Any) -> list[int]:
    """The seeds of a run of ``cfg``: ``seeds``, or ``[seed]`` (``seed=N`` is shorthand for ``seeds=N``)."""
    return list(getattr(cfg, "seeds", None) or [cfg.seed])


def _check_inputs(entry: Algorithm, cfgs: list[Any]) -> None:
    """The entry's checks of what its runs read from other runs (``Algorithm.check_inputs``)."""
    for cfg in cfgs:
        entry.run_check_inputs(cfg)


def train(algo: str, settings: list[str] | None = None) -> list[Path]:
    """Run ``algo`` with ``key=value`` settings to the end; returns the run directory of each seed, in seed
    order (one for a run of one seed).

    ``seed=N`` is shorthand for ``seeds=N``; ``seeds=0,1,2`` trains several seeds in one process (an
    algorithm with a seed axis). ``run.dir`` may hold ``{seed}`` (each seed's directory); without it one seed
    goes to ``run.dir`` and several to ``run.dir/s<seed>``, and without ``run.dir`` each to
    ``runs/<algo>-<env>-s<seed>-<timestamp>``.

    Raises:
        ConfigError: bad settings or run directories (nothing was written).
    """
    entry = program(algo)
    cfg = build_config(entry, settings)
    cfgs, dirs = _members(algo, entry, cfg)
    _check_inputs(entry, cfgs)
    _declare_artifacts(entry)
    launch.start(algo, entry.build, cfgs, [to_yaml(c) for c in cfgs], dirs, [{FIXED: fixed_settings(c)} for c in cfgs])
    return [d.path for d in dirs]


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
    With ``resume`` it is restored from each seed's checkpoint. Its seeds and directories are :func:`train`'s.
    """
    entry = program(algo)
    cfg = build_config(entry, settings)
    cfgs, dirs = _members(algo, entry, cfg)
    _check_inputs(entry, cfgs)
    run = entry.build(cfgs, dirs, [d.load_checkpoint() for d in dirs] if resume else None)
    run.start()
    return run
