"""``module:name`` strings: a user's own env class or factory, or termination function."""

from __future__ import annotations

import importlib
import re
from typing import Any

__all__ = ["ENTRY_POINT", "import_named", "is_entry_point_spec"]

ENTRY_POINT = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_]\w*$")


def is_entry_point_spec(value: str) -> bool:
    """Whether ``value`` reads as ``module:name``."""
    return bool(ENTRY_POINT.match(value))


def import_named(spec: str, where: str, what: str) -> tuple[Any, str]:
    """``(the callable spec names, "")``, or ``(None, a one-line reason)`` prefixed with ``where``.

    ``what`` names the kind of thing expected in the reason, e.g. ``"class or factory"``. A module
    that fails while importing (a user's bug) is reported as such, not raised.
    """
    module_name, name = spec.split(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        return None, f"{where}: cannot import {module_name} ({exc})"
    except Exception as exc:  # noqa: BLE001 - the user's module failed while importing
        return None, f"{where}: importing {module_name} raised {type(exc).__name__}: {exc}"
    obj = getattr(module, name, None)
    if obj is None:
        return None, f"{where}: {module_name} has no {what} {name}"
    if not callable(obj):
        return None, f"{where}: {module_name}.{name} is a {type(obj).__name__}, not a {what}"
    return obj, ""
