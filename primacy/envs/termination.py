"""Batched termination functions for model-based rollouts on the gymnasium MuJoCo v5 tasks.

A termination function maps ``(obs [N, obs_dim], act [N, act_dim], next_obs [N, obs_dim])`` to a bool tensor
``[N]`` equal to the real env's ``terminated`` flag for the transition into ``next_obs``. The rules are the v5
health checks of gymnasium 1.x (``gymnasium/envs/mujoco/*_v5.py``) with default constructor arguments, read on the
observations built by :func:`primacy.envs.make_env` (Ant 27-D, Humanoid 45-D, the others gymnasium's defaults).
As in the official MBPO static fns, only ``next_obs`` is read; any leading batch shape works
(``[..., obs_dim]`` → ``[...]``).

Exactness (checked in ``tests/envs/test_termination.py`` against real rollouts, perturbed states and values at
the bounds), and the cases where an observation cannot carry what the env checks:

* Hopper-v5: healthy iff ``0.7 < z < inf``, ``-0.2 < angle < 0.2`` and every entry of ``state_vector()[2:]``
  (``qpos[2:]`` and the *unclipped* ``qvel``) lies in ``(-100, 100)``. The observation clips ``qvel`` to ±10, so an
  obs-based check cannot see ``|qvel| >= 100``: the two disagree only for a state that is healthy except for such a
  velocity. Random-action rollouts stay far below (max ``|qvel|`` ≈ 7), so this does not occur in practice; the
  ±100 test on ``next_obs[1:]`` is kept so that unclipped model predictions are judged like the env's state.
* Walker2d-v5: healthy iff ``0.8 < z < 2.0`` and ``-1 < angle < 1``. Only ``qpos`` is read, which the observation
  holds unclipped, so velocity clipping can never cause a disagreement.
* Ant-v5: healthy iff the whole state is finite and ``0.2 <= z <= 1.0`` (inclusive). ``qpos[0:2]`` (x, y) is not in
  the observation, so its finiteness is not checked; MuJoCo resets any simulation that reaches a NaN/huge state
  (``mj_checkPos``/``mj_checkVel``/``mj_checkAcc``), so the real env never shows one.
* Humanoid-v5: healthy iff ``1.0 < z < 2.0`` (no finiteness check; a NaN z is unhealthy either way).
* InvertedPendulum-v5: terminated iff some obs entry is non-finite or ``|angle| > 0.2`` (0.2 itself is alive).
* InvertedDoublePendulum-v5: terminated iff the tip height ``y = 0.6 (cos θ1 + cos(θ1 + θ2)) <= 1`` (tip site of
  ``inverted_double_pendulum.xml``; ``sin``/``cos`` of both angles are in the obs). The env reads ``site_xpos``,
  which after an RK4 ``mj_step`` holds the kinematics of the last Runge-Kutta stage, not of the final ``qpos``
  (observed ``|Δy| <= 1e-4``), so the two can differ only when ``y`` is that close to 1. Non-finite ``y`` counts
  as terminal (the env cannot produce one).
* HalfCheetah-v5, Swimmer-v5, Reacher-v5, Pusher-v5, HumanoidStandup-v5: ``step`` always returns
  ``terminated=False``.

Bounds are compared in the input dtype: float32 inputs round values within one ulp of a bound (e.g. z ≈ 0.7),
which can flip the flag there; pass float64 for bit-exact agreement with the env.
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from torch import Tensor

__all__ = ["TerminationFn", "has_termination_fn", "termination_fn"]

TerminationFn = Callable[[Tensor, Tensor, Tensor], Tensor]


def _check_dim(next_obs: Tensor, obs_dim: int, env_id: str) -> None:
    if next_obs.shape[-1] != obs_dim:
        raise ValueError(
            f"{env_id} termination expects next_obs [..., {obs_dim}] (observations from primacy.envs.make_env), "
            f"got shape {tuple(next_obs.shape)}"
        )


def never_terminates(obs: Tensor, act: Tensor, next_obs: Tensor) -> Tensor:
    """All False: the task never terminates (HalfCheetah, Swimmer, Reacher, Pusher, HumanoidStandup v5)."""
    return torch.zeros(next_obs.shape[:-1], dtype=torch.bool, device=next_obs.device)


def hopper_v5(obs: Tensor, act: Tensor, next_obs: Tensor) -> Tensor:
    """Hopper-v5 ``not is_healthy``; obs = ``qpos[1:]`` (5) + ``clip(qvel, ±10)`` (6)."""
    _check_dim(next_obs, 11, "Hopper-v5")
    z, angle, state = next_obs[..., 0], next_obs[..., 1], next_obs[..., 1:]
    healthy_state = ((-100.0 < state) & (state < 100.0)).all(dim=-1)
    healthy = (0.7 < z) & (z < float("inf")) & (-0.2 < angle) & (angle < 0.2) & healthy_state
    return ~healthy


def walker2d_v5(obs: Tensor, act: Tensor, next_obs: Tensor) -> Tensor:
    """Walker2d-v5 ``not is_healthy``; obs = ``qpos[1:]`` (8) + ``clip(qvel, ±10)`` (9)."""
    _check_dim(next_obs, 17, "Walker2d-v5")
    z, angle = next_obs[..., 0], next_obs[..., 1]
    return ~((0.8 < z) & (z < 2.0) & (-1.0 < angle) & (angle < 1.0))


def ant_v5(obs: Tensor, act: Tensor, next_obs: Tensor) -> Tensor:
    """Ant-v5 ``not is_healthy``; obs = ``qpos[2:]`` (13) + ``qvel`` (14), no contact forces."""
    _check_dim(next_obs, 27, "Ant-v5")
    z = next_obs[..., 0]
    return ~(torch.isfinite(next_obs).all(dim=-1) & (0.2 <= z) & (z <= 1.0))


def humanoid_v5(obs: Tensor, act: Tensor, next_obs: Tensor) -> Tensor:
    """Humanoid-v5 ``not is_healthy``; obs = ``qpos[2:]`` (22) + ``qvel`` (23), no cinert/cvel/qfrc/cfrc terms."""
    _check_dim(next_obs, 45, "Humanoid-v5")
    z = next_obs[..., 0]
    return ~((1.0 < z) & (z < 2.0))


def inverted_pendulum_v5(obs: Tensor, act: Tensor, next_obs: Tensor) -> Tensor:
    """InvertedPendulum-v5: non-finite obs or ``|pole angle| > 0.2``; obs = ``qpos`` (2) + ``qvel`` (2)."""
    _check_dim(next_obs, 4, "InvertedPendulum-v5")
    return ~torch.isfinite(next_obs).all(dim=-1) | (next_obs[..., 1].abs() > 0.2)


def inverted_double_pendulum_v5(obs: Tensor, act: Tensor, next_obs: Tensor) -> Tensor:
    """InvertedDoublePendulum-v5: tip height ``<= 1``; obs = x, sin θ1, sin θ2, cos θ1, cos θ2, qvel (3), qfrc (1)."""
    _check_dim(next_obs, 9, "InvertedDoublePendulum-v5")
    s1, s2, c1, c2 = next_obs[..., 1], next_obs[..., 2], next_obs[..., 3], next_obs[..., 4]
    y = 0.6 * c1 + 0.6 * (c1 * c2 - s1 * s2)
    return ~(y > 1.0)


_FNS: dict[str, TerminationFn] = {
    "Hopper-v5": hopper_v5,
    "Walker2d-v5": walker2d_v5,
    "Ant-v5": ant_v5,
    "Humanoid-v5": humanoid_v5,
    "InvertedPendulum-v5": inverted_pendulum_v5,
    "InvertedDoublePendulum-v5": inverted_double_pendulum_v5,
    "HalfCheetah-v5": never_terminates,
    "Swimmer-v5": never_terminates,
    "Reacher-v5": never_terminates,
    "Pusher-v5": never_terminates,
    "HumanoidStandup-v5": never_terminates,
    "never": never_terminates,
}


def has_termination_fn(env_id: str) -> bool:
    """Whether :func:`termination_fn` knows ``env_id`` (``"never"`` included)."""
    return env_id in _FNS


def termination_fn(env_id: str) -> TerminationFn:
    """The batched termination function of ``env_id``.

    Args:
        env_id: a gymnasium id such as ``"Hopper-v5"``, or ``"never"`` for a task that never terminates.

    Returns:
        ``fn(obs, act, next_obs) -> bool tensor`` with ``next_obs``'s leading shape (see the module docstring for
        the exact rule of each env).

    Raises:
        ValueError: if there is no function for ``env_id``.
    """
    if env_id not in _FNS:
        known = ", ".join(sorted(_FNS))
        raise ValueError(f"no termination function for {env_id}; pass termination=never (known: {known})")
    return _FNS[env_id]
