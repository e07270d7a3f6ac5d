"""MBPO's env-dependent checks, made before anything is built."""

from __future__ import annotations

from primacy.agents.offpolicy import check_offpolicy
from primacy.data.replay_file import replay_meta
from primacy.envs import has_termination_fn
from primacy.envs.user_termination import check_termination, load_termination
from primacy.fields import need
from primacy.mbpo.config import TERMINATION_AUTO, TERMINATION_LEARNED, TERMINATION_NEVER, MBPOConfig
from primacy.mbpo.rollout import model_buffer_capacity

__all__ = ["check_mbpo"]


def check_mbpo(cfg: MBPOConfig, longest_rollout: int = 0) -> None:
    """A termination function exists (or ``termination=never``; a ``module:function`` of the user's agrees
    with the env on real transitions), the env fits SAC, the reserved
    buffer fits the env, and D_env plus D_model fit the device's memory (D_model sized for rollouts
    of ``rollout.max_length``, or ``longest_rollout`` where a schedule hook may set a longer one)."""
    longest = max(cfg.rollout.max_length, longest_rollout)
    d_model = model_buffer_capacity(longest, cfg.rollout, cfg.rollout_interval)
    dims = check_offpolicy(cfg, {"D_model": d_model})
    if cfg.termination == TERMINATION_AUTO:
        need(has_termination_fn(cfg.env), f"no termination function for {cfg.env}; pass termination=never if it "
                                          "never terminates, termination=learned to learn it, or "
                                          "termination=module:function for your own")
    elif cfg.termination not in (TERMINATION_NEVER, TERMINATION_LEARNED):
        check_termination(load_termination(cfg.termination), cfg.termination, cfg.env, cfg.seed)
    if cfg.diag.reserved_buffer:
        reserved = replay_meta(cfg.diag.reserved_buffer, env=cfg.env, dims=dims)
        need(cfg.diag.reserved_last <= reserved["size"], f"diag.reserved_last={cfg.diag.reserved_last:,} is more "
             f"than the {reserved['size']:,} transitions of {reserved['path']}")
