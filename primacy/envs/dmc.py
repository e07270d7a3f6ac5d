"""DeepMind Control Suite tasks for DreamerV2, wrapping ``dm_control`` directly.

``dmc/DOMAIN-TASK`` (``dmc/walker-walk``, ``dmc/ball_in_cup-catch``): 64×64 RGB renders
(``[3, 64, 64]`` uint8) or the task's state vector, ``action_repeat`` physics steps per
agent step with the rewards summed, actions in [−1, 1]. Episodes end at the suite's time
limit (1,000 env steps); DMC tasks do not terminate, so ``terminal`` stays false.

Rendering is headless: ``MUJOCO_GL=egl`` unless the user set ``MUJOCO_GL`` (it must be set
before dm_control is imported). With ``fast_render`` the offscreen buffer is 64×64, shadows
512 and multisampling off: ~4× faster renders than the defaults with images that differ by
about 1/255 on average (REFERENCE §5). Quadruped renders from camera 2, as in DreamerV2.

A snapshot holds MuJoCo's full integration state (time, positions, velocities,
activations, controls, warm start), the model arrays tasks re-draw at each episode start
(e.g. reacher's and finger-turn's target positions and sizes: :data:`MODEL_FIELDS`), the
task's random state and the step counters, so a restored env continues bit for bit.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from primacy.errors import ConfigError
from primacy.fields import at_least, need, setting

__all__ = ["DMCConfig", "DMCEnv", "MODEL_FIELDS", "dmc_tasks", "split_task"]

MODEL_FIELDS = ("body_pos", "body_quat", "body_mass", "geom_pos", "geom_quat", "geom_size", "geom_rgba",
                "geom_friction", "site_pos", "site_quat", "site_size", "site_rgba", "hfield_data")
"""MuJoCo model arrays that suite tasks may change in ``initialize_episode`` (snapshotted with the state)."""


@dataclass(frozen=True)
class DMCConfig:
    """DeepMind Control from pixels (``dmc.*``)."""

    size: int = setting(64, "image height and width")
    camera: int = setting(-1, "camera id; -1 = the domain's default (quadruped 2, else 0)")
    fast_render: bool = setting(True, "shadow size 512, no multisampling, 64×64 offscreen buffer (~4× faster "
                                      "renders, images within ~1/255 on average; REFERENCE §5)")

    def __post_init__(self) -> None:
        need(self.size == 64, "dmc.size must be 64 (the conv encoder and decoder are built for 64×64)")
        at_least("dmc.camera", self.camera, -1)


def _import_suite():
    os.environ.setdefault("MUJOCO_GL", "egl")
    from dm_control import suite

    return suite


def split_task(name: str) -> tuple[str, str]:
    """``walker-walk`` → ``("walker", "walk")``; ``ball_in_cup-catch`` → ``("ball_in_cup", "catch")``."""
    domain, sep, task = name.partition("-")
    if not sep or not task:
        raise ConfigError(f"dmc task {name!r} must be DOMAIN-TASK, e.g. walker-walk")
    return domain, task


def dmc_tasks() -> list[str]:
    """Every ``DOMAIN-TASK`` the installed suite has."""
    return [f"{d}-{t}" for d, t in _import_suite().ALL_TASKS]


class DMCEnv:
    """One DMC task with pixel or state observations.

    Args:
        name: ``DOMAIN-TASK``.
        seed: seeds the task's random state (initial states).
        cfg: render settings.
        action_repeat: physics steps per agent step.
        pixels: images (else the state vector).
    """

    backend = "dm_control"
    discrete = False

    def __init__(self, name: str, seed: int, cfg: DMCConfig, action_repeat: int, pixels: bool):
        suite = _import_suite()
        domain, task = split_task(name)
        self.env = suite.load(domain, task, task_kwargs={"random": seed})
        self.physics = self.env.physics
        self.repeat, self.pixels, self.size = action_repeat, pixels, cfg.size
        self.camera = cfg.camera if cfg.camera >= 0 else (2 if domain == "quadruped" else 0)
        if cfg.fast_render:
            vis = self.physics.model.vis
            vis.quality.shadowsize, vis.quality.offsamples = 512, 0
            vis.global_.offwidth, vis.global_.offheight = cfg.size, cfg.size
        spec = self.env.action_spec()
        self.act_dim = int(spec.shape[0])
        self._low, self._high = spec.minimum.astype(np.float64), spec.maximum.astype(np.float64)
        if pixels:
            self.obs_shape, self.obs_dtype = (3, cfg.size, cfg.size), np.dtype(np.uint8)
        else:
            dims = sum(int(np.prod(v.shape)) for v in self.env.observation_spec().values())
            self.obs_shape, self.obs_dtype = (dims,), np.dtype(np.float32)

    def _obs(self, time_step) -> np.ndarray:
        if self.pixels:
            image = self.physics.render(self.size, self.size, camera_id=self.camera)
            return np.ascontiguousarray(image.transpose(2, 0, 1))
        return np.concatenate([np.asarray(v, np.float32).ravel() for v in time_step.observation.values()])

    def reset(self) -> np.ndarray:
        return self._obs(self.env.reset())

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool]:
        """``action`` in [−1, 1] → ``(obs, reward, terminal, last)``."""
        a = self._low + (np.clip(action, -1, 1) + 1) * 0.5 * (self._high - self._low)
        reward, ts = 0.0, None
        for _ in range(self.repeat):
            ts = self.env.step(a)
            reward += float(ts.reward or 0.0)
            if ts.last():
                break
        terminal = bool(ts.last() and ts.discount == 0)
        return self._obs(ts), reward, terminal, bool(ts.last())

    # ------------------------------------------------------------------ snapshots
    def snapshot(self) -> dict[str, Any]:
        import mujoco

        model, data = self.physics.model.ptr, self.physics.data.ptr
        kind = mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.empty(mujoco.mj_stateSize(model, kind), np.float64)
        mujoco.mj_getState(model, data, state, kind)
        name, keys, pos, has_gauss, gauss = self.env.task.random.get_state()
        model_arrays = {k: np.array(getattr(self.physics.model, k)) for k in MODEL_FIELDS}
        random = {"name": name, "keys": keys, "pos": int(pos), "has_gauss": int(has_gauss), "gauss": float(gauss)}
        return {"sim": state, "model": model_arrays, "random": random, "step_count": int(self.env._step_count),
                "reset_next": bool(self.env._reset_next_step)}

    def restore(self, state: dict[str, Any]) -> None:
        import mujoco

        model, data = self.physics.model.ptr, self.physics.data.ptr
        for k, v in state["model"].items():
            getattr(self.physics.model, k)[...] = v
        mujoco.mj_setState(model, data, np.asarray(state["sim"], np.float64), mujoco.mjtState.mjSTATE_INTEGRATION)
        mujoco.mj_forward(model, data)
        r = state["random"]
        self.env.task.random.set_state((r["name"], np.asarray(r["keys"], np.uint32), r["pos"], r["has_gauss"],
                                        r["gauss"]))
        self.env._step_count = state["step_count"]
        self.env._reset_next_step = state["reset_next"]
