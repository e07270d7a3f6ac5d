"""Snapshot and restore a live gymnasium MuJoCo env mid-episode, for exact resume.

Gymnasium envs do not pickle their simulator state, so a checkpoint stores what the next
``step`` depends on: ``qpos``, ``qvel``, actuator activations, controls, the solver's
warm start, simulation time, the env's ``np_random`` state and time-limit counters.
Restoring them makes the following steps bit-identical (tested for Hopper, Ant, Humanoid).
"""

from __future__ import annotations

import copy
from typing import Any

import gymnasium as gym

__all__ = ["restore_env", "snapshot_env"]

_MJ_FIELDS = ("qpos", "qvel", "act", "ctrl", "qacc_warmstart")


def _time_limits(env: gym.Env) -> list[Any]:
    found, e = [], env
    while isinstance(e, gym.Wrapper):
        if hasattr(e, "_elapsed_steps"):
            found.append(e)
        e = e.env
    return found


def snapshot_env(env: gym.Env) -> dict[str, Any]:
    """Everything the env's next steps depend on, as plain numpy/py objects."""
    u = env.unwrapped
    state: dict[str, Any] = {"np_random": copy.deepcopy(u.np_random.bit_generator.state)}
    data = getattr(u, "data", None)
    if data is not None:
        state["mujoco"] = {k: getattr(data, k).copy() for k in _MJ_FIELDS}
        state["mujoco"]["time"] = float(data.time)
    state["elapsed"] = [w._elapsed_steps for w in _time_limits(env)]
    return state


def restore_env(env: gym.Env, state: dict[str, Any]) -> None:
    """Put ``env`` (built with the same id and arguments) into a snapshotted state."""
    u = env.unwrapped
    u.np_random.bit_generator.state = copy.deepcopy(state["np_random"])
    if "mujoco" in state:
        import mujoco

        mj = state["mujoco"]
        u.set_state(mj["qpos"], mj["qvel"])
        for k in ("act", "ctrl", "qacc_warmstart"):
            getattr(u.data, k)[:] = mj[k]
        u.data.time = mj["time"]
        mujoco.mj_forward(u.model, u.data)
    for w, n in zip(_time_limits(env), state["elapsed"], strict=True):
        w._elapsed_steps = n
