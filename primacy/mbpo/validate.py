"""MBPO's env-dependent checks, made before anything is built."""

from __future__ import annotations

from primacy.agents.offpolicy import check_offpolicy
from primacy.autombpo.controller_file import read_controller
from primacy.data.replay_file import replay_meta
from primacy.envs import has_termination_fn
from primacy.fields import need
from primacy.mbpo.config import MBPOConfig, Termination
from primacy.mbpo.rollout import model_buffer_capacity

__all__ = ["check_mbpo"]


def check_mbpo(cfg: MBPOConfig) -> None:
    """A termination function exists (or ``termination=never``), the env fits SAC, the reserved
    buffer fits the env, D_env plus D_model fit the device's memory, and an AutoMBPO controller
    is readable and was trained on this env."""
    longest = max(cfg.rollout.max_length, cfg.autombpo.max_length if cfg.autombpo.enabled else 0)
    d_model = model_buffer_capacity(longest, cfg.rollout, cfg.rollout_interval)
    dims = check_offpolicy(cfg, {"D_model": d_model})
    need(cfg.termination is Termination.never or has_termination_fn(cfg.env),
         f"no termination function for {cfg.env}; pass termination=never if it never terminates")
    if cfg.diag.reserved_buffer:
        replay_meta(cfg.diag.reserved_buffer, env=cfg.env, dims=dims)
    if cfg.autombpo.enabled:
        trained_on = read_controller(cfg.autombpo.controller).env
        need(trained_on == cfg.env, f"autombpo.controller was trained on {trained_on}, not on {cfg.env} "
                                    "(its state scales and baseline are per task)")
