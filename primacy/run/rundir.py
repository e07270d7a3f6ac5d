"""The run directory: the generic file names of a run, and its lifecycle.

::

    RUN_DIR/
      .lock                 flock held by the process writing the run
      config.yaml           the fully resolved config (rewritten on resume only once it is valid)
      meta.json             algorithm, command line, creation time
      metrics.csv           one row per evaluation, the algorithm's declared metrics
      reset_events.jsonl    one line per reset
      events/               TensorBoard
      checkpoints/latest.pt everything a resume needs (atomic; read with weights_only=True)
      checkpoints/previous.pt  the checkpoint before it (members of a seed axis only)
      learning_curve.png    written when the run ends
      log.txt               the run's console output, where a driver (a sweep) captures it
      done.json             written last, only by a run that finished

Beside these, each part of an algorithm writes its own artifacts (a saved actor, a replay
buffer, ...). Their names are constants of the parts' modules; an algorithm's registry entry lists
them (``Algorithm.artifacts``), and a run declares them with :meth:`RunDir.declare` before its
directory is checked. This module never spells them.

A new run may only go into a missing or empty directory, or one holding only a primacy run
that never checkpointed (its ``meta.json`` is ours and every entry is a generic or declared
name); anything else is refused before a file is written, so a user's own ``metrics.csv``
(or a file named like an artifact) is never overwritten.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import IO, Any, ClassVar

import yaml

from primacy.errors import ConfigError
from primacy.run.checkpoint import CheckpointError, atomic_write_text, load_safe, save_safe
from primacy.run.lock import DirectoryBusy, hold_lock

__all__ = ["CHECKPOINT_FORMAT", "RunDir", "check_writable_dir", "result_key"]

CHECKPOINT_FORMAT = "primacy-checkpoint-2"


class RunDir:
    """One run directory (see the module docstring for its files).

    Args:
        path: the directory (need not exist yet).
    """

    CONFIG = "config.yaml"
    META = "meta.json"
    METRICS = "metrics.csv"
    EVENTS = "reset_events.jsonl"
    TENSORBOARD = "events"
    CHECKPOINTS = "checkpoints"
    CHECKPOINT = f"{CHECKPOINTS}/latest.pt"
    PREVIOUS = f"{CHECKPOINTS}/previous.pt"  # a seed axis's member keeps the one before latest too
    CURVE = "learning_curve.png"
    DONE = "done.json"
    LOCK = ".lock"
    LOG = "log.txt"  # written by a driver (a sweep) beside the run's own files, before the run starts
    GENERIC = frozenset({CONFIG, META, METRICS, EVENTS, TENSORBOARD, CHECKPOINTS, CURVE, DONE, LOCK, LOG})
    _artifacts: ClassVar[set[str]] = set()  # declared by the parts (:meth:`declare`)

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self._lock: IO | None = None

    @classmethod
    def declare(cls, name: str) -> str:
        """Declare ``name``, a file or folder some part writes into every run directory it runs
        in, as a run's own (``check_new`` accepts it in a run of ours); returns ``name``.

        ``primacy.api`` declares the artifacts of an algorithm's registry entry before a run starts.
        """
        if not name or "/" in name or name.startswith(".") or name in cls.GENERIC:
            raise ValueError(f"artifact name {name!r}: a plain file name, not a generic run file")
        cls._artifacts.add(name)
        return name

    @classmethod
    def own_names(cls) -> frozenset[str]:
        """Every entry a run directory of ours may hold: the generic names and the declared artifacts."""
        return cls.GENERIC | cls._artifacts

    def file(self, name: str) -> Path:
        """The path of a generic or declared name."""
        return self.path / name

    @property
    def checkpoint(self) -> Path:
        return self.path / self.CHECKPOINT

    # ------------------------------------------------------------------ state
    def state(self) -> str:
        """``done`` (finished), ``resume`` (has a checkpoint) or ``new``."""
        if self.file(self.DONE).exists():
            return "done"
        if self.checkpoint.exists():
            return "resume"
        return "new"

    def check_new(self) -> None:
        """Refuse (``ConfigError``) a path that cannot hold a new run: a file, a directory that is
        not writable, one holding a run, or one holding files that are not a primacy run's."""
        p = self.path
        if p.exists() and not p.is_dir():
            raise ConfigError(f"run.dir {p} is a file, not a directory")
        if self.checkpoint.exists():
            raise ConfigError(f"{p} already holds a run; continue it with `primacy resume {p}` or pick another run.dir")
        entries = sorted(x.name for x in p.iterdir()) if p.is_dir() else []
        if not set(entries) <= {self.LOG, self.LOCK}:  # not empty, nor a sweep's run before its start
            foreign = [n for n in entries if n not in self.own_names()] or ([] if self._ours() else entries)
            if foreign:
                raise ConfigError(f"run.dir {p} holds files that are not a primacy run's ({', '.join(foreign[:3])}"
                                  f"{', ...' if len(foreign) > 3 else ''}); pick an empty or new directory")
        check_writable_dir(p, "run.dir")

    def _ours(self) -> bool:
        """A primacy run (its ``meta.json`` names an algorithm) that never checkpointed."""
        try:
            self.read_meta()
            return True
        except ConfigError:
            return False

    def read_meta(self) -> dict[str, Any]:
        """``meta.json`` (``ConfigError`` when missing or broken)."""
        try:
            meta = json.loads(self.file(self.META).read_text())
            if not isinstance(meta, dict) or not isinstance(meta.get("algo"), str):
                raise ValueError("no algorithm named")
            return meta
        except (OSError, ValueError) as exc:
            raise ConfigError(f"{self.file(self.META)} is broken ({_first_line(exc)})") from None

    def read_config(self) -> dict[str, Any]:
        """``config.yaml`` as a mapping (``ConfigError`` when missing or broken)."""
        try:
            data = yaml.safe_load(self.file(self.CONFIG).read_text())
            if not isinstance(data, dict):
                raise ValueError("not a mapping")
            return data
        except (OSError, ValueError, yaml.YAMLError) as exc:
            raise ConfigError(f"{self.file(self.CONFIG)} is broken ({_first_line(exc)})") from None

    def check_resumable(self) -> None:
        """Refuse a directory that has no run to resume (``ConfigError``)."""
        need = [self.META, self.CONFIG, self.CHECKPOINT]
        if not self.path.is_dir() or not all(self.file(n).exists() for n in need):
            raise ConfigError(f"{self.path} is not a resumable run directory (needs {', '.join(need)})")

    def result_key(self) -> str | None:
        """What identifies this run's result: a hash of the algorithm and its resolved config
        without ``run.*`` and ``device`` (where and how it ran, not what); ``None`` if unreadable."""
        try:
            return result_key(self.read_meta()["algo"], self.read_config())
        except ConfigError:
            return None

    # ------------------------------------------------------------------ lifecycle
    def lock(self) -> None:
        """Take the directory's lock for the life of this process (``ConfigError`` if busy)."""
        try:
            self._lock = hold_lock(self.path)
        except DirectoryBusy as exc:
            raise ConfigError(str(exc)) from None
        for stale in self.path.glob("**/.*.tmp"):  # left by a kill mid-write; we hold the lock
            stale.unlink(missing_ok=True)

    def unlock(self) -> None:
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def write_config(self, text: str) -> None:
        atomic_write_text(self.file(self.CONFIG), text)

    def write_meta(self, algo: str, **extra: Any) -> None:
        from primacy.run.machine import machine

        meta = {"algo": algo, "argv": sys.argv[1:], "created": time.strftime("%Y-%m-%dT%H:%M:%S"),
                "machine": machine(), **extra}
        atomic_write_text(self.file(self.META), json.dumps(meta, indent=1))

    def load_checkpoint(self, map_location: Any = "cpu", previous: bool = False) -> dict[str, Any]:
        """The checkpoint (with ``previous``, the one before it), loaded safely (``ConfigError`` when
        it is missing, broken, unsafe or foreign)."""
        path = self.file(self.PREVIOUS) if previous else self.checkpoint
        try:
            state = load_safe(path, map_location=map_location)
        except CheckpointError as exc:
            raise ConfigError(f"cannot resume: {exc}") from None
        if state.get("format") != CHECKPOINT_FORMAT:
            raise ConfigError(f"cannot resume: {path} is not a {CHECKPOINT_FORMAT} checkpoint "
                              f"(format {state.get('format')!r})")
        return state

    def save_checkpoint(self, state: dict[str, Any], keep_previous: bool = False) -> None:
        """Write the checkpoint atomically (``RunError`` on a full disk; the previous one stays).

        With ``keep_previous`` the checkpoint it replaces becomes ``previous.pt`` first (a hard
        link, renamed into place: no copy, and ``latest.pt`` exists at every moment)."""
        if keep_previous and self.checkpoint.exists():
            link = self.checkpoint.with_name(".previous.pt.link.tmp")
            link.unlink(missing_ok=True)
            try:
                os.link(self.checkpoint, link)
            except OSError:  # a filesystem without hard links: a copy
                shutil.copyfile(self.checkpoint, link)
            os.replace(link, self.file(self.PREVIOUS))
        save_safe(self.checkpoint, {"format": CHECKPOINT_FORMAT, **state})

    def write_done(self, env_step: int, wall_s: float) -> None:
        done = {"env_step": env_step, "wall_s": wall_s, "finished": time.strftime("%Y-%m-%dT%H:%M:%S")}
        atomic_write_text(self.file(self.DONE), json.dumps(done))


