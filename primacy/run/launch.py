"""Starting and resuming a run: the whole lifecycle of a run directory, for every algorithm.

:func:`start` and :func:`resume` check the directory, lock it, build the run (which
allocates and, on resume, restores every part), only then write ``config.yaml`` (and
``meta.json``), train, and write ``done.json`` last. Bad input is a
:class:`~primacy.errors.ConfigError` raised before any file is written or changed.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

from primacy.errors import ConfigError
from primacy.run.rundir import RunDir
from primacy.run.shell import RunShell

__all__ = ["Interrupted", "Run", "resume", "start", "train_to_done"]


class Interrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGINT) during training; the last checkpoint is kept."""

    def __init__(self, path: Any, step: int):
        super().__init__(f"interrupted at env step {step}")
        self.path, self.step = path, step


class Run(Protocol):
    """What an algorithm's build function returns."""

    shell: RunShell

    def train(self) -> None: ...


Build = Callable[[Any, RunDir, "dict[str, Any] | None"], Run]


def train_to_done(train: Callable[[], None], shells: list[RunShell], dirs: list[RunDir]) -> None:
    """``train()``, then ``done.json`` in each directory; Ctrl-C becomes :class:`Interrupted`; the
    shells are closed either way (one shell and directory for a run, one per seed for a seed axis)."""
    try:
        train()
    except KeyboardInterrupt:
        raise Interrupted(dirs[0].path, shells[0].step) from None
    finally:
        for shell in shells:
            shell.close()
    for d, shell in zip(dirs, shells, strict=True):
        d.write_done(shell.step, shell.clock())


def _train(run: Run, run_dir: RunDir) -> None:
    train_to_done(run.train, [run.shell], [run_dir])


def start(algo: str, build: Build, cfg: Any, config_yaml: str, run_dir: RunDir, meta: dict[str, Any] | None = None
          ) -> Run:
    """A new run of ``algo`` in ``run_dir``; returns the finished run. ``meta``: more fields of ``meta.json``."""
    run_dir.check_new()
    run_dir.lock()
    try:
        run = build(cfg, run_dir, None)
        run_dir.write_config(config_yaml)
        run_dir.write_meta(algo, **(meta or {}))
        run.shell.start()
        _train(run, run_dir)
    finally:
        run_dir.unlock()
    return run


def resume(build: Build, cfg: Any, config_yaml: str, run_dir: RunDir) -> Run:
    """Continue the run in ``run_dir`` (already checked with ``check_resumable``) with ``cfg``."""
    run_dir.lock()
    try:
        checkpoint = run_dir.load_checkpoint()
        if checkpoint["step"] > cfg.total_steps:
            raise ConfigError(f"total_steps={cfg.total_steps} is below the checkpoint's env step {checkpoint['step']}")
        run = build(cfg, run_dir, checkpoint)
        run.shell.start()  # restores every part; a checkpoint that does not fit is refused here
        run_dir.write_config(config_yaml)
        _train(run, run_dir)
    finally:
        run_dir.unlock()
    return run
