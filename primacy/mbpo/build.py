"""Building an MBPO run from its config, and the checkpoint that holds all of it.

:class:`MBPOParts` creates every component (envs, D_env, D_model, ensemble, SAC, RNGs,
logger) and declares, in :meth:`MBPOParts.state_dict`, everything a checkpoint holds so a
resumed run continues exactly as one never interrupted.
"""

from __future__ import annotations

import random
from pathlib import Path
from typing import Any

import numpy as np
import torch

from primacy.agents.sac import SAC
from primacy.config import MBPOConfig
from primacy.data.replay import ReplayBuffer
from primacy.envs import make_env, target_entropy, termination_fn
from primacy.mbpo.cadence import Cadence
from primacy.mbpo.dynamics import ProbabilisticEnsemble, make_optimizer
from primacy.mbpo.rollout import model_buffer_capacity
from primacy.run.checkpoint import load_checkpoint, save_checkpoint
from primacy.run.envstate import restore_env, snapshot_env
from primacy.run.logger import RunLogger, Stopwatch

__all__ = ["METRIC_COLUMNS", "MBPOParts", "resolve_device"]

METRIC_COLUMNS = [
    "env_step", "eval_return", "eval_return_std", "train_return", "wall_s",
    "model_train_loss", "model_holdout_mse", "model_epochs", "model_updates", "model_trainings",
    "model_mmse_recent", "model_vme_recent", "model_mmse_uniform", "model_vme_uniform",
    "model_dormant", "model_param_norm", "model_srank", "critic_dormant", "critic_param_norm", "critic_srank",
    "actor_dormant", "actor_param_norm", "actor_srank",
    "rollout_length", "rollout_mean_length", "rollout_buffer_size",
    "sac_critic_loss", "sac_actor_loss", "sac_alpha", "sac_entropy", "sac_q_mean", "sac_updates",
    "reset_count", "reset_events",
]  # fmt: skip

CHECKPOINT = "checkpoints/latest.pt"


def resolve_device(name: str) -> torch.device:
    """``auto`` → CUDA when available, else CPU; ``cuda`` without a GPU is an error."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise RuntimeError("device=cuda but no CUDA device is available")
    return torch.device(name)


class MBPOParts:
    """All components of one MBPO run (built from ``cfg``), plus checkpointing."""

    def __init__(self, cfg: MBPOConfig, run_dir: str | Path, resume: bool = False):
        self.cfg, self.run_dir = cfg, Path(run_dir)
        self.device = resolve_device(cfg.device)
        if cfg.run.threads > 0:
            torch.set_num_threads(cfg.run.threads)
        torch.set_flush_denormal(True)  # REFERENCE §5: denormals slow SAC ~12% once weights settle
        random.seed(cfg.seed)
        np.random.seed(cfg.seed)
        torch.manual_seed(cfg.seed)
        self.gen = torch.Generator(device=self.device).manual_seed(cfg.seed)
        self.env = make_env(cfg.env, seed=cfg.seed)
        self.eval_env = make_env(cfg.env, seed=cfg.seed + 1)
        self.obs, _ = self.env.reset(seed=cfg.seed)
        self.obs_dim = self.env.observation_space.shape[0]
        self.act_dim = self.env.action_space.shape[0]
        low, high = self.env.action_space.low, self.env.action_space.high
        self._act_mid, self._act_half = (high + low) / 2.0, (high - low) / 2.0
        self.term_fn = termination_fn("never" if cfg.termination == "never" else cfg.env)
        self.cadence = Cadence.from_config(cfg)
        self.env_buffer = ReplayBuffer(self.obs_dim, self.act_dim, cfg.total_steps, self.device)
        cap = model_buffer_capacity(cfg.rollout.max_length, cfg.rollout, self.cadence.rollout)
        self.model_buffer = ReplayBuffer(self.obs_dim, self.act_dim, cap, self.device)
        self.model = ProbabilisticEnsemble(self.obs_dim, self.act_dim, cfg.model).to(self.device)
        self.model_optim = make_optimizer(self.model, cfg.model)
        ent = cfg.agent.target_entropy
        ent = target_entropy(cfg.env, self.act_dim) if ent is None else ent
        self.agent = SAC(self.obs_dim, self.act_dim, cfg.agent, target_entropy=ent, device=self.device)
        self.step = self.evals = self.reset_count = self.model_trainings = self.agent_updates = 0
        self.ep_return, self.ep_length = 0.0, 0
        self.model_stale = False
        self.stats: dict[str, float] = {}
        self.last_agent_stats: dict[str, Any] = {}
        self.pending_events: list[str] = []
        wall = 0.0
        if resume:
            wall = self.load(self.run_dir / CHECKPOINT)
        self.clock = Stopwatch(wall)
        self.log = RunLogger(self.run_dir, METRIC_COLUMNS, cfg.total_steps, self.step,
                             tensorboard=cfg.run.tensorboard, progress=cfg.run.progress)

    def scale_action(self, act: np.ndarray) -> np.ndarray:
        """Map a policy action in [-1, 1] to the env's bounds."""
        return self._act_mid + self._act_half * np.clip(act, -1.0, 1.0)

    # ------------------------------------------------------------------ checkpoint
    def state_dict(self) -> dict[str, Any]:
        """Everything a resume needs, declared in one place."""
        return {
            "counters": {k: getattr(self, k) for k in (
                "step", "evals", "reset_count", "model_trainings", "agent_updates",
                "ep_return", "ep_length", "model_stale")},
            "stats": dict(self.stats),
            "last_agent_stats": {k: v.detach().cpu() for k, v in self.last_agent_stats.items()},
            "pending_events": list(self.pending_events),
            "wall_s": self.clock(),
            "model": self.model.state_dict(),
            "model_optim": self.model_optim.state_dict(),
            "agent": self.agent.state_dict(),
            "env_buffer": self.env_buffer.state_dict(),
            "model_buffer": self.model_buffer.state_dict(),
            "env": snapshot_env(self.env),
            "obs": np.asarray(self.obs).copy(),
            "rng": {
                "generator": self.gen.get_state(),
                "torch": torch.get_rng_state(),
                "cuda": torch.cuda.get_rng_state_all() if torch.cuda.is_available() else [],
                "numpy": np.random.get_state(),
                "python": random.getstate(),
            },
        }

    def save(self) -> None:
        save_checkpoint(self.run_dir / CHECKPOINT, self.state_dict())

    def load(self, path: Path) -> float:
        """Restore from a checkpoint; returns the wall-clock seconds already spent."""
        s = load_checkpoint(path, map_location=self.device)
        for k, v in s["counters"].items():
            setattr(self, k, v)
        self.stats, self.pending_events = dict(s["stats"]), list(s["pending_events"])
        self.last_agent_stats = {k: v.to(self.device) for k, v in s["last_agent_stats"].items()}
        self.model.load_state_dict(s["model"])
        self.model_optim.load_state_dict(s["model_optim"])
        self.agent.load_state_dict(s["agent"])
        self.env_buffer.load_state_dict(s["env_buffer"])
        self.model_buffer.load_state_dict(s["model_buffer"])
        restore_env(self.env, s["env"])
        self.obs = s["obs"]
        rng = s["rng"]
        self.gen.set_state(rng["generator"].cpu())
        torch.set_rng_state(rng["torch"].cpu())
        if rng["cuda"]:
            torch.cuda.set_rng_state_all([t.cpu() for t in rng["cuda"]])
        np.random.set_state(rng["numpy"])
        random.setstate(rng["python"])
        return float(s["wall_s"])
