"""Snapshots of a live env mid-episode, by simulator backend, for exact resume.

Gymnasium envs do not pickle their simulator state, so a checkpoint stores what the next
``step`` depends on. Every snapshot holds the env's ``np_random`` state and the
time-limit counters of its wrappers; a :class:`Backend` adds the simulator's own state:

- ``mujoco`` (gymnasium MuJoCo envs): ``qpos``, ``qvel``, actuator activations, controls,
  the solver's warm start and the simulation time (tested bit-identical for Hopper, Ant,
  Humanoid);
- ``classic`` (gymnasium classic-control envs with Box actions, e.g. Pendulum): the
  ``state`` vector and the last action;
- ``plain`` (any other env, e.g. a user's ``module:Class``, whose instance attributes are all
  plain data: numbers, strings, NumPy arrays and scalars, and lists, tuples and dicts of them,
  besides its spaces, spec and ``np_random``): a copy of those attributes. An env holding
  anything else (a simulator handle, another generator) is not "plain" and is refused.

- ``dm_control``, ``ale`` and ``gym`` (DreamerV2's :class:`~primacy.envs.dmc.DMCEnv`,
  :class:`~primacy.envs.atari.AtariEnv` and :class:`~primacy.envs.gym_task.GymTask`, which are
  not gymnasium envs themselves): the env's own ``snapshot()``/``restore()`` (MuJoCo's full
  integration state with the task's random state and step counter; ALE's system state with its
  RNG; a gymnasium env's snapshot by the backends here, with its last frame).

- ``restart`` (any other gymnasium env, e.g. one holding a simulator handle): nothing of the
  simulator is saved, only ``np_random`` and the wrappers' counters. A resume cannot continue the
  interrupted episode, so :class:`~primacy.envs.stepper.BoxStepper` starts it anew from a fresh
  ``reset()`` (drawn from the restored ``np_random``, so the resumed run is still reproducible) and the
  run says so once, in its output and in ``reset_events.jsonl``. Everything else (buffers, networks,
  RNG streams) resumes exactly. :func:`exact_backend` tells the two cases apart.

Only DreamerV2 (whose filtered latent belongs to the interrupted episode) still refuses an env no
exact backend knows, with :class:`SnapshotError`, when the run is built.
"""

from __future__ import annotations

import copy
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from primacy.errors import ConfigError

__all__ = ["BACKENDS", "RESTART", "Backend", "SnapshotError", "backend_for", "exact_backend", "non_plain_attributes",
           "restore_env", "snapshot_env"]


class SnapshotError(ConfigError):
    """The env's simulator state cannot be saved, so a resume could not be exact."""


class Backend(Protocol):
    name: str

    def handles(self, env: gym.Env) -> bool: ...

    def snapshot(self, env: gym.Env) -> dict[str, Any]: ...

    def restore(self, env: gym.Env, state: dict[str, Any]) -> None: ...


class MujocoBackend:
    name = "mujoco"
    fields = ("qpos", "qvel", "act", "ctrl", "qacc_warmstart")

    def handles(self, env: gym.Env) -> bool:
        from gymnasium.envs.mujoco.mujoco_env import MujocoEnv

        return isinstance(env, gym.Env) and isinstance(env.unwrapped, MujocoEnv)

    def snapshot(self, env: gym.Env) -> dict[str, Any]:
        data = env.unwrapped.data
        return {**{k: getattr(data, k).copy() for k in self.fields}, "time": float(data.time)}

    def restore(self, env: gym.Env, state: dict[str, Any]) -> None:
        import mujoco

        u = env.unwrapped
        u.set_state(state["qpos"], state["qvel"])
        for k in ("act", "ctrl", "qacc_warmstart"):
            getattr(u.data, k)[:] = state[k]
        u.data.time = state["time"]
        mujoco.mj_forward(u.model, u.data)


class ClassicBackend:
    name = "classic"
    fields = ("state", "last_u")

    def handles(self, env: gym.Env) -> bool:
        return isinstance(env, gym.Env) and type(env.unwrapped).__module__.startswith("gymnasium.envs.classic_control")

    def snapshot(self, env: gym.Env) -> dict[str, Any]:
        u = env.unwrapped
        return {k: copy.deepcopy(getattr(u, k)) for k in self.fields if hasattr(u, k)}

    def restore(self, env: gym.Env, state: dict[str, Any]) -> None:
        for k, v in state.items():
            setattr(env.unwrapped, k, copy.deepcopy(v))


_NOT_STATE = {"observation_space", "action_space", "spec", "metadata", "render_mode", "_np_random", "np_random",
              "_np_random_seed", "reward_range"}


def _plain(value: Any) -> bool:
    if value is None or isinstance(value, bool | int | float | str | np.generic):
        return True
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "biuf"
    if isinstance(value, list | tuple):
        return all(_plain(v) for v in value)
    if isinstance(value, dict):
        return all(isinstance(k, str) and _plain(v) for k, v in value.items())
    return False


def _encode(value: Any) -> Any:
    """NumPy scalars as 0-d arrays tagged as such (a checkpoint holds arrays, not NumPy scalar objects)."""
    if isinstance(value, np.generic):
        return {"__numpy_scalar__": np.asarray(value)}
    if isinstance(value, list | tuple):
        return type(value)(_encode(v) for v in value)
    if isinstance(value, dict):
        return {k: _encode(v) for k, v in value.items()}
    return copy.deepcopy(value)


