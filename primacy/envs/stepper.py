"""Acting in a continuous-control (Box-action) env: episodes, action scaling, evaluation.

:class:`BoxStepper` owns the training env and its evaluation copy. Policies act in
``[-1, 1]``; the stepper maps actions to the env's bounds, keeps the episode's return and
length (episodes end at a termination, the env's time limit or ``max_episode_steps``),
refuses non-finite actions, and snapshots all of it for exact resume (``envs/snapshot.py``).
An env no snapshot backend knows still trains; a resume then starts the interrupted episode anew
(:attr:`BoxStepper.resume_note` says so).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from gymnasium import spaces

from primacy.envs.make import make_env
from primacy.envs.snapshot import RESTART, exact_backend, non_plain_attributes, restore_env, snapshot_env
from primacy.errors import ConfigError, DivergenceError
from primacy.fields import positive, setting

__all__ = ["BoxStepper", "EvalConfig", "Policy", "Transition"]

Policy = Callable[[torch.Tensor], torch.Tensor]
Transition = tuple[np.ndarray, np.ndarray, float, np.ndarray, bool]


@dataclass(frozen=True)
class EvalConfig:
    """Evaluation with the deterministic policy (``eval.*``)."""

    every: int = setting(1000, "env steps between evaluations (one metrics.csv row each)")
    episodes: int = setting(10, "deterministic episodes per evaluation (the paper's codebase: 10)")
    before_reset: bool = setting(True, "at a step with both a reset and an evaluation, evaluate first: the agent "
                                       "that trained up to the step, as the paper's code does (false: the "
                                       "freshly reset one)", before=False)

    def __post_init__(self) -> None:
        positive("eval.every", self.every)
        positive("eval.episodes", self.episodes)


class BoxStepper:
    """The training and evaluation envs of one run.

    Args:
        env_id: a registered env id (``make_env``).
        seed: seeds the training env; the evaluation env gets ``seed + 1``.
        max_episode_steps: time limit of training and evaluation episodes.
        device: where the observations given to policies live.

    Raises:
        ConfigError: the action space is not a ``Box``.
    """

    def __init__(self, env_id: str, seed: int, max_episode_steps: int, device: torch.device):
        self.env = make_env(env_id, seed=seed)
        if not isinstance(self.env.action_space, spaces.Box):
            raise ConfigError(f"{env_id} has {type(self.env.action_space).__name__} actions; "
                              "SAC and MBPO need continuous (Box) actions")
        self.exact = exact_backend(self.env) is not None
        self.resume_note = ""  # set by a resume that had to restart the interrupted episode
        self.eval_env = make_env(env_id, seed=seed + 1)
        self.seed, self.max_episode_steps, self.device = seed, max_episode_steps, device
        self.obs, _ = self.env.reset(seed=seed)
        self.obs_dim = spaces.flatdim(self.env.observation_space)
        self.act_dim = spaces.flatdim(self.env.action_space)
        low, high = self.env.action_space.low, self.env.action_space.high
        self._mid, self._half = (high + low) / 2.0, (high - low) / 2.0
        self.ep_return, self.ep_length, self.evals = 0.0, 0, 0

    def scale(self, act: np.ndarray) -> np.ndarray:
        """Map a policy action in [-1, 1] to the env's bounds."""
        return self._mid + self._half * np.clip(act, -1.0, 1.0)

    def tensor(self, obs: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(obs, dtype=torch.float32, device=self.device)

    def step(self, policy: Policy, env_step: int) -> tuple[Transition, dict[str, float]]:
        """One env step with ``policy``'s action; returns the transition (the action as the policy
        gave it) and ``{"train_return": ...}`` when an episode ended."""
        act = policy(self.tensor(self.obs)).cpu().numpy().astype(np.float64)
        if not np.isfinite(act).all():
            raise DivergenceError("action", env_step)
        next_obs, rew, terminated, truncated, _ = self.env.step(self.scale(act))
        self._check_finite(next_obs, "step()", env_step)  # before it enters D_env
        self.ep_return += float(rew)
        self.ep_length += 1
        truncated = truncated or self.ep_length >= self.max_episode_steps
        transition = (self.obs, act, float(rew), next_obs, bool(terminated))
        self.obs = next_obs
        metrics = {}
        if terminated or truncated:
            metrics["train_return"] = self.ep_return
            self.obs, _ = self.env.reset()
            self._check_finite(self.obs, "reset()", env_step)
            self.ep_return, self.ep_length = 0.0, 0
        return transition, metrics

    def _check_finite(self, obs: np.ndarray, call: str, env_step: int) -> None:
        """Stop the run (exit 3, the last good checkpoint kept) at a NaN or infinite observation of the env."""
        if not np.isfinite(obs).all():
            raise DivergenceError(f"observation from {self._name()}'s {call}", env_step)

    @torch.no_grad()
    def evaluate(self, policy: Policy, episodes: int, env_step: int = 0) -> dict[str, float]:
        """Mean and std of the return of ``episodes`` episodes of ``policy`` (deterministic, usually), the
        evaluation of env step ``env_step`` (named if the env returns a non-finite observation)."""
        returns = []
        obs, _ = self.eval_env.reset(seed=self.seed + 1_000_000 + self.evals)
        for _ in range(episodes):
            total, done, t = 0.0, False, 0
            while not done:
                act = policy(self.tensor(obs)).cpu().numpy()
                obs, rew, term, trunc, _ = self.eval_env.step(self.scale(act))
                self._check_finite(obs, "step() in the evaluation", env_step)
                total, t = total + float(rew), t + 1
                done = term or trunc or t >= self.max_episode_steps
            returns.append(total)
            obs, _ = self.eval_env.reset()
        self.evals += 1
        return {"eval_return": float(np.mean(returns)), "eval_return_std": float(np.std(returns))}

    def inexact_note(self) -> str:
        """One line for the run's start-up notes when this env cannot be snapshotted ("" when it can)."""
        if self.exact:
            return ""
        held = ", ".join(non_plain_attributes(self.env)[:3]) or "its state"
        return (f"env {self._name()}: no snapshot backend ({held} is not plain data), so a resume restarts the "
                "interrupted episode from a fresh reset; buffers, networks and RNG streams still resume exactly")

    def _name(self) -> str:
        spec = self.env.spec
        return spec.id if spec is not None else type(self.env.unwrapped).__name__

    def state_dict(self) -> dict[str, Any]:
        return {"env": snapshot_env(self.env, exact=False), "obs": np.asarray(self.obs).copy(),
                "ep_return": self.ep_return, "ep_length": self.ep_length, "evals": self.evals}

    def load_state_dict(self, s: dict[str, Any]) -> None:
        restore_env(self.env, s["env"])
        self.obs, self.ep_return, self.ep_length, self.evals = s["obs"], s["ep_return"], s["ep_length"], s["evals"]
        if s["env"]["backend"] == RESTART.name:
            self.resume_note = (f"env {self._name()} cannot be snapshotted: the episode interrupted after "
                                f"{self.ep_length} steps (return {self.ep_return:.4g}) starts anew from a fresh reset")
            self.obs, _ = self.env.reset()  # from the restored np_random: the resumed run is reproducible
            self.ep_return, self.ep_length = 0.0, 0
