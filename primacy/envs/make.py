"""Environment construction with the MBPO observation conventions, and per-env SAC settings.

MBPO (Janner et al., 2019) trains on 27-D Ant and 45-D Humanoid observations: positions and velocities only, without
the contact-force and centre-of-mass terms. On gymnasium's v5 envs these are constructor flags, set here by
:func:`make_env`; every other registered id is built with gymnasium's defaults.
"""

from __future__ import annotations

import difflib
import warnings
from functools import cache
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from primacy.envs.entry_point import import_named, is_entry_point_spec

__all__ = ["box_env_facts", "is_entry_point", "known_env", "make_env", "obs_act_dims", "target_entropy"]


# Constructor arguments giving the MBPO observations (gymnasium ant_v5.py / humanoid_v5.py flags).
MBPO_ENV_KWARGS: dict[str, dict[str, Any]] = {
    "Ant-v5": {"include_cfrc_ext_in_observation": False},
    "Humanoid-v5": {
        "include_cinert_in_observation": False,
        "include_cvel_in_observation": False,
        "include_qfrc_actuator_in_observation": False,
        "include_cfrc_ext_in_observation": False,
    },
}

# SAC entropy targets of the official MBPO configs, by env family (any version).
MBPO_TARGET_ENTROPY: dict[str, float] = {
    "Hopper": -1.0,
    "Walker2d": -3.0,
    "HalfCheetah": -3.0,
    "Ant": -4.0,
    "Humanoid": -2.0,
}


class _SeedFirstReset(gymnasium.Wrapper):
    """Makes the first ``reset()`` that passes no seed behave as ``reset(seed=seed)``."""

    def __init__(self, env: gymnasium.Env, seed: int):
        super().__init__(env)
        self._pending_seed: int | None = seed

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        if seed is None:
            seed = self._pending_seed
        self._pending_seed = None
        return self.env.reset(seed=seed, options=options)


def is_entry_point(env_id: str) -> bool:
    """Whether ``env_id`` reads as ``module:ClassOrFactory`` (a user's own env) rather than a registered id."""
    return env_id not in gymnasium.registry and is_entry_point_spec(env_id)


def _entry_problem(env_id: str) -> str:
    """Why ``module:ClassOrFactory`` cannot build an env ("" when it can be imported and called)."""
    return import_named(env_id, f"env={env_id}", "class or factory")[1]


def known_env(env_id: str) -> bool:
    """Whether ``env_id`` is registered in gymnasium, or is an importable ``module:ClassOrFactory``
    (nothing is constructed)."""
    if env_id in gymnasium.registry:
        return True
    return is_entry_point(env_id) and not _entry_problem(env_id)


def unknown_env_message(env_id: str) -> str:
    """One line saying why ``env_id`` names no env: not registered (with the closest registered ids), or a
    ``module:ClassOrFactory`` that cannot be imported."""
    if is_entry_point(env_id):
        return _entry_problem(env_id) or f"env={env_id}: not a gymnasium env"
    close = difflib.get_close_matches(env_id, list(gymnasium.registry), n=3)
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    return f"unknown environment id {env_id!r} (not registered in gymnasium){hint}"


def make_env(
    env_id: str, seed: int | None = None, max_episode_steps: int | None = None, **kwargs: Any
) -> gymnasium.Env:
    """Build ``env_id`` with the MBPO observation conventions.

    Args:
        env_id: a registered gymnasium id (``Ant-v5`` gets 27-D and ``Humanoid-v5`` 45-D observations,
            :data:`MBPO_ENV_KWARGS`; other ids use gymnasium's defaults), or ``module:ClassOrFactory``, a
            user's own ``gymnasium.Env`` built by calling it with ``kwargs``.
        seed: if given, the first ``reset()`` without a seed is ``reset(seed=seed)``, and the action and
            observation spaces are seeded with it, so one seed reproduces resets, dynamics noise and
            ``action_space.sample()``.
        max_episode_steps: overrides the registered time limit when given.
        **kwargs: further constructor arguments; they override :data:`MBPO_ENV_KWARGS`.

    Returns:
        The environment, wrapped as ``gymnasium.make`` wraps it.

    Raises:
        ValueError: if ``env_id`` is not registered.
    """
    if not known_env(env_id):
        raise ValueError(unknown_env_message(env_id))
    if is_entry_point(env_id):
        factory, problem = import_named(env_id, f"env={env_id}", "class or factory")
        if factory is None:
            raise ValueError(problem)
        env = factory(**kwargs)
        if not isinstance(env, gymnasium.Env):
            raise ValueError(f"env={env_id} built a {type(env).__name__}, not a gymnasium.Env")
        if max_episode_steps is not None:
            env = gymnasium.wrappers.TimeLimit(env, max_episode_steps)
    else:
        env_kwargs = {**MBPO_ENV_KWARGS.get(env_id, {}), **kwargs}
        env = gymnasium.make(env_id, max_episode_steps=max_episode_steps, **env_kwargs)
    if seed is not None:
        env.action_space.seed(seed)
        env.observation_space.seed(seed)
        env = _SeedFirstReset(env, seed)
    return env