def _decode(value: Any) -> Any:
    if isinstance(value, dict) and set(value) == {"__numpy_scalar__"}:
        return value["__numpy_scalar__"][()]
    if isinstance(value, list | tuple):
        return type(value)(_decode(v) for v in value)
    if isinstance(value, dict):
        return {k: _decode(v) for k, v in value.items()}
    return copy.deepcopy(value)


class PlainStateBackend:
    """Any gymnasium env whose instance state is plain data (see the module docstring)."""

    name = "plain"

    def handles(self, env: gym.Env) -> bool:
        if not isinstance(env, gym.Env):
            return False
        state = {k: v for k, v in vars(env.unwrapped).items() if k not in _NOT_STATE}
        return all(_plain(v) for v in state.values())

    def snapshot(self, env: gym.Env) -> dict[str, Any]:
        return {k: _encode(v) for k, v in vars(env.unwrapped).items() if k not in _NOT_STATE}

    def restore(self, env: gym.Env, state: dict[str, Any]) -> None:
        for k, v in state.items():
            setattr(env.unwrapped, k, _decode(v))


class OwnSnapshotBackend:
    """An env of this package that snapshots itself, tagged ``backend = name`` (not a gymnasium env)."""

    def __init__(self, name: str):
        self.name = name

    def handles(self, env: Any) -> bool:
        return not isinstance(env, gym.Env) and getattr(env, "backend", None) == self.name

    def snapshot(self, env: Any) -> dict[str, Any]:
        return env.snapshot()

    def restore(self, env: Any, state: dict[str, Any]) -> None:
        env.restore(state)


class RestartBackend:
    """Any gymnasium env: no simulator state; a resume restarts the interrupted episode (module docstring)."""

    name = "restart"

    def handles(self, env: gym.Env) -> bool:
        return isinstance(env, gym.Env)

    def snapshot(self, env: gym.Env) -> dict[str, Any]:
        return {}

    def restore(self, env: gym.Env, state: dict[str, Any]) -> None:
        pass


BACKENDS: list[Backend] = [MujocoBackend(), ClassicBackend(), OwnSnapshotBackend("dm_control"),
                           OwnSnapshotBackend("ale"), OwnSnapshotBackend("gym"), PlainStateBackend()]
RESTART = RestartBackend()


def exact_backend(env: gym.Env) -> Backend | None:
    """The backend that snapshots ``env`` exactly, or ``None`` (a resume would restart its episode)."""
    return next((b for b in BACKENDS if b.handles(env)), None)


def non_plain_attributes(env: gym.Env) -> list[str]:
    """The env's instance attributes that keep it from the ``plain`` backend (for the run's note)."""
    base = env.unwrapped
    return sorted(k for k, v in vars(base).items() if k not in _NOT_STATE and not _plain(v))


def backend_for(env: gym.Env, *, exact: bool = True) -> Backend:
    """The backend that can snapshot ``env``: an exact one, else (``exact=False``, gymnasium envs only)
    :data:`RESTART`; :class:`SnapshotError` when there is none."""
    b = exact_backend(env)
    if b is not None:
        return b
    if not exact and RESTART.handles(env):
        return RESTART
    base = env.unwrapped if isinstance(env, gym.Env) else env
    name = env.spec.id if isinstance(env, gym.Env) and env.spec else type(base).__name__
    raise SnapshotError(f"{name}: no snapshot backend for {type(base).__name__} (known: "
                        f"{', '.join(b.name for b in BACKENDS)}), so a resumed run could not continue exactly")


def _time_limits(env: gym.Env) -> list[Any]:
    found, e = [], env
    while isinstance(e, gym.Wrapper):
        if hasattr(e, "_elapsed_steps"):
            found.append(e)
        e = e.env
    return found


def snapshot_env(env: gym.Env, *, exact: bool = True) -> dict[str, Any]:
    """Everything the env's next steps depend on, as plain NumPy/Python objects (with ``exact=False``, an
    env no exact backend knows gets a ``restart`` snapshot)."""
    b = backend_for(env, exact=exact)
    if not isinstance(env, gym.Env):
        return {"backend": b.name, "sim": b.snapshot(env)}
    return {
        "backend": b.name,
        "np_random": copy.deepcopy(env.unwrapped.np_random.bit_generator.state),
        "sim": b.snapshot(env),
        "elapsed": [w._elapsed_steps for w in _time_limits(env)],
    }


def restore_env(env: gym.Env, state: dict[str, Any]) -> None:
    """Put ``env`` (built with the same id and arguments) into a snapshotted state (for a ``restart``
    snapshot: its ``np_random`` and counters only; the caller then resets the env)."""
    b = backend_for(env, exact=state["backend"] != RESTART.name)
    if state["backend"] != b.name:
        raise SnapshotError(f"the snapshot is of a {state['backend']} env, this env is {b.name}")
    if not isinstance(env, gym.Env):
        b.restore(env, state["sim"])
        return
    env.unwrapped.np_random.bit_generator.state = copy.deepcopy(state["np_random"])
    b.restore(env, state["sim"])
    for w, n in zip(_time_limits(env), state["elapsed"], strict=True):
        w._elapsed_steps = n
