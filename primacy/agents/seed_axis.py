"""The SAC part of a seed axis (issue 12): S seeds' agents as one seed-axis SAC, for SAC alone and MBPO.

Each seed keeps its :class:`~primacy.agents.offpolicy.OffPolicyLearner` (env, D_env, generators,
counters, and a one-agent SAC built as a single run builds it, so its initial weights are the
single run's). :class:`AgentSeedAxis` stacks those agents into one ``SAC(seeds=S)`` that does the
acting and learning: one batched forward acts for all seeds past the warm-up, and each UTD update
is one batched step on every seed's own batches (drawn with the seed's own generator, as a single
run draws them). The one-agent SACs stay each seed's checkpointed and evaluated part: :meth:`copy_out`
gives them their slices (``agents/seed_states.py``) before every evaluation, checkpoint, model
training and rollout, and :meth:`stack` takes them back after a resume or a reset.

What differs from S single runs: the policy's Gaussian noise (acting and in the updates) is drawn
for all seeds at once from the process's torch stream (which every member's checkpoint carries),
and batched matmuls round differently.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import torch

from primacy.agents.offpolicy import OffPolicyLearner
from primacy.agents.sac import SAC
from primacy.agents.seed_states import seed_state, stacked_state

__all__ = ["AgentSeedAxis"]

Batches = Callable[[int, torch.Generator], dict[str, torch.Tensor]]


class AgentSeedAxis:
    """One seed-axis SAC over the seeds' learners (see the module docstring)."""

    def __init__(self, learners: list[OffPolicyLearner], cfg: Any):
        self.learners, self.cfg = learners, cfg
        one = learners[0]
        self.agent = SAC(one.obs_dim, one.act_dim, cfg.agent, target_entropy=one.agent.target_entropy,
                         device=one.shell.device, seeds=len(learners), graphs=cfg.cuda_graphs)

    def stack(self) -> None:
        """Take every seed's one-agent SAC into the seed axis (after a resume or a reset)."""
        self.agent.load_state_dict(stacked_state([lr.agent.state_dict() for lr in self.learners]))

    def copy_out(self) -> None:
        """Give each seed's one-agent SAC its slice of the seed axis."""
        state = self.agent.state_dict()
        for s, learner in enumerate(self.learners):
            learner.agent.load_state_dict(seed_state(state, s))

    def env_steps(self, step: int) -> list[dict[str, Any]]:
        """One env step of every seed; past the warm-up one batched forward gives all seeds' actions."""
        if not all(lr.behaviour.uses_agent(step) for lr in self.learners):
            return [lr.env_step() for lr in self.learners]
        obs = torch.stack([lr.stepper.tensor(lr.stepper.obs) for lr in self.learners])
        actions = self.agent.act(obs)  # [S, a]
        return [lr.env_step(lambda _, a=actions[s]: a) for s, lr in enumerate(self.learners)]

    def update(self, n: int, batches: list[Batches] | None = None) -> list[dict[str, Any]]:
        """``n`` batched SAC updates; seed ``s`` learns on ``batches[s](n, its generator)`` (default:
        uniform D_env batches), each ``[n, B, ...]``."""
        if n <= 0:
            return [{} for _ in self.learners]
        b = self.cfg.agent.batch_size
        if batches is None:
            draws = [{k: v.unflatten(0, (n, b)) for k, v in lr.env_buffer.sample(n * b, lr.gen).items()}
                     for lr in self.learners]
        else:
            draws = [draw(n, lr.gen) for draw, lr in zip(batches, self.learners, strict=True)]
        batch = {k: torch.stack([d[k] for d in draws], 1).contiguous() for k in draws[0]}  # [n, S, B, ...]
        out = self.agent.updates(batch)
        metrics = []
        for s, lr in enumerate(self.learners):
            lr.counters.updates += n
            metrics.append({**{f"sac_{k}": v[s] for k, v in out.items()}, "sac_updates": lr.counters.updates})
        return metrics

    def reset_agents(self) -> list[dict[str, Any]]:
        """Each seed's agent reset, drawn with its own generator as a single run draws it, then stacked."""
        metrics = [lr.reset_agent() for lr in self.learners]
        self.stack()
        return metrics
