"""The behaviour of an off-policy agent in the env: warm-up, a saved policy's start, then the agent.

At env step ``t`` (0-based: the action of the ``t+1``-th step) the action is:

- the saved policy's (``init.policy``, sampled or its mean) while ``t < init.steps``
  (the paper's Fig. 4 left: D_env pre-initialised by a policy of another run);
- uniform in ``[-1, 1]`` during the rest of the warm-up (``t < warmup_steps``);
- the agent's sample afterwards.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import torch

from primacy.agents.policy_file import load_policy
from primacy.agents.sac import AgentReset
from primacy.fields import at_least, need, positive, setting
from primacy.run.config import RunSettings

__all__ = ["AGENT_ARTIFACTS", "AgentResetParts", "Behaviour", "InitConfig", "OffPolicySettings"]

AGENT_ARTIFACTS = ("primacy.agents.policy_file:POLICY_FILE", "primacy.data.replay_file:REPLAY_FILE")
"""What a run of an off-policy agent leaves beside the generic files: its actor and its D_env (registry
entries list it in ``Algorithm.artifacts``)."""


@dataclass(frozen=True)
class AgentResetParts:
    """The ``reset.agent_parts`` setting of an off-policy agent's reset config (MBPO's, SAC alone's)."""

    agent_parts: AgentReset = setting(AgentReset.all, "what reset.target=agent re-draws: all (actor, critics, "
                                                      "targets, temperature, optimizers: Nikishin et al. 2022) | "
                                                      "networks (actor, critics, targets only: the paper's code)")

    def check_agent_parts(self, target: str) -> None:
        """``agent_parts`` other than ``all`` is refused unless ``target`` is ``agent``."""
        object.__setattr__(self, "agent_parts", AgentReset(self.agent_parts))
        need(self.agent_parts is AgentReset.all or target == "agent",
             f"reset.agent_parts applies to reset.target=agent only (reset.target={target})")


@dataclass(frozen=True)
class InitConfig:
    """Pre-initialised env buffer (``init.*``; the paper's Fig. 4 left)."""

    policy: str = setting("", "policy.pt (or a run dir holding one): its actions fill the first init.steps env steps",
                          run_path=True)
    steps: int = setting(0, "env steps taken with init.policy instead of random actions; 0 = warmup_steps")
    deterministic: bool = setting(False, "act with the policy's mean instead of sampling")

    def __post_init__(self) -> None:
        at_least("init.steps", self.steps, 0)
        need(self.steps == 0 or bool(self.policy), "init.steps needs init.policy=RUN_DIR (the saved policy)")


@dataclass(frozen=True)
class OffPolicySettings(RunSettings):
    """The top of the config of a SAC-based run (MBPO, SAC alone)."""

    warmup_steps: int = setting(5000, "random-action env steps before learning (official MBPO: 5000)")
    max_episode_steps: int = setting(1000, "time limit of training and evaluation episodes")
    cuda_graphs: bool = setting(
        False, "on CUDA, replay each env step's SAC updates and each model minibatch step from a CUDA graph")

    def __post_init__(self) -> None:
        super().__post_init__()
        at_least("warmup_steps", self.warmup_steps, 0)
        positive("max_episode_steps", self.max_episode_steps)


class Behaviour:
    """Chooses each env step's action (see the module docstring).

    Args:
        act_dim: action width.
        warmup_steps: steps of random (or saved-policy) actions.
        init: the saved policy settings; its policy is checked against ``env`` and ``dims``.
        generator: draws the warm-up's uniform actions.
    """

    def __init__(self, act_dim: int, warmup_steps: int, init: InitConfig, env: str, dims: tuple[int, int],
                 generator: torch.Generator):
        self.act_dim, self.warmup_steps, self.gen = act_dim, warmup_steps, generator
        self.init_policy = load_policy(init.policy, env, dims, generator.device) if init.policy else None
        self.init_steps = (init.steps or warmup_steps) if init.policy else 0
        self.deterministic = init.deterministic

    def uses_agent(self, step: int) -> bool:
        """Whether the agent acts at 0-based env step ``step`` (past the warm-up and the saved policy's steps)."""
        return step >= max(self.init_steps, self.warmup_steps)

    def __call__(self, step: int) -> Any:
        """The policy acting at 0-based env step ``step`` before the agent does (:meth:`uses_agent`):
        ``obs [o] -> action [a]``."""
        if step < self.init_steps:
            return lambda obs: self.init_policy.act(obs, deterministic=self.deterministic)
        if step < self.warmup_steps:
            return lambda obs: torch.rand(self.act_dim, generator=self.gen, device=self.gen.device) * 2 - 1
        raise ValueError(f"the agent acts at env step {step} (past the warm-up and the saved policy's steps)")
