"""Starting and resuming a run, for every algorithm: a run is a group of S >= 1 seeds, written once.

Each seed has a run directory of its own, in the single-run format (its ``config.yaml`` with its
seed, ``metrics.csv``, events, its artifacts and a checkpoint of its own slice of every part),
which ``primacy report`` reads as any run's. A single run is the group of one. With several
seeds, ``meta.json`` names the group (each member's path relative to the member holding it), so
``primacy resume`` on any member continues the whole group.

:func:`start` and :func:`resume` check the directories, lock them, build the run (which
allocates and, on resume, restores every part), only then write ``config.yaml`` (and
``meta.json``), train, and write ``done.json`` last. Bad input is a
:class:`~primacy.errors.ConfigError` raised before any file is written or changed.

Consistency of a group: the members save one after the other, so a kill in between leaves some
at env step ``t`` and the rest at the checkpoint before. Each member of a group of several keeps
that previous checkpoint too (``checkpoints/previous.pt``), and :func:`group_checkpoints` resumes
every member from the latest env step they all have.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol

from primacy.errors import ConfigError
from primacy.run.rundir import RunDir
from primacy.run.shell import RunShell

__all__ = ["SEED_GROUP", "Interrupted", "Run", "group_checkpoints", "group_members", "resume", "seed_run_dir", "start"]

SEED_GROUP = "seed_group"  # meta.json: the members' paths, relative to the member holding it


class Interrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGINT) during training; the last checkpoint is kept."""

    def __init__(self, path: Any, step: int):
        super().__init__(f"interrupted at env step {step}")
        self.path, self.step = path, step


class Run(Protocol):
    """What an algorithm's build function returns: one shell per seed, ``start()`` (restores them) and ``train()``."""

    shells: list[RunShell]

    def start(self) -> None: ...

    def train(self) -> None: ...


Build = Callable[[list[Any], list[RunDir], "list[dict[str, Any]] | None"], Run]


def seed_run_dir(pattern: str, seed: int) -> str:
    """Seed ``seed``'s directory: ``pattern`` with ``{seed}`` filled in, else ``pattern/s<seed>``."""
    return pattern.replace("{seed}", str(seed)) if "{seed}" in pattern else str(Path(pattern) / f"s{seed}")


def group_members(run_dir: RunDir) -> list[RunDir]:
    """The run directories of ``run_dir``'s run, in seed order: its group's members (itself included), or
    itself alone for a run of one seed."""
    rel = run_dir.read_meta().get(SEED_GROUP)
    if rel is None:
        return [run_dir]
    members = [RunDir(os.path.normpath(run_dir.path / p)) for p in rel]
    for m in members:
        m.check_resumable()
    return members


def _relative(dirs: list[RunDir], me: RunDir) -> list[str]:
    return [os.path.relpath(d.path.resolve(), me.path.resolve()) for d in dirs]


def group_checkpoints(dirs: list[RunDir]) -> list[dict[str, Any]]:
    """Every member's checkpoint at the latest env step all of them have (see the module docstring)."""
    latest = [d.load_checkpoint() for d in dirs]
    step = min(int(c["step"]) for c in latest)
    out = []
    for d, c in zip(dirs, latest, strict=True):
        if int(c["step"]) != step:
            c = d.load_checkpoint(previous=True) if d.file(RunDir.PREVIOUS).exists() else {"step": -1}
            if int(c["step"]) != step:
                raise ConfigError(f"cannot resume the seed group: {d.path} has no checkpoint at env step {step}, "
                                  f"where the others are")
        out.append(c)
    return out


def _lock_all(dirs: list[RunDir]) -> None:
    locked = []
    try:
        for d in dirs:
            d.lock()
            locked.append(d)
    except BaseException:
        for d in locked:
            d.unlock()
        raise


def _train_to_done(run: Run, dirs: list[RunDir]) -> None:
    """``run.train()``, then ``done.json`` in each directory; Ctrl-C becomes :class:`Interrupted`; the
    shells are closed either way."""
    try:
        run.train()
    except KeyboardInterrupt:
        raise Interrupted(dirs[0].path, run.shells[0].step) from None
    finally:
        for shell in run.shells:
            shell.close()
    for d, shell in zip(dirs, run.shells, strict=True):
        d.write_done(shell.step, shell.clock())


def start(algo: str, build: Build, cfgs: list[Any], yamls: list[str], dirs: list[RunDir],
          metas: list[dict[str, Any]] | None = None) -> Run:
    """A new run of ``algo``, one config (seed) and directory per seed, trained together in this process;
    ``metas``: more fields of each ``meta.json``. Returns the finished run."""
    for d in dirs:
        d.check_new()
    _lock_all(dirs)
    try:
        run = build(cfgs, dirs, None)
        group = len(dirs) > 1
        for d, text, meta in zip(dirs, yamls, metas or [{}] * len(dirs), strict=True):
            d.write_config(text)
            d.write_meta(algo, **meta, **({SEED_GROUP: _relative(dirs, d)} if group else {}))
        run.start()
        _train_to_done(run, dirs)
    finally:
        for d in dirs:
            d.unlock()
    return run


def resume(build: Build, cfgs: list[Any], yamls: list[str], dirs: list[RunDir]) -> Run:
    """Continue a run (every member of its group) from the latest env step all its members have checkpointed."""
    _lock_all(dirs)
    try:
        checkpoints = group_checkpoints(dirs)
        step, total = int(checkpoints[0]["step"]), cfgs[0].total_steps
        if step > total:
            raise ConfigError(f"total_steps={total} is below the checkpoint's env step {step}")
        run = build(cfgs, dirs, checkpoints)
        run.start()  # restores every member; checkpoints that do not fit are refused here
        for d, text in zip(dirs, yamls, strict=True):
            d.write_config(text)
        _train_to_done(run, dirs)
    finally:
        for d in dirs:
            d.unlock()
    return run
