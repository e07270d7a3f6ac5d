"""Train and resume from Python, with the same run directories as the command line.

>>> run_dir = primacy.train("mbpo", ["env=InvertedPendulum-v5", "overlay=tiny"])  # doctest: +SKIP
>>> primacy.resume(run_dir)  # doctest: +SKIP

A run directory made here is one ``primacy resume`` and ``primacy report`` read.
"""

from __future__ import annotations

import importlib
import time
from pathlib import Path
from typing import Any

from primacy.algos import Algorithm, algorithm
from primacy.config import build_config, to_yaml
from primacy.errors import ConfigError
from primacy.run import launch
from primacy.run.rundir import RunDir
from primacy.run.seed_group import group_members, parse_seeds, resume_group, seed_run_dir, start_group

__all__ = ["RESUME_KEYS", "open_run", "resume", "split_seeds", "train", "train_seeds"]

RESUME_KEYS = ("total_steps", "device", "run.threads", "run.progress", "run.checkpoint_every")


def _declare_artifacts(entry: Algorithm) -> None:
    """Import the modules that build ``entry``'s runs before a new run directory is checked: their
    parts declare the names of their artifacts to :class:`RunDir` when imported."""
    for where in (entry.runner, entry.seed_axis):
        if where:
            importlib.import_module(where.partition(":")[0])


def default_run_dir(algo: str, cfg: Any) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    return Path("runs") / f"{algo}-{cfg.env.replace('/', '_')}-s{cfg.seed}-{stamp}"


def train(algo: str, settings: list[str] | None = None) -> Path:
    """Run ``algo`` with ``key=value`` settings to the end; returns the run directory.

    Raises:
        ConfigError: bad settings or run directory (nothing was written).
    """
    entry = algorithm(algo)
    if any(item.startswith("seeds=") for item in settings or []):
        raise ConfigError("seeds= trains several runs: use primacy.train_seeds (the command line does)")
    cfg = build_config(algo, settings)
    run_dir = RunDir(cfg.run.dir or default_run_dir(algo, cfg))
    _declare_artifacts(entry)
    launch.start(algo, entry.build, cfg, to_yaml(cfg), run_dir)
    return run_dir.path


def split_seeds(settings: list[str] | None) -> tuple[list[int] | None, list[str]]:
    """``seeds=0,1,2`` taken out of ``settings`` (``None`` when absent) and the other settings."""
    rest, seeds = [], None
    for item in settings or []:
        if item.startswith("seeds="):
            seeds = parse_seeds(item.split("=", 1)[1])
        else:
            rest.append(item)
    if seeds is not None and any(item.startswith("seed=") for item in rest):
        raise ConfigError("give seed= or seeds=, not both")
    return seeds, rest


def train_seeds(algo: str, seeds: list[int], settings: list[str] | None = None) -> list[Path]:
    """Train ``seeds`` of one config in one process (the seed axis); returns each seed's run directory.

    ``run.dir`` may hold ``{seed}`` (each seed's directory); without it each seed goes to
    ``run.dir/s<seed>``, and without ``run.dir`` to ``runs/<algo>-<env>-s<seed>-<timestamp>``.

    Raises:
        ConfigError: bad settings or run directories, or an algorithm without a seed axis
            (nothing was written).
    """
    entry = algorithm(algo)
    entry.check_seed_axis()
    base = build_config(algo, settings)  # checks the settings (and the env) once
    stamp = time.strftime("%Y%m%d-%H%M%S")
    pattern = base.run.dir or str(Path("runs") / f"{algo}-{base.env.replace('/', '_')}-s{{seed}}-{stamp}")
    cfgs = [build_config(algo, [*(settings or []), f"seed={seed}", f"run.dir={seed_run_dir(pattern, seed)}"],
                         check=False) for seed in seeds]
    dirs = [RunDir(c.run.dir) for c in cfgs]
    if len({d.path.resolve() for d in dirs}) < len(dirs):
        raise ConfigError(f"run.dir={base.run.dir} gives two seeds one directory")
    _declare_artifacts(entry)
    start_group(algo, entry.build_group, cfgs, [to_yaml(c) for c in cfgs], dirs)
    return [d.path for d in dirs]


def resume(run_dir: str | Path, settings: list[str] | None = None) -> Path:
    """Continue the run in ``run_dir`` from its last checkpoint, exactly; returns the run directory.

    Only :data:`RESUME_KEYS` may be changed. ``config.yaml`` is rewritten only once the
    checkpoint has loaded and the changed settings are known to be valid.
    """
    rd = RunDir(run_dir)
    rd.check_resumable()
    for item in settings or []:
        key = item.split("=", 1)[0]
        if key not in RESUME_KEYS:
            raise ConfigError(f"cannot change {key!r} on resume; allowed: {', '.join(RESUME_KEYS)}")
    algo = rd.read_meta()["algo"]
    entry = algorithm(algo)
    members = group_members(rd)
    if members is not None:  # a member of a seed axis: the whole group continues
        cfgs = [build_config(algo, settings, base=m.read_config()) for m in members]
        resume_group(entry.build_group, cfgs, [to_yaml(c) for c in cfgs], members)
        return rd.path
    cfg = build_config(algo, settings, base=rd.read_config())
    launch.resume(entry.build, cfg, to_yaml(cfg), rd)
    return rd.path


def open_run(algo: str, settings: list[str] | None = None, resume: bool = False) -> Any:
    """A run object ready to step or ``train()``, for notebooks and tests.

    Unlike :func:`train` it takes no lock and writes no ``config.yaml``/``meta.json``/
    ``done.json``: the caller drives it (``run.train()``) and closes it (``run.shell.close()``).
    With ``resume`` it is restored from ``run.dir``'s checkpoint.
    """
    entry = algorithm(algo)
    cfg = build_config(algo, settings)
    run_dir = RunDir(cfg.run.dir or default_run_dir(algo, cfg))
    run = entry.build(cfg, run_dir, run_dir.load_checkpoint() if resume else None)
    run.shell.start()
    return run
