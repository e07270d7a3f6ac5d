"""``replay.npz``: the env buffer a run leaves for others (``replay.save=true``).

D_env at the end of the run, oldest transition first, as float32 arrays ``obs``, ``act``,
``rew``, ``next_obs``, ``done`` plus a JSON ``meta`` (env id, sizes, env step). NumPy
reads it without primacy. This is the paper's "reserved SAC replay buffer" (Sec. 4.2: a
1M-step SAC run) that ``diag.reserved_buffer`` measures model error on. A path may name
the file or the run directory holding it; a missing, foreign or unfitting file is an
:class:`~primacy.errors.ArtifactError` whose message fits on one line.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from primacy.data.replay import FIELDS, ReplayBuffer
from primacy.errors import ArtifactError
from primacy.fields import setting
from primacy.run.checkpoint import atomic_write

__all__ = ["REPLAY_FILE", "ReplayConfig", "check_fits", "fixed_subset", "load_replay", "replay_meta", "resolve",
           "save_replay"]

REPLAY_FILE = "replay.npz"
REPLAY_FORMAT = "primacy-replay-1"


@dataclass(frozen=True)
class ReplayConfig:
    """The env replay buffer D_env (``replay.*``)."""

    save: bool = setting(False, "write the final D_env to RUN_DIR/replay.npz (float32; a reserved buffer for others)")


def resolve(path: str | Path, filename: str, hint: str) -> Path:
    """``path`` itself, or ``path/filename`` when ``path`` is a directory; ``ArtifactError`` when missing."""
    p = Path(path)
    if p.is_dir():
        p = p / filename
    if not p.is_file():
        raise ArtifactError(f"{path}: no {filename} there ({hint})")
    return p


def check_fits(meta: dict[str, Any], what: str, path: Path, env: str | None, dims: tuple[int, int] | None) -> None:
    """``ArtifactError`` unless the artifact is for ``env`` with ``dims`` (obs, act) sizes."""
    if env is not None and meta["env"] != env:
        raise ArtifactError(f"{what} {path} is from {meta['env']}, but this run is {env}")
    if dims is not None and (meta["obs_dim"], meta["act_dim"]) != tuple(dims):
        raise ArtifactError(
            f"{what} {path} has obs/act sizes {meta['obs_dim']}/{meta['act_dim']}, "
            f"but {env or 'this run'} has {dims[0]}/{dims[1]}"
        )


def save_replay(path: str | Path, buffer: ReplayBuffer, env: str, env_step: int) -> Path:
    """Write ``buffer``'s transitions (oldest first) to ``path`` atomically; returns the path."""
    data = {k: v.detach().cpu().numpy().astype(np.float32) for k, v in buffer.recent(len(buffer)).items()}
    obs_dim, act_dim = data["obs"].shape[1], data["act"].shape[1]
    meta = {"format": REPLAY_FORMAT, "env": env, "obs_dim": obs_dim, "act_dim": act_dim,
            "size": len(buffer), "env_step": env_step}
    path = Path(path)
    atomic_write(path, lambda f: np.savez(f, meta=np.array(json.dumps(meta)), **data))
    return path


def replay_meta(path: str | Path, env: str | None = None, dims: tuple[int, int] | None = None) -> dict[str, Any]:
    """The ``meta`` of a saved buffer (reads no arrays), checked against ``env`` and ``dims``."""
    p = resolve(path, REPLAY_FILE, "a run writes one with replay.save=true")
    try:
        with np.load(p, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            missing = [k for k in FIELDS if k not in z.files]
    except Exception as exc:  # noqa: BLE001 - a corrupt zip, a pickle, a foreign npz: one line each
        raise ArtifactError(f"{p} is not a primacy replay buffer ({type(exc).__name__}: {exc})") from None
    if meta.get("format") != REPLAY_FORMAT or missing:
        raise ArtifactError(f"{p} is not a primacy replay buffer (format {meta.get('format')!r})")
    check_fits(meta, "replay buffer", p, env, dims)
    return {**meta, "path": str(p)}


def load_replay(
    path: str | Path, env: str | None = None, dims: tuple[int, int] | None = None, device: str | torch.device = "cpu"
) -> tuple[dict[str, torch.Tensor], dict[str, Any]]:
    """The transitions of a saved buffer as float32 tensors on ``device``, and its meta."""
    meta = replay_meta(path, env, dims)
    with np.load(meta["path"], allow_pickle=False) as z:
        data = {k: torch.as_tensor(z[k], device=device) for k in FIELDS}
    return data, meta


def fixed_subset(path: str | Path, env: str, dims: tuple[int, int], seed: int, n: int,
                 device: str | torch.device = "cpu", last: int = 0) -> dict[str, torch.Tensor]:
    """``n`` transitions of a saved buffer (all when it holds fewer), drawn once from the run's ``seed`` with a
    generator of their own, so every measurement of a run is on the same states (a reserved buffer, Sec. 4.2).
    ``last`` > 0 draws them from the buffer's newest ``last`` transitions only (a run's near-optimal end)."""
    data, meta = load_replay(path, env, dims)
    start = meta["size"] - last if 0 < last < meta["size"] else 0
    gen = torch.Generator().manual_seed(seed + 7919)
    idx = start + torch.randperm(meta["size"] - start, generator=gen)[:min(n, meta["size"] - start)]
    return {k: v[idx].to(device) for k, v in data.items()}
