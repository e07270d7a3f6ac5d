"""Gymnasium tasks for DreamerV2: ``gym/ID`` (a registered id, or ``gym/module:ClassOrFactory``).

The observation the world model sees (``obs=``):

- ``pixels``: the env's own image observation, a ``Box`` of uint8 ``[H, W, C]`` (C = 1 or 3) or
  ``[H, W]``, resized to 64×64 (area interpolation, OpenCV) and given channels first;
- ``render``: the env's ``render()`` frame (built with ``render_mode="rgb_array"``), resized the
  same way: any task that draws itself, e.g. ``gym/CartPole-v1``, learnt from pixels;
- ``state``: the env's flat ``Box`` observation vector (float32).

Actions: a ``Discrete(n)`` space gives ``n`` one-hot actions (the agent's argmax is stepped), a
``Box`` space continuous actions in [−1, 1] scaled to its bounds. ``action_repeat`` env steps per
agent step, rewards summed; ``terminal`` is gymnasium's ``terminated`` (the world model's
discount target), an episode's ``last`` is ``terminated or truncated``.

A snapshot is the inner env's (``envs/snapshot.py``: MuJoCo, classic control or plain-data
state) with the last frame and, for a MuJoCo task's renders, the renderer's camera, so a restored
env continues bit for bit. Each render makes the env's own GL context current first: gymnasium
does so only when a viewer is created, so without it a training env renders in the context of
the evaluation env built after it (frames that change with the evaluation schedule). MuJoCo tasks render
headless (``MUJOCO_GL=egl`` unless set); an env none of those
backends knows is refused when the run is built (DreamerV2's filtered latent belongs to the
running episode, so a resume cannot restart it quietly).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from gymnasium import spaces

from primacy.envs.make import make_env
from primacy.envs.snapshot import exact_backend, restore_env, snapshot_env
from primacy.errors import ConfigError

__all__ = ["GYM_PREFIX", "GymTask", "check_gym_task", "gym_task_problem"]

GYM_PREFIX = "gym/"
SIZE = 64
_CAMERA = ("type", "fixedcamid", "trackbodyid", "lookat", "distance", "azimuth", "elevation")
os.environ.setdefault("MUJOCO_GL", "egl")  # headless renders of MuJoCo tasks (as envs/dmc.py), before they load


def _is_image(space: Any) -> bool:
    return (isinstance(space, spaces.Box) and space.dtype == np.uint8
            and (len(space.shape) == 2 or (len(space.shape) == 3 and space.shape[-1] in (1, 3))))


def _resize(frame: np.ndarray) -> np.ndarray:
    import cv2

    frame = np.asarray(frame, np.uint8)
    small = cv2.resize(frame, (SIZE, SIZE), interpolation=cv2.INTER_AREA)
    return np.ascontiguousarray(small.reshape(SIZE, SIZE, -1).transpose(2, 0, 1))


class GymTask:
    """One gymnasium env as DreamerV2 sees it (module docstring).

    Args:
        env_id: the id after ``gym/``.
        seed: seeds the env's first reset and its spaces.
        obs: ``pixels``, ``render`` or ``state``.
        action_repeat: env steps per agent step.
    """

    backend = "gym"

    def __init__(self, env_id: str, seed: int, obs: str, action_repeat: int):
        kwargs = {"render_mode": "rgb_array"} if obs == "render" else {}
        self.env = make_env(env_id, seed=seed, **kwargs)
        self.obs_kind, self.repeat = obs, action_repeat
        act = self.env.action_space
        self.discrete = isinstance(act, spaces.Discrete)
        if self.discrete:
            self.act_dim = int(act.n)
        else:
            self.act_dim = int(np.prod(act.shape))
            self._low, self._high = act.low.astype(np.float64), act.high.astype(np.float64)
        if obs == "state":
            shape = getattr(self.env.observation_space, "shape", None) or (0,)
            self.obs_shape, self.obs_dtype = (int(np.prod(shape)),), np.dtype(np.float32)
        else:
            space = self.env.observation_space
            channels = (space.shape + (1,))[2] if obs == "pixels" and _is_image(space) else 3
            self.obs_shape, self.obs_dtype = (channels, SIZE, SIZE), np.dtype(np.uint8)
        self._raw: Any = None  # the last observation (or frame) before resizing

    def _obs(self) -> np.ndarray:
        if self.obs_kind == "state":
            return np.asarray(self._raw, np.float32).ravel()
        return _resize(self._raw)

    def _see(self, obs: Any) -> np.ndarray:
        if self.obs_kind == "render":
            cam = self._camera()
            if cam is not None:  # gymnasium makes a viewer's GL context current only at its creation: another
                self.env.unwrapped.mujoco_renderer.viewer.make_context_current()  # env's (an evaluation's) may be
            self._raw = self.env.render()
        else:
            self._raw = obs
        return self._obs()

    def reset(self) -> np.ndarray:
        obs, _ = self.env.reset()
        return self._see(obs)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool]:
        """One-hot (discrete) or [−1, 1] action → ``(obs, reward, terminal, last)``."""
        if self.discrete:
            a: Any = int(np.argmax(action)) if np.ndim(action) else int(action)
        else:
            a = self._low + (np.clip(action, -1, 1) + 1) * 0.5 * (self._high - self._low)
            a = a.reshape(self.env.action_space.shape).astype(self.env.action_space.dtype)
        reward, terminated, truncated, obs = 0.0, False, False, None
        for _ in range(self.repeat):
            obs, r, terminated, truncated, _ = self.env.step(a)
            reward += float(r)
            if terminated or truncated:
                break
        return self._see(obs), reward, bool(terminated), bool(terminated or truncated)

    def close(self) -> None:
        self.env.close()

    # ------------------------------------------------------------------ snapshots
    def _camera(self) -> Any:
        """The free camera of a MuJoCo task's offscreen renderer (``None`` for other tasks or obs). Gymnasium
        aims it at the median geom position of the state it first renders, so it is part of the state."""
        renderer = getattr(self.env.unwrapped, "mujoco_renderer", None)
        if self.obs_kind != "render" or renderer is None:
            return None
        return renderer._get_viewer("rgb_array").cam  # gymnasium's renderer has no public handle on it

    def snapshot(self) -> dict[str, Any]:
        cam = self._camera()
        camera = None if cam is None else {k: np.array(getattr(cam, k)) for k in _CAMERA}
        return {"env": snapshot_env(self.env), "raw": np.asarray(self._raw).copy(), "camera": camera}

    def restore(self, state: dict[str, Any]) -> None:
        self.env.reset()  # gymnasium refuses a step before a reset; the snapshot then overwrites what it drew
        restore_env(self.env, state["env"])
        self._raw = np.asarray(state["raw"])
        cam = self._camera() if state.get("camera") is not None else None
        if cam is not None:
            for k in _CAMERA:
                value = state["camera"][k]
                if k == "lookat":
                    cam.lookat[:] = value
                else:
                    setattr(cam, k, value.item())


def gym_task_problem(env_id: str, obs: str) -> str:
    """Why ``gym/env_id`` cannot run DreamerV2 with ``obs`` (one line), or ``""``."""
    from primacy.envs.make import known_env, unknown_env_message

    if not known_env(env_id):
        return unknown_env_message(env_id)
    try:
        task = GymTask(env_id, 0, obs, 1)
    except Exception as exc:  # noqa: BLE001 - a user's env may raise anything; say what, in one line
        return f"gym/{env_id}: could not be built ({type(exc).__name__}: {str(exc).splitlines()[0][:120]})"
    try:
        env, act, space = task.env, task.env.action_space, task.env.observation_space
        if not isinstance(act, spaces.Discrete | spaces.Box):
            return f"gym/{env_id} has {type(act).__name__} actions; DreamerV2 takes Discrete or Box actions"
        if obs == "pixels" and not _is_image(space):
            return (f"gym/{env_id}: obs=pixels needs uint8 image observations [H, W, C]; its observations are "
                    f"{space} (use obs=render to learn from its rendered frames, or obs=state)")
        if obs == "state" and not (isinstance(space, spaces.Box) and len(space.shape) == 1):
            return f"gym/{env_id}: obs=state needs a flat Box observation; it has {space}"
        if obs == "render":
            try:
                task.reset()
            except Exception as exc:  # noqa: BLE001 - e.g. gymnasium's DependencyNotInstalled (pygame)
                return f"gym/{env_id}: render() failed ({type(exc).__name__}: {str(exc).splitlines()[0][:160]})"
            frame = np.asarray(task._raw)
            if frame.ndim != 3 or frame.shape[-1] != 3:
                return f"gym/{env_id}: render() gave {frame.shape}, not an RGB frame [H, W, 3]"
        if exact_backend(env) is None:
            return (f"gym/{env_id}: no snapshot backend for {type(env.unwrapped).__name__}, so a resumed DreamerV2 "
                    "run could not continue exactly")
        return ""
    finally:
        task.close()


def check_gym_task(env_id: str, obs: str) -> None:
    """:class:`ConfigError` with :func:`gym_task_problem`'s line."""
    problem = gym_task_problem(env_id, obs)
    if problem:
        raise ConfigError(problem)
