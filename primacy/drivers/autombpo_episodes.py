"""What one MBPO run of a controller-training stage teaches the controller (Lai et al. 2021).

The reward comes once per evaluation after the warm-up: ``(eval return − baseline return at
that env step) / reward_scale``, the baseline being a vanilla MBPO run's evaluation curve on
the same task (interpolated linearly between its evaluation steps). Every decision's
advantage is its undiscounted reward-to-go: the sum of the rewards of the evaluations after it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from primacy.autombpo.knobs import HEADS, KnobBounds
from primacy.autombpo.schedule import DECISIONS_FILE
from primacy.errors import ConfigError, RunError
from primacy.run.logger import read_metrics
from primacy.run.rundir import RunDir

__all__ = ["Curve", "Episode", "baseline_curve", "read_episode"]


@dataclass(frozen=True)
class Curve:
    """Evaluation returns at env steps (increasing)."""

    steps: np.ndarray
    returns: np.ndarray

    def at(self, steps: np.ndarray) -> np.ndarray:
        return np.interp(steps, self.steps, self.returns)


def _curve(rows: list[dict[str, str]]) -> Curve:
    rows = [r for r in rows if r.get("eval_return") not in (None, "")]
    steps = np.array([float(r["env_step"]) for r in rows])
    returns = np.array([float(r["eval_return"]) for r in rows])
    return Curve(steps, returns)


def baseline_curve(run_dir: str | Path, env: str, until: int) -> Curve:
    """The evaluation curve of the MBPO run in ``run_dir``; :class:`ConfigError` unless it is an
    MBPO run on ``env`` whose evaluations reach env step ``until``."""
    rd = RunDir(Path(run_dir).expanduser())
    if not rd.file(RunDir.METRICS).exists():
        raise ConfigError(f"baseline={run_dir}: no metrics.csv there (give the run dir of a finished MBPO run)")
    algo, cfg = rd.read_meta()["algo"], rd.read_config()
    if algo != "mbpo" or cfg.get("env") != env:
        raise ConfigError(f"baseline={run_dir} is a {algo} run on {cfg.get('env')}; it must be an MBPO run on {env}")
    curve = _curve(read_metrics(rd.file(RunDir.METRICS)))
    if curve.steps.size == 0 or curve.steps[-1] < until:
        last = int(curve.steps[-1]) if curve.steps.size else 0
        raise ConfigError(f"baseline={run_dir} evaluates up to env step {last:,}; the training runs need {until:,}")
    return curve


@dataclass(frozen=True)
class Episode:
    """One finished run of a stage: its decisions and the rewards that followed them."""

    states: torch.Tensor  # [D, 8]
    actions: torch.Tensor  # [D, 3] long
    logp: torch.Tensor  # [D, 3] behaviour log-probabilities
    advantages: torch.Tensor  # [D] reward-to-go
    score: float  # sum of the run's rewards
    final_return: float
    final_settings: dict[str, float]  # the controlled settings at the run's last row
    movable: tuple[str, ...] = HEADS  # the heads whose setting has more than one allowed value


def read_episode(run_dir: Path, baseline: Curve, warmup: int, reward_scale: float) -> Episode:
    """The decisions of a finished controller-driven run and their reward-to-go."""
    log_path = run_dir / DECISIONS_FILE
    if not log_path.exists():
        raise RunError(f"{run_dir} has no {DECISIONS_FILE}: not a controller-driven MBPO run")
    log = json.loads(log_path.read_text())
    decisions, bounds = log["decisions"], KnobBounds(**log["bounds"])
    rows = read_metrics(run_dir / RunDir.METRICS)
    curve = _curve(rows)
    after = curve.steps > warmup
    steps, rewards = curve.steps[after], (curve.returns[after] - baseline.at(curve.steps[after])) / reward_scale
    if not decisions or steps.size == 0:
        raise RunError(f"{run_dir}: no decisions or no evaluation after the warm-up; lengthen the runs (epochs)")
    # reward-to-go of the decision at step t: the rewards of the evaluations at steps > t
    tail = np.concatenate([np.cumsum(rewards[::-1])[::-1], [0.0]])
    at = np.searchsorted(steps, [d["step"] for d in decisions], side="right")
    return Episode(states=torch.tensor([d["state"] for d in decisions], dtype=torch.float32),
                   actions=torch.tensor([d["actions"] for d in decisions], dtype=torch.long),
                   logp=torch.tensor([d["logp"] for d in decisions], dtype=torch.float32),
                   advantages=torch.tensor(tail[at], dtype=torch.float32),
                   score=float(rewards.sum()), final_return=float(curve.returns[-1]),
                   final_settings={h: float(rows[-1].get(f"autombpo_{h}") or "nan") for h in HEADS},
                   movable=bounds.movable)
