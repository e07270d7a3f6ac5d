"""The generic run shell: what every algorithm's run has, and the tail of every loop.

:class:`RunShell` owns the device and thread settings, the seeds and generators, the env
step counter, the stopwatch, the logger, the latest metric values and the checkpoint of
the parts an algorithm declares. An algorithm builds its parts with the shell's device and
generators, declares them (``shell.declare(agent=..., env_buffer=...)``), calls
:meth:`RunShell.start` (which restores them when resuming) and then, after each env step,
:meth:`RunShell.end_step`: evaluation, the metrics row, the checkpoint and the progress bar.

Non-finite values stop the run (:class:`~primacy.errors.DivergenceError`, exit status 3):
every recorded Python number at once, tensors and watched parameters at each evaluation
and before each checkpoint, so a NaN never overwrites the last good checkpoint.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import Any, Protocol

import torch

from primacy.errors import ConfigError, DivergenceError
from primacy.run.logger import RunLogger, Stopwatch
from primacy.run.metrics import Metric, MetricSet
from primacy.run.rundir import RunDir
from primacy.run.schedule import Periodic, aligned
from primacy.run.seeding import Seeds

__all__ = ["SHELL_METRICS", "RunShell", "Stateful", "end_steps", "group_shells", "resolve_device", "start_shells"]

SHELL_METRICS = (
    Metric("env_step", "env steps taken when the row was written (warm-up included)"),
    Metric("wall_s", "training wall-clock seconds so far (carried over a resume)"),
    Metric("reset_events", "what each reset since the previous row did, '; '-separated"),
)

Metrics = dict[str, Any]


class Stateful(Protocol):
    def state_dict(self) -> dict[str, Any]: ...

    def load_state_dict(self, state: dict[str, Any]) -> Any: ...


def resolve_device(name: str) -> torch.device:
    """``auto`` → CUDA when available, else CPU; ``cuda`` without a GPU is a :class:`ConfigError`."""
    name = getattr(name, "value", name)
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise ConfigError("device=cuda but no CUDA device is available")
    return torch.device(name)


def _as_number(v: Any) -> Any:
    return float(v) if isinstance(v, torch.Tensor) else v


class RunShell:
    """One run's shell (see the module docstring).

    Args:
        run_dir: the (locked) run directory.
        cfg: the algorithm's config; ``seed``, ``device``, ``total_steps`` and ``run.*`` are read.
        metrics: the algorithm's declared metrics (the shell adds :data:`SHELL_METRICS`).
        eval_every: env steps between evaluations (rows of ``metrics.csv``).
        checkpoint: the loaded checkpoint when resuming, else ``None``.
    """

    def __init__(self, run_dir: RunDir, cfg: Any, metrics: Iterable[Metric], eval_every: int,
                 checkpoint: dict[str, Any] | None = None):
        self.dir, self.cfg = run_dir, cfg
        self.device = resolve_device(cfg.device)
        if cfg.run.threads > 0:
            torch.set_num_threads(cfg.run.threads)
        torch.set_flush_denormal(True)  # REFERENCE §5: denormals slow the agent's updates ~12% once weights settle
        self.seeds = Seeds(cfg.seed, self.device)
        first, *rest = SHELL_METRICS
        self.metrics = MetricSet([first, *metrics, *rest])
        self.total_steps = cfg.total_steps
        self.eval_due: Periodic = aligned(eval_every)
        self.checkpoint_due: Periodic = aligned(cfg.run.checkpoint_every)
        self.step = 0
        self.latest: Metrics = {}
        self.pending_events: list[str] = []
        self.parts: dict[str, Stateful] = {}
        self.watched: dict[str, Callable[[], Iterable[torch.Tensor]]] = {}
        self.summary: Callable[[Metrics], str] = lambda row: ""
        self.after_save: list[Callable[[], None]] = []  # e.g. an artifact rewritten beside each checkpoint
        self.notes: list[str] = []  # printed when the run starts (e.g. the buffers' planned sizes)
        self.clock = Stopwatch()
        self.log: RunLogger | None = None
        self.progress = cfg.run.progress  # a run of several seeds shows one bar for all its shells
        self.keep_previous = False  # a run of several seeds keeps the previous checkpoint too (run/launch.py)
        self.summary_prefix = ""  # e.g. "seed 3 | " in a run of several seeds
        self.quiet = False  # no start-up notes (every seed's but the first's)
        self._checkpoint = checkpoint

    # ------------------------------------------------------------------ set-up
    def declare(self, **parts: Stateful) -> None:
        """Name the stateful parts the checkpoint holds (each has ``state_dict``/``load_state_dict``)."""
        clash = parts.keys() & self.parts.keys()
        if clash:
            raise ValueError(f"parts declared twice: {sorted(clash)}")
        self.parts.update(parts)

    def watch(self, name: str, tensors: Callable[[], Iterable[torch.Tensor]]) -> None:
        """Check ``tensors()`` (e.g. a module's parameters) for NaN/inf at each evaluation and checkpoint."""
        self.watched[name] = tensors

    def start(self) -> None:
        """Restore the declared parts when resuming, then open the logger."""
        if self._checkpoint is not None:
            self._restore(self._checkpoint)
            self._checkpoint = None
        self.log = RunLogger(self.dir.file(RunDir.METRICS), self.dir.file(RunDir.EVENTS),
                             self.dir.file(RunDir.TENSORBOARD) if self.cfg.run.tensorboard else None,
                             self.metrics, self.total_steps, self.step, progress=self.progress)
        for note in [] if self.quiet else self.notes:
            self.log.print(note)
        for name, part in self.parts.items():  # e.g. an env episode a resume had to restart
            if getattr(part, "resume_note", ""):
                self.log.event(self.step, what=part.resume_note, target=name, kind="resume")
                self.log.print(f"[step {self.step}] resume: {part.resume_note}")

    def _restore(self, s: dict[str, Any]) -> None:
        missing = self.parts.keys() - s["parts"].keys()
        if missing:
            raise ConfigError(f"cannot resume: the checkpoint has no {sorted(missing)} (another algorithm's?)")
        try:
            for name, part in self.parts.items():
                part.load_state_dict(s["parts"][name])
        except (AssertionError, KeyError, RuntimeError, ValueError, IndexError) as exc:
            msg = (str(exc).strip().splitlines() or [type(exc).__name__])[0][:200]
            raise ConfigError(f"cannot resume: the checkpoint does not fit this config ({name}: {msg})") from None
        self.seeds.load_state_dict(s["rng"])
        self.step = int(s["step"])
        self.latest, self.pending_events = dict(s["latest"]), list(s["pending_events"])
        self.clock = Stopwatch(float(s["wall_s"]))

    # ------------------------------------------------------------------ metrics
    def record(self, metrics: Metrics | None) -> None:
        """Keep the newest value of each metric for the next row; a non-finite number stops the run."""
        if not metrics:
            return
        self.metrics.check(metrics)
        for k, v in metrics.items():
            if isinstance(v, float) and not math.isfinite(v):
                raise DivergenceError(k, self.step, v)
        self.latest.update(metrics)

    def scalars(self, metrics: Metrics) -> None:
        """Send metrics to TensorBoard now (e.g. diagnostics at each model training) and keep them."""
        self.record(metrics)
        self.log.scalars(self.step, {k: _as_number(v) for k, v in metrics.items()})

    def event(self, what: str, **fields: Any) -> None:
        """A reset (or other discrete event): ``reset_events.jsonl``, the next row, and stderr."""
        self.pending_events.append(what)
        self.log.event(self.step, what=what, **fields)
        self.log.print(f"[step {self.step}] {fields.get('target', '')} reset #{fields.get('count', '')}: {what}")

    def say(self, line: str) -> None:
        """One line on the run's log (stderr and its log file), at this step."""
        assert self.log is not None, "the shell has not started"
        self.log.print(f"[step {self.step}] {line}")

    def check_finite(self) -> None:
        """Raise :class:`DivergenceError` if a recorded tensor or a watched parameter is NaN/inf."""
        for k, v in self.latest.items():
            if isinstance(v, torch.Tensor) and not bool(torch.isfinite(v).all()):
                raise DivergenceError(k, self.step, float(v) if v.numel() == 1 else None)
        for name, tensors in self.watched.items():
            flags = [torch.isfinite(t).all() for t in tensors()]
            if flags and not bool(torch.stack(flags).all()):
                raise DivergenceError(f"parameters of {name}", self.step)

    # ------------------------------------------------------------------ the loop tail
    def end_step(self, metrics: Metrics | None, evaluate: Callable[[], Metrics],
                 evaluated: list[Metrics] | None = None) -> None:
        """After env step ``self.step`` of a run of one shell: record ``metrics``; when due, evaluate (or take
        ``evaluated``, from :func:`evaluate_first`) and write a row, then checkpoint; move the progress bar."""
        end_steps([self], [metrics], lambda s: evaluate(), evaluated)

    def write_row(self) -> None:
        self.check_finite()
        row = {k: _as_number(v) for k, v in self.latest.items()}
        row.update(env_step=self.step, wall_s=self.clock(), reset_events="; ".join(self.pending_events))
        self.pending_events = []
        self.log.row(row)
        sps = self.step / max(self.clock(), 1e-9)
        self.log.print(f"step {self.step:>8d} | {self.summary_prefix}{self.summary(row)} | {sps:.1f} steps/s")

    def state_dict(self) -> dict[str, Any]:
        return {
            "step": self.step,
            "wall_s": self.clock(),
            "rng": self.seeds.state_dict(),
            "latest": {k: _as_number(v) for k, v in self.latest.items()},
            "pending_events": list(self.pending_events),
            "parts": {name: part.state_dict() for name, part in self.parts.items()},
        }

    def save(self) -> None:
        """Checkpoint every declared part atomically, after checking that nothing diverged."""
        self.check_finite()
        self.write_checkpoint()

    def write_checkpoint(self) -> None:
        """Checkpoint every declared part atomically (:meth:`check_finite` has passed), then the hooks."""
        self.dir.save_checkpoint(self.state_dict(), keep_previous=self.keep_previous)
        for hook in self.after_save:
            hook()

    def close(self) -> None:
        if self.log is not None:
            self.log.close()


def evaluate_first(shells: list[RunShell], evaluate: Callable[[int], Metrics]) -> list[Metrics] | None:
    """Every seed's evaluation of this step now, when a row is due at it (else ``None``), for a loop that
    evaluates before a change it makes later in the step (a reset); :func:`end_steps` then records these."""
    first = shells[0]
    return [evaluate(s) for s in range(len(shells))] if first.eval_due(first.step) else None


def end_steps(shells: list[RunShell], metrics: list[Metrics | None], evaluate: Callable[[int], Metrics],
              evaluated: list[Metrics] | None = None) -> None:
    """The loop tail of a run's shells, one per seed, which step together.

    Each shell records its seed's metrics; when a row is due every seed evaluates
    (``evaluate(s)``, or takes ``evaluated[s]``, made earlier in the step by :func:`evaluate_first`) and
    writes it; when a checkpoint is due (or the run ends) every shell is checked for NaN/inf before any of
    them saves; then the progress bars move.
    """
    first = shells[0]
    row = first.eval_due(first.step)
    save = first.checkpoint_due(first.step) or first.step == first.total_steps
    for shell, m in zip(shells, metrics, strict=True):
        shell.record(m)
    if row:
        for s, shell in enumerate(shells):
            if evaluated is None:
                shell.record(evaluate(s))
            else:  # made before the step's last change: what the step itself reported wins (a reset's count)
                shell.record({k: v for k, v in evaluated[s].items() if k not in (metrics[s] or {})})
            shell.write_row()
    if save:
        for shell in shells:  # every member checked before any saves
            shell.check_finite()
        for shell in shells:
            shell.write_checkpoint()
    for shell in shells:
        shell.log.advance(1)


def group_shells(run_dirs: list[RunDir], cfgs: list[Any], metrics: Iterable[Metric], eval_every: int,
                 checkpoints: list[dict[str, Any]] | None = None) -> list[RunShell]:
    """One shell per seed of a run (a single run: one), each on its own run directory and checkpoint.

    With several seeds each keeps its previous checkpoint too (``run/launch.py``: a group resumes from
    the latest env step all its members have), its rows name its seed, and only the first shows a
    progress bar and the run's notes."""
    metrics = list(metrics)
    shells = [RunShell(d, c, metrics, eval_every, k)
              for d, c, k in zip(run_dirs, cfgs, checkpoints or [None] * len(cfgs), strict=True)]
    if len(shells) > 1:
        for i, (shell, cfg) in enumerate(zip(shells, cfgs, strict=True)):
            shell.keep_previous = True
            shell.summary_prefix = f"seed {cfg.seed} | "
            if i:
                shell.progress, shell.quiet = False, True
        shells[0].notes.append(f"seed axis: seeds {[c.seed for c in cfgs]} in one process")
    return shells


def start_shells(shells: list[RunShell]) -> None:
    """Start (on resume: restore) every seed's shell; they share the first one's wall clock."""
    for shell in shells:
        shell.start()
        shell.clock = shells[0].clock
