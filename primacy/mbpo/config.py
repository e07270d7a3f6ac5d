"""The config of an MBPO run: its components' configs composed, and MBPO's own settings.

Defaults follow the paper (Tables 6-7, Appendix B) and, where it is silent, the official
MBPO (REFERENCE.md §2). Deviations are named in the preset files.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from primacy.agents.behaviour import AgentResetParts, InitConfig, OffPolicySettings
from primacy.agents.sac import SACConfig
from primacy.data.replay_file import ReplayConfig
from primacy.envs.stepper import EvalConfig
from primacy.envs.user_termination import is_function_spec
from primacy.errors import ConfigError
from primacy.fields import at_least, in_range, need, setting
from primacy.mbpo.dynamics import DynamicsConfig
from primacy.mbpo.learned_termination import TERMINATION_LEARNED, TerminationConfig
from primacy.mbpo.rollout import RolloutConfig
from primacy.metrics.config import PlasticityDiagConfig
from primacy.nn.reset_config import SpecResetConfig
from primacy.run.config import RunConfig

__all__ = ["MBPOConfig", "MBPODiagConfig", "ModelResetConfig", "ResetTarget", "TERMINATION_AUTO",
           "TERMINATION_LEARNED", "TERMINATION_NEVER"]

TERMINATION_AUTO, TERMINATION_NEVER = "auto", "never"
"""``termination``'s names besides ``learned`` (``mbpo/learned_termination.py``); any other value is
``module:function`` (``envs/user_termination.py``)."""


class ResetTarget(str, Enum):
    none = "none"
    model = "model"  # the paper's world model reset
    agent = "agent"  # Nikishin et al. 2022: actor, critics, targets, temperature, optimizers


@dataclass(frozen=True)
class ModelResetConfig(SpecResetConfig, AgentResetParts):
    """Periodic resets (``reset.*``): the paper's world model resetting, or the agent reset.

    ``layers``, ``members``, ``alpha`` and ``optimizer`` (the :class:`ResetSpec`) say how the
    world model is reset; they are refused unless ``target=model`` (:class:`SpecResetConfig`).
    """

    target: ResetTarget = setting(ResetTarget.none, "what is reset: none | model | agent")
    interval: int = setting(20_000, "env steps between resets (paper: 2e4)")

    def __post_init__(self) -> None:
        super().__post_init__()
        self.check_agent_parts(self.target.value)


@dataclass(frozen=True)
class MBPODiagConfig(PlasticityDiagConfig):
    """Diagnostics logged after every model training (``diag.*``; Appendix A)."""

    model_error: bool = setting(True, "log MMSE and VME on recent and on uniformly drawn env transitions")
    reserved_buffer: str = setting(
        "", "replay.npz (or a run dir holding one) of another run of the same env: MMSE/VME on it too (Sec. 4.2)",
        run_path=True)
    reserved_last: int = setting(
        0, "draw the reserved transitions from that buffer's last N only (0: all): the near-optimal end of a run")

    def __post_init__(self) -> None:
        super().__post_init__()
        at_least("diag.reserved_last", self.reserved_last, 0)


@dataclass(frozen=True)
class MBPOConfig(OffPolicySettings):
    """MBPO with world model resetting (Algorithm 1)."""

    real_ratio: float = setting(0.05, "fraction of real env data in each SAC batch (official MBPO: 0.05)")
    termination: str = setting(TERMINATION_AUTO, "termination of model rollouts: auto (the built-in function of a "
                               "known env) | never | learned (a classifier trained with the model on the real "
                               "terminated flags, term.*) | module:function (your batched torch function of (obs, "
                               "act, next_obs) -> bool [N], checked on real transitions before the run starts)")
    term: TerminationConfig = field(default_factory=TerminationConfig)
    model: DynamicsConfig = field(default_factory=DynamicsConfig)
    rollout: RolloutConfig = field(default_factory=RolloutConfig)
    agent: SACConfig = field(default_factory=SACConfig)
    reset: ModelResetConfig = field(default_factory=ModelResetConfig)
    eval: EvalConfig = field(default_factory=EvalConfig)
    diag: MBPODiagConfig = field(default_factory=MBPODiagConfig)
    replay: ReplayConfig = field(default_factory=ReplayConfig)
    init: InitConfig = field(default_factory=InitConfig)
    run: RunConfig = field(default_factory=RunConfig)

    @property
    def rollout_interval(self) -> int:
        """Env steps between rollout events: each model training when coupled, else ``rollout.every``."""
        return self.model.interval if self.rollout.coupled else self.rollout.every

    def __post_init__(self) -> None:
        need(self.termination in (TERMINATION_AUTO, TERMINATION_NEVER, TERMINATION_LEARNED)
             or is_function_spec(self.termination),
             f"termination must be auto, never, learned or module:function (e.g. mytask.terms:done), "
             f"got {self.termination!r}")
        need(self.termination == TERMINATION_LEARNED or self.term == TerminationConfig(),
             "term.* configures termination=learned; pass termination=learned or drop the term.* settings")
        super().__post_init__()
        in_range("real_ratio", self.real_ratio, 0.0, 1.0)
        if self.reset.target is ResetTarget.model:
            try:
                self.reset.check(num_layers=len(self.model.hidden), num_members=self.model.members)
            except ValueError as exc:
                raise ConfigError(f"reset: {exc}") from None
