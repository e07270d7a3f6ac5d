"""A seed axis: several seeds of one config trained in one process (issue 12).

Each seed has a run directory of its own, in the single-run format: its ``config.yaml``
(its seed), ``metrics.csv``, events, its artifacts and a checkpoint of its own parts, which
``primacy report`` reads as any run's. ``meta.json`` names the seed group (each member's
path relative to this one), so ``primacy resume`` on any member continues the whole group.

Consistency: the members save one after the other, so a kill in between leaves some at env
step ``t`` and the rest at the checkpoint before. Each member keeps that previous checkpoint
too (``checkpoints/previous.pt``), and :func:`group_checkpoints` resumes every member from
the latest env step they all have.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol

from primacy.errors import ConfigError
from primacy.run.launch import train_to_done
from primacy.run.rundir import RunDir
from primacy.run.shell import RunShell

__all__ = ["SEED_GROUP", "GroupRun", "build_members", "group_checkpoints", "group_members", "join_shells",
           "parse_seeds", "resume_group", "same_but_seed", "seed_run_dir", "start_group", "start_shells"]

SEED_GROUP = "seed_group"  # meta.json: the members' paths, relative to the member holding it


class GroupRun(Protocol):
    """What an algorithm's seed-axis build function returns."""

    shells: list[RunShell]

    def start(self) -> None: ...

    def train(self) -> None: ...


BuildGroup = Callable[[list[Any], list[RunDir], "list[dict[str, Any]] | None"], GroupRun]


def same_but_seed(cfgs: list[Any]) -> None:
    """``ConfigError`` unless the configs differ only in ``seed`` and ``run.*``."""
    def key(c: Any) -> Any:
        return {k: v for k, v in vars(c).items() if k not in ("seed", "run")}

    if any(key(c) != key(cfgs[0]) for c in cfgs[1:]):
        raise ConfigError("the seeds of a seed axis must share one config (only seed and run.dir may differ)")


def build_members(build: Callable[[Any, RunDir, Any], Any], cfgs: list[Any], dirs: list[RunDir],
                  checkpoints: list[dict[str, Any]] | None) -> list[Any]:
    """Each seed's ordinary run (``build(cfg, run_dir, checkpoint)``, the registry's runner), its configs checked to
    differ only in seed and ``run.*`` and its shells joined (:func:`join_shells`)."""
    same_but_seed(cfgs)
    runs = [build(c, d, k) for c, d, k in zip(cfgs, dirs, checkpoints or [None] * len(cfgs), strict=True)]
    join_shells([r.shell for r in runs], [c.seed for c in cfgs])
    return runs


def join_shells(shells: list[RunShell], seeds: list[int]) -> None:
    """Set up the shells of a seed axis' members: each keeps its previous checkpoint, its rows name
    its seed, and only the first shows a progress bar and the run's notes."""
    for i, (shell, seed) in enumerate(zip(shells, seeds, strict=True)):
        shell.keep_previous = True
        shell.summary = lambda row, seed=seed, summary=shell.summary: f"seed {seed} | {summary(row)}"
        if i:
            shell.progress, shell.notes = False, []
    shells[0].notes.append(f"seed axis: seeds {seeds} in one process")


def start_shells(shells: list[RunShell]) -> None:
    """Start (on resume: restore) every member's shell; they share the first one's wall clock."""
    for shell in shells:
        shell.start()
        shell.clock = shells[0].clock


def parse_seeds(text: str) -> list[int]:
    """``0,1,2`` or ``[0,1,2]`` → ``[0, 1, 2]`` (``ConfigError`` for anything else or a repeated seed)."""
    items = [t.strip() for t in text.strip().removeprefix("[").removesuffix("]").split(",") if t.strip()]
    try:
        seeds = [int(t) for t in items]
    except ValueError:
        raise ConfigError(f"seeds={text}: seeds are comma-separated integers, e.g. seeds=0,1,2") from None
    if not seeds:
        raise ConfigError("seeds= needs at least one seed, e.g. seeds=0,1,2")
    if len(set(seeds)) != len(seeds):
        raise ConfigError(f"seeds={text} repeats a seed")
    return seeds


def seed_run_dir(pattern: str, seed: int) -> str:
    """Seed ``seed``'s directory: ``pattern`` with ``{seed}`` filled in, else ``pattern/s<seed>``."""
    return pattern.replace("{seed}", str(seed)) if "{seed}" in pattern else str(Path(pattern) / f"s{seed}")


def group_members(run_dir: RunDir) -> list[RunDir] | None:
    """The members of ``run_dir``'s seed group (itself included, in seed order); ``None`` for a single run."""
    rel = run_dir.read_meta().get(SEED_GROUP)
    if rel is None:
        return None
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


def start_group(algo: str, build: BuildGroup, cfgs: list[Any], yamls: list[str], dirs: list[RunDir],
                metas: list[dict[str, Any]] | None = None) -> GroupRun:
    """New runs of ``algo``, one per config (seed), trained together in this process; ``metas``: more
    fields of each member's ``meta.json``."""
    for d in dirs:
        d.check_new()
    _lock_all(dirs)
    try:
        run = build(cfgs, dirs, None)
        for d, text, meta in zip(dirs, yamls, metas or [{}] * len(dirs), strict=True):
            d.write_config(text)
            d.write_meta(algo, **meta, **{SEED_GROUP: _relative(dirs, d)})
        run.start()
        train_to_done(run.train, run.shells, dirs)
    finally:
        for d in dirs:
            d.unlock()
    return run


def resume_group(build: BuildGroup, cfgs: list[Any], yamls: list[str], dirs: list[RunDir]) -> GroupRun:
    """Continue a seed group from the latest env step all its members have checkpointed."""
    _lock_all(dirs)
    try:
        checkpoints = group_checkpoints(dirs)
        step, total = int(checkpoints[0]["step"]), cfgs[0].total_steps
        if step > total:
            raise ConfigError(f"total_steps={total} is below the checkpoints' env step {step}")
        run = build(cfgs, dirs, checkpoints)
        run.start()  # restores every member; checkpoints that do not fit are refused here
        for d, text in zip(dirs, yamls, strict=True):
            d.write_config(text)
        train_to_done(run.train, run.shells, dirs)
    finally:
        for d in dirs:
            d.unlock()
    return run
