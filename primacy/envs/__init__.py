"""Environments: construction with MBPO conventions and batched termination functions."""

from primacy.envs.make import (
    MBPO_ENV_KWARGS,
    MBPO_TARGET_ENTROPY,
    box_env_facts,
    known_env,
    make_env,
    obs_act_dims,
    target_entropy,
    unknown_env_message,
)
from primacy.envs.termination import TerminationFn, has_termination_fn, termination_fn

__all__ = [
    "MBPO_ENV_KWARGS",
    "MBPO_TARGET_ENTROPY",
    "TerminationFn",
    "box_env_facts",
    "has_termination_fn",
    "known_env",
    "make_env",
    "obs_act_dims",
    "target_entropy",
    "termination_fn",
    "unknown_env_message",
]
