"""Helpers for the component configs: a field with a help string, and value checks.

Each component owns a frozen dataclass beside its code; its fields are built with
:func:`setting` (the help string is what ``primacy config`` prints) and its
``__post_init__`` checks values with the helpers here, raising :class:`ConfigError`.
OmegaConf checks key names and types before ``__post_init__`` runs.
"""

from __future__ import annotations

import math
from dataclasses import field
from typing import Any

from primacy.errors import ConfigError

__all__ = ["at_least", "finite", "in_range", "need", "positive", "setting", "widths"]


_NONE = object()


def setting(default: Any, help: str, run_path: bool = False, before: Any = _NONE) -> Any:
    """A dataclass field with a default (lists copied per instance) and a one-line ``help``.

    ``run_path`` marks a path to what another run writes (a file of it, or its directory): a
    sweep checks such a setting only once the runs it depends on have finished. ``before`` is the
    value a run whose ``config.yaml`` was written before the setting existed keeps when it resumes
    (how it ran), where that differs from ``default``.
    """
    metadata = {"help": help, **({"run_path": True} if run_path else {}),
                **({"before": before} if before is not _NONE else {})}
    if isinstance(default, list | dict):
        return field(default_factory=lambda d=default: type(d)(d), metadata=metadata)
    return field(default=default, metadata=metadata)


def need(ok: bool, msg: str) -> None:
    """Raise :class:`ConfigError` with ``msg`` unless ``ok``."""
    if not ok:
        raise ConfigError(msg)


def finite(name: str, value: float) -> None:
    need(isinstance(value, int | float) and math.isfinite(value), f"{name} must be a finite number, got {value}")


def positive(name: str, value: float) -> None:
    """``value`` is a finite number > 0."""
    finite(name, value)
    need(value > 0, f"{name} must be positive, got {value}")


def at_least(name: str, value: float, low: float) -> None:
    finite(name, value)
    need(value >= low, f"{name} must be >= {low}, got {value}")


def in_range(name: str, value: float, low: float, high: float, open_low: bool = False) -> None:
    """``low <= value <= high`` (``low < value`` with ``open_low``)."""
    finite(name, value)
    ok = (value > low if open_low else value >= low) and value <= high
    need(ok, f"{name} must be in {'(' if open_low else '['}{low}, {high}], got {value}")


def widths(name: str, values: list[int]) -> None:
    """A non-empty list of positive layer widths."""
    need(len(values) >= 1 and min(values) > 0, f"{name} must be positive widths, got {list(values)}")
