"""Atomic writes and safe checkpoint files.

Writes go to a temporary file in the same folder, are fsynced, then renamed over the
target: a crash at any moment leaves the previous file or the new one, never a partial
one (``os.replace`` is atomic on POSIX within one filesystem).

Checkpoints are read with ``torch.load(weights_only=True)``, which unpickles only tensors
and plain Python containers, so a crafted file cannot run code. NumPy arrays (env
simulator state, NumPy's RNG state) are stored as byte tensors with their dtype and shape
and decoded on load: no NumPy type needs to be allow-listed.
"""

from __future__ import annotations

import errno
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import numpy as np
import torch

from primacy.errors import RunError

__all__ = ["CheckpointError", "atomic_write", "atomic_write_text", "load_safe", "save_safe"]

_NDARRAY = "__ndarray__"


class CheckpointError(ValueError):
    """A checkpoint (or other torch file) that is missing, truncated, corrupt or unsafe."""


def atomic_write(path: str | Path, write: Callable[[IO[bytes]], Any]) -> None:
    """Call ``write(f)`` on a temporary binary file next to ``path``, fsync, rename it to ``path``.

    Raises:
        RunError: the disk is full or not writable (the previous file, if any, is intact).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        why = "the disk is full" if exc.errno in (errno.ENOSPC, errno.EDQUOT) else exc.strerror or str(exc)
        raise RunError(f"cannot write {path}: {why}; the previous version is kept") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write a text file atomically."""
    atomic_write(Path(path), lambda f: f.write(text.encode()))


def _encode(x: Any) -> Any:
    """Replace NumPy arrays and scalars by tensors and plain Python values, recursively."""
    if isinstance(x, np.ndarray):
        raw = torch.from_numpy(np.frombuffer(np.ascontiguousarray(x).tobytes(), dtype=np.uint8).copy())
        return {_NDARRAY: raw, "dtype": x.dtype.str, "shape": list(x.shape)}
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, dict):
        return {k: _encode(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return type(x)(_encode(v) for v in x)
    return x


def _decode(x: Any) -> Any:
    if isinstance(x, dict):
        if _NDARRAY in x:
            return np.frombuffer(x[_NDARRAY].numpy().tobytes(), dtype=np.dtype(x["dtype"])).reshape(x["shape"]).copy()
        return {k: _decode(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return type(x)(_decode(v) for v in x)
    return x


def save_safe(path: str | Path, state: dict[str, Any]) -> None:
    """``torch.save`` ``state`` (tensors, NumPy arrays, plain containers) to ``path`` atomically.

    Written straight into the temporary file, not staged in memory: a checkpoint holding a
    multi-GB model buffer then costs no second copy of it."""
    encoded = _encode(state)
    atomic_write(Path(path), lambda f: torch.save(encoded, f))


def load_safe(path: str | Path, map_location: str | torch.device = "cpu") -> dict[str, Any]:
    """Load a file written by :func:`save_safe` without unpickling anything but data.

    Raises:
        CheckpointError: the path is missing, a directory, empty, truncated, not a torch file,
            or asks to unpickle anything but tensors and plain containers (a code payload).
    """
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"{path} is {'a directory' if path.is_dir() else 'missing'}, not a checkpoint file")
    if path.stat().st_size == 0:
        raise CheckpointError(f"{path} is empty")
    try:
        state = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as exc:  # noqa: BLE001 - truncated zip, garbage, pickle payload: one line each
        text = str(exc)
        unsafe = next((ln.strip() for ln in text.splitlines() if "GLOBAL" in ln or "Unsupported global" in ln), "")
        if unsafe:
            raise CheckpointError(f"{path} is unsafe and was not loaded: it asks to run code ({unsafe})") from None
        raise CheckpointError(f"{path} is unreadable (truncated, or not a torch file)") from None
    if not isinstance(state, dict):
        raise CheckpointError(f"{path} does not hold a dict")
    return _decode(state)
