"""The ``reset.*`` config every algorithm's reset config derives from: what is reset, and when.

:class:`ResetConfig` holds the target (an Enum of the algorithm's own, with ``none``) and the
interval, and builds the run's :class:`~primacy.run.schedule.ResetSchedule`.
:class:`SpecResetConfig` adds the :class:`~primacy.nn.reset.ResetSpec` fields that say how the
model is reset (Algorithm 1; Appendix C's variants; DreamerV2's EMA reset), and refuses them
unless ``reset.target=model``: MBPO's agent reset and SAC alone's are the fixed full reset of
Nikishin et al. (2022), so the knobs would do nothing there.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from enum import Enum

from primacy.errors import ConfigError
from primacy.fields import need, positive, setting
from primacy.nn.reset import ResetSpec
from primacy.run.schedule import ResetSchedule

__all__ = ["ResetConfig", "SpecResetConfig"]


@dataclass(frozen=True)
class ResetConfig:
    """Periodic resets (``reset.*``). A subclass redeclares ``target`` with its Enum (which has ``none``) and
    its default, and ``interval`` with its default and help."""

    target: Enum = setting(None, "what is reset (none: nothing)")
    interval: int = setting(0, "steps between resets")

    def __post_init__(self) -> None:
        targets = type(self.__dataclass_fields__["target"].default)
        if not issubclass(targets, Enum):
            raise TypeError(f"{type(self).__name__} must declare target with an Enum default (ResetConfig is a base)")
        try:
            object.__setattr__(self, "target", targets(self.target))
        except ValueError:
            raise ConfigError(f"reset.target must be one of {' | '.join(t.value for t in targets)}, "
                              f"got {self.target!r}") from None
        positive("reset.interval", self.interval)

    @property
    def every(self) -> int:
        """``interval`` when there is a target, else 0 (never)."""
        return 0 if self.target.value == "none" else self.interval

    def schedule(self, last: int, start: int = 1, factor: int = 1) -> ResetSchedule:
        """The run's reset schedule (see :class:`ResetSchedule` for ``last``, ``start`` and ``factor``)."""
        return ResetSchedule(self.every, last, factor=factor, start=start)


@dataclass(frozen=True)
class SpecResetConfig(ResetConfig, ResetSpec):
    """A :class:`ResetConfig` whose ``model`` target is reset as its :class:`ResetSpec` fields say.

    The spec fields (``layers``, ``members``, ``alpha``, ``optimizer``) must keep their defaults
    unless ``target=model``.
    """

    def __post_init__(self) -> None:
        try:
            ResetSpec.__post_init__(self)
        except ValueError as exc:
            raise ConfigError(f"reset: {exc}") from None
        ResetConfig.__post_init__(self)
        self.check_spec()
        if self.target.value != "model":
            defaults = {f.name: f.default for f in fields(self)}
            for f in fields(ResetSpec):
                need(getattr(self, f.name) == defaults[f.name],
                     f"reset.{f.name} applies to reset.target=model only (reset.target={self.target.value})")

    def check_spec(self) -> None:
        """An algorithm's own checks of the spec, before the target rule (none here)."""
