"""The config of a model-only primacy-bias probe: a dynamics ensemble fed a recorded stream.

No agent acts: the env transitions of a recorded run (its ``replay.npz``, oldest first) arrive one
per step, as MBPO's D_env grows, and the ensemble trains on them with MBPO's training rule and
cadence (``model.*``, the same :class:`~primacy.mbpo.dynamics.DynamicsConfig`), with or without
the paper's world model reset (``reset.*``, the same :class:`~primacy.nn.reset.ResetSpec`). What it
measures along the stream is the model's error on the data it will see next, on the data it has,
and on a reserved near-optimal buffer (Sec. 4.2).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from primacy.errors import ConfigError
from primacy.fields import at_least, need, positive, setting
from primacy.mbpo.dynamics import DynamicsConfig
from primacy.metrics.config import PlasticityDiagConfig
from primacy.nn.reset_config import SpecResetConfig
from primacy.run.config import RunConfig, RunSettings

__all__ = ["ProbeConfig", "ProbeDiagConfig", "ProbeRefitConfig", "ProbeResetConfig", "ProbeResetTarget"]


class ProbeResetTarget(str, Enum):
    none = "none"
    model = "model"  # the paper's world model reset


@dataclass(frozen=True)
class ProbeResetConfig(SpecResetConfig):
    """Periodic world model resets of the probe (``reset.*``, as MBPO's ``reset.target=model``)."""

    target: ProbeResetTarget = setting(ProbeResetTarget.none, "what is reset: none | model")
    interval: int = setting(20_000, "stream transitions between resets (paper: every 2e4 env steps)")


@dataclass(frozen=True)
class ProbeDiagConfig(PlasticityDiagConfig):
    """What the probe measures after every model training (``diag.*``)."""

    every: int = setting(1000, "stream transitions between rows of metrics.csv (each shows the latest training)")
    window: int = setting(1000, "the newest data: the next diag.window transitions of the stream, never trained on")
    reserved_buffer: str = setting(
        "", "replay.npz (or a run dir holding one) of a near-optimal run of the same env: error on it too (Sec. 4.2)",
        run_path=True)
    reserved_last: int = setting(
        0, "draw the reserved transitions from that buffer's last N only (0: all): the near-optimal end of a run")

    def __post_init__(self) -> None:
        super().__post_init__()
        at_least("diag.reserved_last", self.reserved_last, 0)
        positive("diag.every", self.every)
        positive("diag.window", self.window)


@dataclass(frozen=True)
class ProbeRefitConfig:
    """The plasticity test (``refit.*``): at each fed step of ``at``, after that step's training and before its
    reset, a copy of the run's model (with its optimizer state) and a freshly initialised one train on the same
    D_env, with the same holdout split and minibatches, until early stopping; both are scored on the next window
    and the holdout. The run itself goes on untouched (its own generators are not drawn from)."""

    at: list[int] = setting([], "fed steps at which to run the test (each at or after warmup_steps); empty: none")
    patience: int = setting(20, "epochs without a 1% holdout gain before each model's training stops")
    max_updates: int = setting(20_000, "cap on the gradient steps of each model's training")

    def __post_init__(self) -> None:
        positive("refit.patience", self.patience)
        positive("refit.max_updates", self.max_updates)
        need(list(self.at) == sorted(set(self.at)), f"refit.at must be increasing fed steps, got {list(self.at)}")


@dataclass(frozen=True)
class ProbeConfig(RunSettings):
    """A dynamics ensemble trained on a recorded stream of env transitions, as MBPO trains it.

    ``total_steps`` counts stream transitions fed (the stream must hold ``diag.window`` more, the
    last window the model is scored on; with ``stride`` k, every k-th transition is fed and windows are
    counted in fed transitions, so the stream must hold ``k·(total_steps + diag.window)``);
    ``warmup_steps`` is where the first training happens, as at the end of MBPO's warm-up. Every seed
    sees the same stream; seeds differ in the model's initial weights, holdout splits, bootstraps and
    minibatches.
    """

    stream: str = setting("", "replay.npz (or a run dir holding one) of a recorded run of env: the stream, in "
                              "its order (record one with replay.save=true)", run_path=True)
    total_steps: int = setting(20_000, "stream transitions fed to the model")
    stride: int = setting(1, "feed every stride-th transition of the stream (a long stream's whole shift at a "
                             "fraction of the trainings; 1: every one)")
    warmup_steps: int = setting(5000, "transitions before the first model training (MBPO: the end of its warm-up)")
    model: DynamicsConfig = field(default_factory=DynamicsConfig)
    reset: ProbeResetConfig = field(default_factory=ProbeResetConfig)
    diag: ProbeDiagConfig = field(default_factory=ProbeDiagConfig)
    refit: ProbeRefitConfig = field(default_factory=ProbeRefitConfig)
    run: RunConfig = field(default_factory=RunConfig)

    def __post_init__(self) -> None:
        super().__post_init__()
        at_least("warmup_steps", self.warmup_steps, 1)
        at_least("stride", self.stride, 1)
        need(self.warmup_steps <= self.total_steps,
             f"warmup_steps={self.warmup_steps} is past total_steps={self.total_steps}: the model would never train")
        outside = [t for t in self.refit.at if not self.warmup_steps <= t <= self.total_steps]
        need(not outside, f"refit.at={outside} is outside the trained fed steps "
                          f"[warmup_steps={self.warmup_steps}, total_steps={self.total_steps}]")
        if self.reset.target is ProbeResetTarget.model:
            try:
                self.reset.check(num_layers=len(self.model.hidden), num_members=self.model.members)
            except ValueError as exc:
                raise ConfigError(f"reset: {exc}") from None
