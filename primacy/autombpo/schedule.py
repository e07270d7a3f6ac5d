"""A controller-driven MBPO run: every ``autombpo.interval`` env steps the AutoMBPO controller
reads the state of training and moves the real ratio, agent UTD and rollout length.

As the original code (apexrl/autombpo ``mbpo.py``, read for facts) measures the state:

- progress: env steps since the warm-up over this run's own steps after it (the original's
  ``epoch / n_epochs``, counted within the epoch), 0 at the first decision, 1 at the run's end;
- the critic loss: on 100,000 transitions mixed at the current real ratio (``int(N · ratio)``
  real, the rest from D_model), or on one SAC batch of real ones while D_model is empty;
- the policy shift: recomputed at each epoch's first decision over the newest ``5 · epoch``
  real transitions (``autombpo.shift_window``), against the log-probabilities stored when their actions were collected
  (the learner records them for a controller-driven run; the warm-up's uniform actions are
  stored as the original's uniform policy gives them, ``log(1/2)``).

:class:`AutoSchedule` is one checkpointed part of the MBPO run: the controller's weights (the
checkpoint's copy wins over the file on resume), the current settings, the controller's own
random streams (so measuring and deciding never draw from the run's streams or the global
RNG), the last policy shift and the decision log, which the controller training reads from
``autombpo_decisions.json`` (rewritten atomically with every checkpoint, so after a crash it
matches the checkpoint the run resumes from).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path
from typing import Any

import torch

from primacy.autombpo.config import AutoMBPOConfig
from primacy.autombpo.controller_file import read_controller
from primacy.autombpo.knobs import HEADS, KnobBounds, Knobs, apply_actions
from primacy.autombpo.measures import policy_shift, q_loss
from primacy.autombpo.state import STATE_NAMES, state_vector
from primacy.run.checkpoint import atomic_write_text
from primacy.run.metrics import Metric
from primacy.run.schedule import Periodic

__all__ = ["DECISIONS_FILE", "SCHEDULE_METRICS", "UNIFORM_LOG_PROB", "AutoSchedule", "q_loss_batch"]

DECISIONS_FILE = "autombpo_decisions.json"
_STREAM_OFFSET = 271_828
UNIFORM_LOG_PROB = math.log(0.5)
"""The log-density the original stores for a warm-up action: its uniform policy's ``log(1 / (high − low))``
on [−1, 1], one value whatever the action width."""

SCHEDULE_METRICS = [
    Metric("autombpo_real_ratio", "real-data ratio set by the controller's last decision"),
    Metric("autombpo_agent_utd", "agent UTD set by the controller's last decision"),
    Metric("autombpo_rollout_length", "rollout length set by the controller's last decision"),
    Metric("autombpo_decisions", "controller decisions so far"),
    Metric("autombpo_model_loss", "state feature: last model holdout MSE (unscaled)"),
    Metric("autombpo_q_loss", "state feature: SAC critic loss on a batch mixed at the real ratio (unscaled)"),
    Metric("autombpo_policy_shift", "state feature: policy shift at the epoch's first decision (unscaled)"),
    *[Metric(f"autombpo_state_{name}", f"controller input {i + 1}: {name.replace('_', ' ')}, scaled and clipped")
      for i, name in enumerate(STATE_NAMES)],
]


class AutoSchedule:
    """The controlled settings of one MBPO run and the decisions that move them.

    Args:
        cfg: the run's ``autombpo`` section.
        start: the first learning step (decisions at ``start``, ``start + interval``, …).
        budget: the run's env steps (``total_steps``); progress runs from ``start`` to it.
        epoch_length: env steps per epoch; the rollout length moves, and the policy shift is
            measured, only at an epoch's first decision.
        initial: the settings before the first decision, brought within bounds.
        bounds: limits of the settings.
        seed: the run's seed (the controller's streams are offset from it).
        device: where the measuring batch is drawn.
        log: where :meth:`after_save` writes the decision log (``None``: nowhere).
    """

    def __init__(self, cfg: AutoMBPOConfig, start: int, budget: int, epoch_length: int, initial: Knobs,
                 bounds: KnobBounds, seed: int, device: torch.device | str = "cpu", log: Path | None = None):
        file = read_controller(cfg.controller)
        self.cfg, self.bounds, self.horizon = cfg, bounds, file.horizon
        self.start, self.budget, self.epoch_length = start, budget, epoch_length
        self.controller = file.build()
        self.due = Periodic(cfg.interval, start)
        self.epoch = Periodic(epoch_length, start)
        self.knobs = bounds.clamp(initial)
        self.gen = torch.Generator(device=device).manual_seed(seed + _STREAM_OFFSET)  # the measuring batch
        self.act_gen = torch.Generator().manual_seed(seed + _STREAM_OFFSET + 1)  # the controller's actions (CPU)
        self.shift = 0.0
        self.log: list[dict[str, Any]] = []
        self.log_path = log

    def progress(self, step: int) -> float:
        """Env steps since the warm-up over the run's steps after it (the original's training percentile)."""
        return min(1.0, max(0.0, (step - self.start) / max(1, self.budget - self.start)))

    def decide(self, step: int, run: Any, fresh: dict[str, Any]) -> dict[str, Any]:
        """One decision at env step ``step`` of the MBPO run ``run`` of one seed (its agent, buffers and latest
        metrics, ``fresh`` being this step's so far): measure the state, act, apply; returns the metrics
        of the decision."""
        learner, shell = run.learner, run.shells[0]
        agent, env_buffer = learner.agent, learner.env_buffers[0]
        first = self.epoch(step)
        if first:  # the original measures the policy shift at an epoch's first decision only
            n = self.cfg.shift_window
            recent = env_buffer.recent(n)
            self.shift = policy_shift(learner.action_log_probs[0].recent(n), agent.actor, recent["obs"],
                                      recent["act"])
        batch = q_loss_batch(env_buffer, run.model_buffers[0], self.knobs.real_ratio, self.cfg.q_batch,
                             self.bounds.batch_size, self.gen)
        latest = {**shell.latest, **fresh}
        raw = {"progress": self.progress(step), "model_loss": float(latest.get("model_holdout_mse", 0.0)),
               "q_loss": q_loss(agent, batch, self.gen), "policy_shift": self.shift,
               "eval_return": float(latest.get("eval_return", 0.0))}
        state = state_vector(**raw, knobs=self.knobs, bounds=self.bounds, scales=self.cfg.scales)
        actions, logp = self.controller.act(state, self.act_gen, self.cfg.epsilon, self.cfg.sample)
        before = self.knobs
        self.knobs = apply_actions(before, actions, self.bounds, first_of_epoch=first)
        self.log.append({"step": step, "state": state.tolist(), "raw": raw, "before": asdict(before),
                         "actions": [actions[h] for h in HEADS], "logp": [logp[h] for h in HEADS],
                         "epsilon": self.cfg.epsilon, "first_of_epoch": first})
        out = {"autombpo_real_ratio": self.knobs.real_ratio, "autombpo_agent_utd": self.knobs.agent_utd,
               "autombpo_rollout_length": self.knobs.rollout_length, "autombpo_decisions": len(self.log),
               "autombpo_model_loss": raw["model_loss"], "autombpo_q_loss": raw["q_loss"],
               "autombpo_policy_shift": raw["policy_shift"],
               **{f"autombpo_state_{n}": float(v) for n, v in zip(STATE_NAMES, state.tolist(), strict=True)}}
        shell.scalars(out)  # every decision in TensorBoard; metrics.csv keeps the newest at each row
        return out

    def after_save(self) -> None:
        """Beside each checkpoint of the run: the decision log, so it matches the checkpoint."""
        if self.log_path is not None:
            self.write_log(self.log_path)

    def write_log(self, path: Any) -> None:
        """The decision log as JSON (atomic), with the controller's horizon and bounds."""
        atomic_write_text(path, json.dumps({"horizon": self.horizon, "bounds": asdict(self.bounds),
                                            "decisions": self.log}))

    # ------------------------------------------------------------------ checkpoint
    def state_dict(self) -> dict[str, Any]:
        return {"controller": self.controller.state_dict(), "knobs": asdict(self.knobs), "gen": self.gen.get_state(),
                "act_gen": self.act_gen.get_state(), "shift": self.shift, "log": json.dumps(self.log)}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.controller.load_state_dict(state["controller"])
        self.knobs = Knobs(**state["knobs"])
        self.gen.set_state(state["gen"].cpu())
        self.act_gen.set_state(state["act_gen"].cpu())
        self.shift = float(state["shift"])
        self.log = json.loads(state["log"])


def q_loss_batch(env_buffer: Any, model_buffer: Any, real_ratio: float, size: int, empty_size: int,
                 generator: torch.Generator) -> dict[str, torch.Tensor]:
    """The critic-loss batch as the original draws it: ``int(size · real_ratio)`` real transitions and the
    rest from D_model, or ``empty_size`` real ones while D_model is empty."""
    if len(model_buffer) == 0:
        return env_buffer.sample(empty_size, generator)
    n_real = int(size * real_ratio)
    real, model = env_buffer.sample(n_real, generator), model_buffer.sample(size - n_real, generator)
    return {k: torch.cat([real[k], model[k]]) for k in real}
