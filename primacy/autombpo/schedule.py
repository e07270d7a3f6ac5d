"""A controller-driven MBPO run: every ``autombpo.interval`` env steps the AutoMBPO controller
reads the state of training and moves the real ratio, agent UTD and rollout length.

:class:`AutoSchedule` is one checkpointed part of the MBPO run: the controller's weights (the
checkpoint's copy wins over the file on resume), the current settings, the controller's own
random stream (so measuring and deciding never draw from the run's training stream), the
actor snapshot of the last epoch start (for the policy shift) and the decision log, which the
controller training reads from ``autombpo_decisions.json`` (rewritten atomically with every
checkpoint, so after a crash it matches the checkpoint the run resumes from).
"""

from __future__ import annotations

import copy
import json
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
from primacy.run.rundir import RunDir
from primacy.run.schedule import Periodic

__all__ = ["DECISIONS_FILE", "SCHEDULE_METRICS", "AutoSchedule"]

DECISIONS_FILE = RunDir.declare("autombpo_decisions.json")
_STREAM_OFFSET = 271_828

SCHEDULE_METRICS = [
    Metric("autombpo_real_ratio", "real-data ratio set by the controller's last decision"),
    Metric("autombpo_agent_utd", "agent UTD set by the controller's last decision"),
    Metric("autombpo_rollout_length", "rollout length set by the controller's last decision"),
    Metric("autombpo_decisions", "controller decisions so far"),
    Metric("autombpo_model_loss", "state feature: last model holdout MSE (unscaled)"),
    Metric("autombpo_q_loss", "state feature: SAC critic loss on a batch mixed at the real ratio (unscaled)"),
    Metric("autombpo_policy_shift", "state feature: policy shift over the last epoch (unscaled)"),
    *[Metric(f"autombpo_state_{name}", f"controller input {i + 1}: {name.replace('_', ' ')}, scaled and clipped")
      for i, name in enumerate(STATE_NAMES)],
]


class AutoSchedule:
    """The controlled settings of one MBPO run and the decisions that move them.

    Args:
        cfg: the run's ``autombpo`` section.
        start: the first learning step (decisions at ``start``, ``start + interval``, …).
        epoch_length: env steps per epoch; the rollout length moves only at an epoch's first decision.
        initial: the settings before the first decision (the run's own real ratio, agent UTD
            and first rollout length), brought within bounds.
        bounds: limits of the settings.
        actor: the run's SAC actor (the policy shift compares it with its snapshot).
        seed: the run's seed (the controller's streams are offset from it).
        log: where :meth:`after_save` writes the decision log (``None``: nowhere).
    """

    def __init__(self, cfg: AutoMBPOConfig, start: int, epoch_length: int, initial: Knobs, bounds: KnobBounds,
                 actor: torch.nn.Module, seed: int, log: Path | None = None):
        file = read_controller(cfg.controller)
        self.cfg, self.bounds, self.horizon = cfg, bounds, file.horizon
        self.controller = file.build()
        self.due = Periodic(cfg.interval, start)
        self.epoch = Periodic(epoch_length, start)
        self.knobs = bounds.clamp(initial)
        self.actor = actor
        device = next(actor.parameters()).device
        self.gen = torch.Generator(device=device).manual_seed(seed + _STREAM_OFFSET)  # the measuring batch
        self.act_gen = torch.Generator().manual_seed(seed + _STREAM_OFFSET + 1)  # the controller's actions (CPU)
        self.old_actor: torch.nn.Module | None = None
        self.shift = 0.0
        self.log: list[dict[str, Any]] = []
        self.log_path = log

    def decide(self, step: int, run: Any, fresh: dict[str, Any]) -> dict[str, Any]:
        """One decision at env step ``step`` of the MBPO run ``run`` of one seed (its agent, buffers, mixer
        and latest metrics, ``fresh`` being this step's so far): measure the state, act, apply;
        returns the metrics of the decision."""
        agent, env_buffer, mixer, shell = run.learner.agent, run.learner.env_buffers[0], run.mixers[0], run.shells[0]
        first = self.epoch(step)
        if first:  # the policy shift is recomputed once per epoch, over the epoch just ended
            recent = env_buffer.recent(self.cfg.shift_window)
            if self.old_actor is not None:
                self.shift = policy_shift(self.old_actor, agent.actor, recent["obs"], recent["act"])
            self.old_actor = copy.deepcopy(agent.actor)
        mixer.real_ratio = self.knobs.real_ratio  # the Q-loss batch is mixed at the current ratio
        n = max(1, self.cfg.q_batch // mixer.batch_size)
        batch = {k: v.flatten(0, 1) for k, v in mixer(n, self.gen).items()}
        latest = {**shell.latest, **fresh}
        raw = {"progress": min(1.0, step / self.horizon), "model_loss": float(latest.get("model_holdout_mse", 0.0)),
               "q_loss": q_loss(agent, batch), "policy_shift": self.shift,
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
                "act_gen": self.act_gen.get_state(),
                "old_actor": None if self.old_actor is None else self.old_actor.state_dict(),
                "shift": self.shift, "log": json.dumps(self.log)}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.controller.load_state_dict(state["controller"])
        self.knobs = Knobs(**state["knobs"])
        self.gen.set_state(state["gen"].cpu())
        self.act_gen.set_state(state["act_gen"].cpu())
        self.shift = float(state["shift"])
        self.log = json.loads(state["log"])
        self.old_actor = None
        if state["old_actor"] is not None:
            self.old_actor = copy.deepcopy(self.actor)
            self.old_actor.load_state_dict(state["old_actor"])