def result_key(algo: str, config: dict[str, Any], _depth: int = 0) -> str:
    """Content hash of a run's result: its algorithm and resolved config, ``run.*`` and ``device`` left out.

    A setting naming a finished run (its directory, or a file in it) counts as that run's own result key,
    not as its path: two runs that read one recorded run through two sweeps' links have one key, so a sweep
    reuses the other's run."""
    what = {k: v for k, v in config.items() if k not in ("run", "device")}
    what = _by_content(what, _depth)
    text = json.dumps({"algo": algo, "config": what}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def _by_content(value: Any, depth: int) -> Any:
    """``value`` with every string naming a finished run's directory (or a file in one) replaced by that
    run's result key; nested runs are followed a few levels deep at most."""
    if isinstance(value, dict):
        return {k: _by_content(v, depth) for k, v in value.items()}
    if isinstance(value, list):
        return [_by_content(v, depth) for v in value]
    if not isinstance(value, str) or os.sep not in value or depth >= 3:
        return value
    path = Path(value)
    for d in (path, path.parent):
        run = RunDir(d)
        if run.file(RunDir.DONE).is_file() and run.file(RunDir.CONFIG).is_file():
            try:
                inner = result_key(run.read_meta()["algo"], run.read_config(), depth + 1)
            except ConfigError:
                return value
            return {"run": inner, "file": path.name if d != path else ""}
    return value


def _first_line(exc: BaseException) -> str:
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0]


def check_writable_dir(path: str | Path, what: str) -> None:
    """``path`` is, or can be made as, a writable directory (``ConfigError`` if not).

    Tries a temporary file in ``path`` or its nearest existing parent, removed at once
    (``os.access`` says yes to root even where nothing can be created).
    """
    path = Path(path)
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    if not p.is_dir():
        raise ConfigError(f"{what} {path}: {p} is a file, not a directory")
    try:
        with tempfile.TemporaryFile(dir=p):
            pass
    except OSError as exc:
        raise ConfigError(f"{what} {path} is not writable ({exc.strerror or exc})") from None
