"""What a run ran on, kept in its ``meta.json``: two machines whose kernels round differently give
different runs from one seed, and this is what tells them apart afterwards."""

from __future__ import annotations

import os
import platform
from pathlib import Path
from typing import Any


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo`` on Linux; ``platform.processor()`` elsewhere)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def cpu_id() -> str:
    """``family F model M stepping S, flags HASH`` from ``/proc/cpuinfo`` (empty elsewhere): CPUs sold
    under one model name ("AMD EPYC" in a VM) still differ here."""
    import hashlib

    try:
        fields: dict[str, str] = {}
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            key = key.strip()
            if key in ("cpu family", "model", "stepping", "flags") and key not in fields:
                fields[key] = value.strip()
            if not line.strip() and fields:
                break
    except OSError:
        return ""
    flags = hashlib.sha256(" ".join(sorted(fields.get("flags", "").split())).encode()).hexdigest()[:12]
    return (f"family {fields.get('cpu family', '?')} model {fields.get('model', '?')} "
            f"stepping {fields.get('stepping', '?')}, flags {flags}")


def machine() -> dict[str, Any]:
    """The CPU model and id, its core count, the vector extension torch's kernels use on it, and the
    versions."""
    import torch

    info: dict[str, Any] = {"cpu": cpu_model(), "cpu_id": cpu_id(), "cores": os.cpu_count(),
                            "torch": torch.__version__, "python": platform.python_version()}
    try:
        info["cpu_capability"] = torch.backends.cpu.get_cpu_capability()
    except AttributeError:  # an older torch
        pass
    if torch.cuda.is_available():
        info["gpu"] = torch.cuda.get_device_name(0)
    return info
