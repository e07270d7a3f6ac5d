"""Memory estimates checked before anything is allocated."""

from __future__ import annotations

import os

import torch

from primacy.errors import ConfigError

__all__ = ["check_memory", "device_memory", "human"]


def human(n: float) -> str:
    for unit in ("B", "KB", "MB", "GB", "TB", "PB"):
        if n < 1024 or unit == "PB":
            return f"{n:.1f} {unit}"
        n /= 1024
    return f"{n:.1f} PB"


def device_memory(device: torch.device) -> int:
    """Bytes of memory on ``device``: the GPU's total, or this machine's physical memory."""
    if device.type == "cuda":
        return torch.cuda.get_device_properties(device).total_memory
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def check_memory(parts: dict[str, int], device: torch.device, hint: str) -> None:
    """Refuse (``ConfigError``) when the buffers in ``parts`` (name → bytes) exceed ``device``'s memory."""
    need, have = sum(parts.values()), device_memory(device)
    if need > have:
        detail = ", ".join(f"{k} {human(v)}" for k, v in parts.items())
        raise ConfigError(f"the buffers need {human(need)} ({detail}) but {device.type} has {human(have)}; {hint}")
