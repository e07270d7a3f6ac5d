"""The sweep directory: every file name of a sweep, in one place.

::

    SWEEP_DIR/
      .lock                 flock held by the sweep writing it
      manifest.json         the expanded runs (preset, description, overrides, runs, created)
      status.json           each run's state: done, failed (with its error), skipped
      runs/<name>/          one run directory per run (``run/rundir.py``), its console
                            output in ``log.txt`` (``RunDir.LOG``)

Sweeps beside each other (``SWEEP_DIR/../*``) may share finished runs: a run of one is a
symlink to an identical run of another.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import IO, Any

from primacy.run.checkpoint import atomic_write_text
from primacy.run.lock import hold_lock
from primacy.run.rundir import RunDir

__all__ = ["DEFAULT_SCORE_LAST", "SweepDir"]

DEFAULT_SCORE_LAST = 5
"""Evaluations averaged into a run's score unless its sweep preset declares ``score_last`` (the manifest's
``score_last``)."""


class SweepDir:
    """One sweep directory (see the module docstring for its files).

    Args:
        path: the directory (need not exist yet).
    """

    MANIFEST = "manifest.json"
    STATUS = "status.json"
    RUNS = "runs"

    def __init__(self, path: str | Path):
        self.path = Path(path)

    @classmethod
    def holds_sweep(cls, path: str | Path) -> bool:
        """Whether ``path`` is a sweep directory (it has a manifest)."""
        return (Path(path) / cls.MANIFEST).exists()

    @property
    def manifest(self) -> Path:
        return self.path / self.MANIFEST

    @property
    def status(self) -> Path:
        return self.path / self.STATUS

    def lock(self) -> IO:
        """Take the sweep's lock (released when the returned file is closed; ``DirectoryBusy`` if held)."""
        return hold_lock(self.path, "sweep")

    def run_dir(self, name: str) -> Path:
        """The directory of run ``name``."""
        return self.path / self.RUNS / name

    def log(self, name: str) -> Path:
        """Run ``name``'s console output, appended to by each process that runs it."""
        return self.run_dir(name) / RunDir.LOG

    def sibling_run_dirs(self) -> list[Path]:
        """The run directories of this sweep and of every sweep beside it, sorted."""
        return sorted(self.path.parent.glob(f"*/{self.RUNS}/*"))

    def read_manifest(self) -> dict[str, Any]:
        return json.loads(self.manifest.read_text())

    def write_manifest(self, preset: str, description: str, overrides: list[str], runs: list[dict[str, Any]],
                       score_last: int | None = None, plan: dict[str, Any] | None = None) -> None:
        """Write ``manifest.json`` atomically (the directory is made if missing), stamped now; ``score_last``:
        the preset's scoring rule (evaluations averaged into a run's score); ``plan``: its plan (score, test,
        power, the pairs compared)."""
        manifest: dict[str, Any] = {"preset": preset, "description": description, "overrides": overrides,
                                    "runs": runs, "created": time.strftime("%Y-%m-%dT%H:%M:%S")}
        if score_last is not None:
            manifest["score_last"] = int(score_last)
        if plan is not None:
            manifest["plan"] = plan
        self.path.mkdir(parents=True, exist_ok=True)
        atomic_write_text(self.manifest, json.dumps(manifest, indent=1))

    def read_status(self) -> dict[str, dict[str, Any]]:
        """``status.json`` ({} before the first run settled)."""
        return json.loads(self.status.read_text()) if self.status.exists() else {}

    def write_status(self, status: dict[str, dict[str, Any]]) -> None:
        atomic_write_text(self.status, json.dumps(status, indent=1))
