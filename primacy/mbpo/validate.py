"""MBPO's env-dependent checks, made before anything is built."""

from __future__ import annotations

from primacy.agents.offpolicy import check_offpolicy
from primacy.data.replay_file import replay_meta
from primacy.envs import has_termination_fn
from primacy.fields import need
from primacy.mbpo.config import MBPOConfig, Termination
from primacy.mbpo.rollout import model_buffer_capacity

__all__ = ["check_mbpo"]


def check_mbpo(cfg: MBPOConfig, longest_rollout: int = 0) -> None:
    """A termination function exists (or ``termination=never``), the env fits SAC, the reserved
    buffer fits the env, and D_env plus D_model fit the device's memory (D_model sized for rollouts
    of ``rollout.max_length``, or ``longest_rollout`` where a schedule hook may set a longer one)."""
    longest = max(cfg.rollout.max_length, longest_rollout)
    d_model = model_buffer_capacity(longest, cfg.rollout, cfg.rollout_interval)
    dims = check_offpolicy(cfg, {"D_model": d_model})
    need(cfg.termination is Termination.never or has_termination_fn(cfg.env),
         f"no termination function for {cfg.env}; pass termination=never if it never terminates")
    if cfg.diag.reserved_buffer:
        replay_meta(cfg.diag.reserved_buffer, env=cfg.env, dims=dims)
