"""Run logging: ``metrics.csv`` (one row per evaluation), TensorBoard events, progress bar.

The columns are the algorithm's declared metrics (``run/metrics.py``); a value under an
undeclared name raises. CSV columns use underscores (``eval_return``); TensorBoard tags
put a slash after the namespace (``eval/return``, ``model/holdout_mse``, ``reset/count``).
On resume, rows past the checkpoint are dropped and TensorBoard events past it purged, so
the files read as if the run had never stopped.
"""

from __future__ import annotations

import csv
import io
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

from primacy.run.checkpoint import atomic_write_text
from primacy.run.metrics import MetricSet, tag

__all__ = ["RunLogger", "read_metrics"]


def read_metrics(path: str | Path) -> list[dict[str, str]]:
    """Rows of a ``metrics.csv`` as dicts (complete lines only)."""
    path = Path(path)
    if not path.exists():
        return []
    text = path.read_text()
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    return list(csv.DictReader(io.StringIO(text)))


class RunLogger:
    """Writes metrics rows, scalar streams and reset events of one run.

    Args:
        metrics_path: the ``metrics.csv`` to append to.
        events_path: the ``reset_events.jsonl`` to append to.
        tensorboard_dir: where TensorBoard events go (``None``: no TensorBoard).
        metrics: the declared metrics: the CSV columns, in order (``env_step`` first).
        total_steps: env steps of the run (for the ETA).
        start_step: env step the run starts or resumes at.
        progress: show a progress bar on stderr.
    """

    def __init__(
        self,
        metrics_path: Path,
        events_path: Path,
        tensorboard_dir: Path | None,
        metrics: MetricSet,
        total_steps: int,
        start_step: int = 0,
        progress: bool = True,
    ):
        self.metrics, self.columns = metrics, metrics.names
        self.metrics_path, self.events_path = Path(metrics_path), Path(events_path)
        self._truncate(start_step)
        self._csv = self.metrics_path.open("a", newline="")
        self._writer = csv.DictWriter(self._csv, fieldnames=self.columns)
        if self.metrics_path.stat().st_size == 0:
            self._writer.writeheader()
        self._tb = None
        if tensorboard_dir is not None:
            from torch.utils.tensorboard import SummaryWriter

            self._tb = SummaryWriter(str(tensorboard_dir), purge_step=start_step or None)
        self._bar = None
        if progress:
            from tqdm import tqdm

            self._bar = tqdm(total=total_steps, initial=start_step, unit="step", file=sys.stderr,
                             dynamic_ncols=True, smoothing=0.05)

    def _truncate(self, start_step: int) -> None:
        """Keep only complete rows at or before ``start_step`` (and events before it)."""
        rows = [r for r in read_metrics(self.metrics_path) if int(float(r["env_step"])) <= start_step]
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=self.columns, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
        atomic_write_text(self.metrics_path, buf.getvalue())
        if self.events_path.exists():
            keep = [ln for ln in self.events_path.read_text().splitlines()
                    if ln.strip() and _complete_event(ln) and json.loads(ln)["env_step"] <= start_step]
            atomic_write_text(self.events_path, "".join(f"{ln}\n" for ln in keep))

    def scalars(self, step: int, values: dict[str, float]) -> None:
        """TensorBoard scalars of declared metrics (column names are converted to tags)."""
        self.metrics.check(values)
        if self._tb is not None:
            for k, v in values.items():
                if isinstance(v, int | float) and math.isfinite(v):
                    self._tb.add_scalar(tag(k), v, step)

    def row(self, values: dict[str, Any]) -> None:
        """Append one metrics row (also sent to TensorBoard) and flush; every key must be declared."""
        self.metrics.check(values)
        self._writer.writerow({k: _fmt(values.get(k, "")) for k in self.columns})
        self._csv.flush()
        self.scalars(int(values["env_step"]), {k: v for k, v in values.items() if k != "env_step"})
        if self._tb is not None:
            self._tb.flush()

    def event(self, env_step: int, **fields: Any) -> None:
        """Record a discrete event (a reset) in ``reset_events.jsonl``."""
        with self.events_path.open("a") as f:
            f.write(json.dumps({"env_step": env_step, **fields}) + "\n")

    def advance(self, n: int = 1) -> None:
        """Move the progress bar ``n`` env steps on."""
        if self._bar is not None:
            self._bar.update(n)

    def print(self, line: str) -> None:
        """A line that does not break the progress bar."""
        if self._bar is not None:
            self._bar.write(line, file=sys.stderr)
        else:
            print(line, file=sys.stderr, flush=True)

    def close(self) -> None:
        self._csv.close()
        if self._tb is not None:
            self._tb.close()
        if self._bar is not None:
            self._bar.close()


def _complete_event(line: str) -> bool:
    try:
        json.loads(line)
        return True
    except json.JSONDecodeError:
        return False


def _fmt(v: Any) -> Any:
    if isinstance(v, float):
        return f"{v:.10g}"
    return v


class Stopwatch:
    """Wall-clock seconds that survive a resume (``offset`` is the time already spent)."""

    def __init__(self, offset: float = 0.0):
        self.offset, self.t0 = offset, time.perf_counter()

    def __call__(self) -> float:
        return self.offset + time.perf_counter() - self.t0
