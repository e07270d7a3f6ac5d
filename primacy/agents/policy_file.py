"""``policy.pt``: a SAC actor saved with what is needed to rebuild it.

Written beside every checkpoint and at the end of a run; ``init.policy`` fills a new run's
first env steps with its actions (the paper's Fig. 4 left: a buffer pre-initialised by a
saved policy). Read with ``torch.load(weights_only=True)``: a crafted file cannot run code.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import torch

from primacy.agents.sac import squashed_gaussian
from primacy.data.replay_file import check_fits, resolve
from primacy.errors import ArtifactError
from primacy.nn.ensemble import EnsembleMLP
from primacy.run.checkpoint import atomic_write

__all__ = ["POLICY_FILE", "SavedPolicy", "load_policy", "policy_meta", "save_policy"]

POLICY_FILE = "policy.pt"
POLICY_FORMAT = "primacy-policy-1"


def save_policy(path: str | Path, actor: torch.nn.Module | dict[str, torch.Tensor], *, env: str, obs_dim: int,
                act_dim: int, hidden: list[int], act: str, env_step: int, precision: str = "fp32") -> None:
    """Write the actor (a one-member actor, or its state dict), its shape and its matmul precision (``fp32``
    or ``bf16``, the agent's as it acted) to ``path`` atomically (a ``torch.save`` dict)."""
    precision = str(getattr(precision, "value", precision))
    if precision not in ("fp32", "bf16"):
        raise ValueError(f"a saved policy's precision is fp32 or bf16 (resolve auto first), not {precision!r}")
    state = {"format": POLICY_FORMAT, "env": env, "obs_dim": obs_dim, "act_dim": act_dim,
             "hidden": list(hidden), "act": str(getattr(act, "value", act)), "env_step": env_step,
             "precision": precision, "actor": {k: v.detach().cpu().clone() for k, v in
                                               (actor if isinstance(actor, dict) else actor.state_dict()).items()}}
    buf = io.BytesIO()
    torch.save(state, buf)
    atomic_write(Path(path), lambda f: f.write(buf.getvalue()))


def _load_policy_file(path: str | Path) -> tuple[Path, dict[str, Any]]:
    p = resolve(path, POLICY_FILE, "every checkpoint of a run writes one")
    try:
        state = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - any unreadable file gets the same one-line error
        raise ArtifactError(f"{p} is not a primacy policy ({type(exc).__name__})") from None
    if not isinstance(state, dict) or state.get("format") != POLICY_FORMAT:
        raise ArtifactError(f"{p} is not a primacy policy")
    return p, state


def policy_meta(path: str | Path, env: str | None = None, dims: tuple[int, int] | None = None) -> dict[str, Any]:
    """What a saved policy is for (env, sizes, env step), checked against ``env`` and ``dims``."""
    p, state = _load_policy_file(path)
    meta = {k: v for k, v in state.items() if k != "actor"}
    check_fits(meta, "policy", p, env, dims)
    return {**meta, "path": str(p)}


class SavedPolicy:
    """A policy loaded from ``policy.pt``: ``act(obs)`` gives actions in ``[-1, 1]``, its matmuls in
    the precision the agent acted in (files without one: fp32, as they were written)."""

    def __init__(self, state: dict[str, Any], device: str | torch.device = "cpu"):
        self.meta = {k: v for k, v in state.items() if k != "actor"}
        self.device = torch.device(device)
        self.actor = EnsembleMLP(1, state["obs_dim"], state["hidden"], 2 * state["act_dim"], state["act"],
                                 init="uniform").to(self.device)
        self.actor.load_state_dict(state["actor"])
        self.actor.requires_grad_(False)

    @torch.no_grad()
    def act(self, obs: torch.Tensor, deterministic: bool = False) -> torch.Tensor:
        """Actions for ``obs`` ``[B, o]`` (→ ``[B, a]``) or ``[o]`` (→ ``[a]``); samples use the global RNG."""
        obs = obs.to(self.device, torch.float32)
        single = obs.dim() == 1
        out = self.actor.mixed(obs.unsqueeze(0) if single else obs, self.meta.get("precision", "fp32"))
        action, _ = squashed_gaussian(out, deterministic)
        action = action.squeeze(0)  # the actor's one member
        return action.squeeze(0) if single else action


def load_policy(path: str | Path, env: str | None = None, dims: tuple[int, int] | None = None,
                device: str | torch.device = "cpu") -> SavedPolicy:
    """Load ``policy.pt`` (or the one in a run dir), checked against ``env`` and ``dims``."""
    p, state = _load_policy_file(path)
    check_fits(state, "policy", p, env, dims)
    return SavedPolicy(state, device)
