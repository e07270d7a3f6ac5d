"""The config of a model-free SAC run (the paper's Sec. 3, Fig. 2 baseline)."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from primacy.agents.behaviour import AgentResetParts, InitConfig, OffPolicySettings
from primacy.agents.sac import SACConfig
from primacy.data.replay_file import ReplayConfig
from primacy.envs.stepper import EvalConfig
from primacy.fields import setting
from primacy.metrics.config import PlasticityDiagConfig
from primacy.nn.reset_config import ResetConfig
from primacy.run.config import RunConfig

__all__ = ["AgentResetConfig", "AgentResetTarget", "SACRunConfig"]


class AgentResetTarget(str, Enum):
    none = "none"
    agent = "agent"


@dataclass(frozen=True)
class AgentResetConfig(ResetConfig, AgentResetParts):
    """Periodic full agent resets of model-free SAC (``reset.*``; Nikishin et al. 2022).

    The reset is always the whole agent, so there are no ``reset.layers``-style knobs (those of
    MBPO and Dreamer apply to ``reset.target=model``, which SAC alone has not).
    """

    target: AgentResetTarget = setting(
        AgentResetTarget.none, "what is reset: none | agent (reset.agent_parts: which parts)")
    interval: int = setting(100_000, "env steps between resets (paper Fig. 2 SAC: 1e5)")

    def __post_init__(self) -> None:
        super().__post_init__()
        self.check_agent_parts(self.target.value)


def _sac_alone() -> SACConfig:
    return SACConfig(utd=32)


@dataclass(frozen=True)
class SACRunConfig(OffPolicySettings):
    """SAC alone with high UTD and agent resets: the model-free baseline (paper Sec. 3, Fig. 2).

    Defaults follow the paper's SAC (after Nikishin et al. 2022): agent UTD 32, a full agent
    reset every 1e5 env steps when ``reset.target=agent``, 400k env steps (Hopper), so no env
    needs a preset. Deviation from the paper: gymnasium -v5 instead of -v2 (mujoco-py is gone).
    """

    total_steps: int = setting(400_000, "env steps of the run (paper Fig. 2: SAC on Hopper 400k)")
    agent: SACConfig = field(default_factory=_sac_alone)
    reset: AgentResetConfig = field(default_factory=AgentResetConfig)
    eval: EvalConfig = field(default_factory=EvalConfig)
    diag: PlasticityDiagConfig = field(default_factory=PlasticityDiagConfig)
    replay: ReplayConfig = field(default_factory=ReplayConfig)
    init: InitConfig = field(default_factory=InitConfig)
    run: RunConfig = field(default_factory=RunConfig)