def target_entropy(env_id: str, act_dim: int) -> float:
    """SAC target entropy: the official MBPO per-env value, otherwise ``-act_dim``.

    Official MBPO: Hopper −1, Walker2d −3, HalfCheetah −3, Ant −4, Humanoid −2 (matched on the id's family, so
    ``"Hopper-v5"`` and ``"Hopper-v4"`` agree; ``"HumanoidStandup-v5"`` is not Humanoid).
    """
    family = env_id.split("/")[-1].rsplit("-v", 1)[0]
    return MBPO_TARGET_ENTROPY.get(family, -float(act_dim))


def _built(env_id: str) -> tuple[gymnasium.Env | None, str]:
    """``make_env(env_id)``, or ``None`` and one line saying what building it raised."""
    try:
        with warnings.catch_warnings():  # e.g. gymnasium's "out of date" warning: the checks print one line at most
            warnings.simplefilter("ignore")
            return make_env(env_id), ""
    except Exception as exc:  # a user's factory may raise anything: one line, not its traceback
        text = " ".join(str(exc).split()) or "(no message)"
        return None, f"env={env_id}: building it raised {type(exc).__name__}: {text}"


def _first_step_problem(env: gymnasium.Env, env_id: str) -> str:
    """One line if ``reset()`` or one ``step()`` with a sampled action returns an observation of another shape
    than the observation space's, or a non-finite one ("" when both fit)."""
    space = env.observation_space
    for call in ("reset", "step"):
        try:
            obs = env.reset()[0] if call == "reset" else env.step(env.action_space.sample())[0]
        except Exception as exc:
            return f"env={env_id}: {call}() raised {type(exc).__name__}: {' '.join(str(exc).split())}"
        shape = np.shape(obs)
        if shape != space.shape:
            return (f"{env_id}: {call}() returned an observation of shape {shape}, but its observation_space "
                    f"is {space.shape}")
        if not np.isfinite(obs).all():
            return f"{env_id}: {call}() returned a non-finite observation (NaN or inf)"
    return ""


@cache
def box_env_facts(env_id: str) -> tuple[int, int, str]:
    """``(obs_dim, act_dim, problem)`` of ``make_env(env_id)``; ``problem`` is ``""`` when the env builds,
    has flat Box observations and Box actions and its first ``reset()`` and ``step()`` return finite
    observations of the observation space's shape, else a one-line reason (cached). An env that cannot be
    snapshotted is accepted: a resume restarts its interrupted episode (``envs/snapshot.py``)."""
    env, problem = _built(env_id)
    if env is None:
        return 0, 0, problem
    try:
        obs_space = env.observation_space
        if not isinstance(obs_space, spaces.Box) or len(obs_space.shape) != 1:
            what = type(obs_space).__name__ + (f" {obs_space.shape}" if isinstance(obs_space, spaces.Box) else "")
            problem = (f"{env_id} has {what} observations; SAC and MBPO need a flat Box (wrap your env in "
                       "gymnasium.wrappers.FlattenObservation)")
        elif not isinstance(env.action_space, spaces.Box):
            problem = (f"{env_id} has {type(env.action_space).__name__} actions; "
                       "SAC and MBPO need continuous (Box) actions")
        else:
            problem = _first_step_problem(env, env_id)
        return spaces.flatdim(env.observation_space), spaces.flatdim(env.action_space), problem
    finally:
        env.close()


def obs_act_dims(env_id: str) -> tuple[int, int]:
    """Flat observation and action sizes of ``make_env(env_id)`` (builds the env once; cached).

    A ``Discrete(n)`` action space counts as ``n`` (its one-hot size, ``gymnasium.spaces.flatdim``).
    """
    obs_dim, act_dim, _ = box_env_facts(env_id)
    return obs_dim, act_dim
