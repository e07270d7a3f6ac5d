"""DreamerV2's settings (``primacy train dreamer``): world model, behaviour, envs, reset.

Defaults follow the paper's Table 8 where it speaks (RSSM deter 600, batch 50, learning
rates 2e-4 / 4e-5 / 1e-4, Adam) and official DreamerV2 elsewhere (``REFERENCE.md`` §3,
3b); the domain presets (``presets/dreamer/dmc.yaml``, ``atari.yaml``) set the
per-domain values and name where they differ from the official code.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from primacy.data.sequence import SequenceReplayConfig
from primacy.envs.atari import AtariConfig
from primacy.envs.dmc import DMCConfig
from primacy.envs.stepper import EvalConfig
from primacy.fields import at_least, in_range, need, positive, setting
from primacy.nn.ensemble import PRECISION_HELP, Precision
from primacy.nn.reset_config import SpecResetConfig
from primacy.run.config import RunConfig, RunSettings
from primacy.run.schedule import ResetUnit

__all__ = ["ActorGrad", "AtariConfig", "BehaviourConfig", "DMCConfig", "DreamerConfig", "DreamerEvalConfig",
           "DreamerResetConfig", "DreamerResetTarget", "ObsKind", "ResetUnit", "RewardTransform", "WorldModelConfig"]


class ObsKind(str, Enum):
    pixels = "pixels"  # 64×64 images (the paper)
    state = "state"  # DMC's state vectors (cheap tests and smoke runs); a gym/ env's flat Box observation
    render = "render"  # a gym/ env's rendered rgb_array frames at 64×64


class ActorGrad(str, Enum):
    auto = "auto"  # reinforce for discrete actions, dynamics for continuous (DreamerV2)
    reinforce = "reinforce"
    dynamics = "dynamics"


class RewardTransform(str, Enum):
    identity = "identity"
    tanh = "tanh"  # DreamerV2 Atari (clip_rewards: tanh)


class DreamerResetTarget(str, Enum):
    none = "none"
    model = "model"  # the transition predictor's layers (reset.layers), in the world model


@dataclass(frozen=True)
class WorldModelConfig:
    """Encoder, RSSM, decoder and heads, and their optimiser (``model.*``)."""

    deter: int = setting(600, "GRU state size (paper Table 8: 600; official DMC 200: overlay=official_dmc)")
    hidden: int = setting(600, "hidden width of the RSSM's input, prior and posterior layers")
    stoch: int = setting(32, "categorical latents")
    classes: int = setting(32, "classes per latent")
    predictor_layers: int = setting(1, "hidden layers of the transition predictor (paper text: 1; its cited code: 2)")
    depth: int = setting(48, "channels of the first conv layer (×1, 2, 4, 8)")
    mlp_layers: int = setting(4, "hidden layers of the reward and discount heads")
    mlp_units: int = setting(400, "units of those layers")
    kl_balance: float = setting(0.8, "weight of the prior's KL term (KL balancing; DreamerV2 0.8)")
    kl_free: float = setting(0.0, "free nats of each KL term (DreamerV2: DMC 1.0, Atari 0)")
    kl_scale: float = setting(1.0, "KL loss scale (DreamerV2: DMC 1.0, Atari 0.1)")
    discount_head: bool = setting(True, "learn episode ends (DreamerV2: Atari yes, DMC no)")
    discount_scale: float = setting(5.0, "loss scale of the discount head (DreamerV2 Atari: 5)")
    lr: float = setting(2e-4, "Adam learning rate (paper Table 8: 2e-4)")
    eps: float = setting(1e-5, "Adam epsilon (DreamerV2)")
    clip: float = setting(100.0, "gradient norm clip (DreamerV2)")
    weight_decay: float = setting(1e-6, "decay of every parameter before each step, p *= 1 - wd (DreamerV2)")
    precision: Precision = setting(Precision.fp32, PRECISION_HELP)
    channels_last: bool = setting(True, "channels-last convolutions on CUDA (no effect on the CPU)")

    def __post_init__(self) -> None:
        for name in ("deter", "hidden", "stoch", "classes", "predictor_layers", "depth", "mlp_layers", "mlp_units"):
            positive(f"model.{name}", getattr(self, name))
        in_range("model.kl_balance", self.kl_balance, 0.0, 1.0)
        for name in ("kl_free", "kl_scale", "discount_scale", "weight_decay"):
            at_least(f"model.{name}", getattr(self, name), 0.0)
        positive("model.lr", self.lr)
        positive("model.eps", self.eps)
        positive("model.clip", self.clip)

    @property
    def feat_dim(self) -> int:
        return self.stoch * self.classes + self.deter


@dataclass(frozen=True)
class BehaviourConfig:
    """Actor-critic learning in imagination (``behaviour.*``)."""

    horizon: int = setting(15, "imagination horizon H")
    discount: float = setting(0.99, "discount γ (DreamerV2: DMC 0.99, Atari 0.999)")
    lam: float = setting(0.95, "λ of the λ-returns")
    layers: int = setting(4, "hidden layers of actor and critic")
    units: int = setting(400, "units of those layers")
    actor_lr: float = setting(4e-5, "actor learning rate (paper Table 8: 4e-5)")
    critic_lr: float = setting(1e-4, "critic learning rate (paper Table 8: 1e-4)")
    eps: float = setting(1e-5, "Adam epsilon")
    clip: float = setting(100.0, "gradient norm clip")
    weight_decay: float = setting(1e-6, "decay of every actor and critic parameter before each step (DreamerV2)")
    actor_grad: ActorGrad = setting(ActorGrad.auto, "auto (reinforce: discrete, dynamics: continuous) | reinforce | "
                                                    "dynamics")
    entropy: float = setting(1e-4, "actor entropy bonus (DreamerV2: DMC 1e-4, Atari 1e-3)")
    min_std: float = setting(0.1, "lowest std of the continuous actor")
    slow_every: int = setting(100, "updates between copies of the critic into the slow target critic")
    precision: Precision = setting(Precision.fp32, PRECISION_HELP)

    def __post_init__(self) -> None:
        positive("behaviour.horizon", self.horizon)
        in_range("behaviour.discount", self.discount, 0.0, 1.0)
        in_range("behaviour.lam", self.lam, 0.0, 1.0)
        for name in ("layers", "units", "slow_every"):
            positive(f"behaviour.{name}", getattr(self, name))
        for name in ("actor_lr", "critic_lr", "eps", "clip", "min_std"):
            positive(f"behaviour.{name}", getattr(self, name))
        at_least("behaviour.entropy", self.entropy, 0.0)
        at_least("behaviour.weight_decay", self.weight_decay, 0.0)


@dataclass(frozen=True)
class DreamerResetConfig(SpecResetConfig):
    """The paper's DreamerV2 reset (``reset.*``): EMA toward fresh values, φ ← (1−α)φ + α·φ_fresh,
    of the transition predictor's hidden layer, every 2×10⁵ env steps (Sec. 4.1)."""

    layers: str = setting("transition_predictor.hidden", "module names inside the world model (a,b); "
                                                         "transition_predictor.hidden = its hidden layer(s)")
    alpha: float = setting(0.8, "new = (1-a)*old + a*fresh (paper: 0.8); 1 = hard reset, 0 = no-op")
    target: DreamerResetTarget = setting(DreamerResetTarget.none, "none | model (the layers above, in the world "
                                                                  "model)")
    interval: int = setting(200_000, "steps between resets, in reset.unit (paper: 2e5 env steps)")
    unit: ResetUnit = setting(ResetUnit.env_steps, "unit of reset.interval: env_steps | frames (agent steps × "
                                                   "action repeat) | agent_steps")

    def check_spec(self) -> None:
        need(self.parsed_layers[0] in ("names", "all"), "reset.layers for dreamer takes module names (or all), "
                                                         f"got {self.layers!r}")


@dataclass(frozen=True)
class DreamerEvalConfig(EvalConfig):
    """Evaluation with the actor's mode (``eval.*``); the checks are :class:`EvalConfig`'s."""

    every: int = setting(10_000, "agent steps between evaluations (one metrics.csv row each)")
    episodes: int = setting(5, "evaluation episodes, acting with the actor's mode")


@dataclass(frozen=True)
class DreamerConfig(RunSettings):
    """DreamerV2 with transition-predictor resetting. Steps count agent steps (policy decisions)."""

    env: str = setting("dmc/walker-walk", "dmc/DOMAIN-TASK, atari/GAME or gym/ID (a gymnasium id or "
                                          "gym/module:ClassOrFactory)")
    total_steps: int = setting(500_000, "agent steps of the run (DMC: env steps / action_repeat)")
    obs: ObsKind = setting(ObsKind.pixels, "pixels (64×64 images) | state (DMC or gym/ state vectors) | render "
                                           "(a gym/ env's rendered frames)")
    action_repeat: int = setting(2, "env steps per agent step (DMC 2; Atari: frame skip 4)")
    batch_size: int = setting(50, "sequences per update (paper Table 8: 50; official 16)")
    batch_length: int = setting(50, "steps per sequence")
    train_every: int = setting(5, "agent steps per update at 1× (model UTD 1/5 DMC, 1/16 Atari)")
    utd_mult: float = setting(1.0, "model UTD multiplier: train_every / utd_mult agent steps per update")
    prefill: int = setting(1000, "agent steps of uniform random actions before learning")
    pretrain: int = setting(100, "updates on the prefill data before the first env step of learning")
    max_episode_steps: int = setting(0, "agent steps per training episode; 0 = the env's own limit")
    reward_transform: RewardTransform = setting(RewardTransform.identity, "reward the world model learns: "
                                                "identity | tanh (DreamerV2 Atari)")
    model: WorldModelConfig = field(default_factory=WorldModelConfig)
    behaviour: BehaviourConfig = field(default_factory=BehaviourConfig)
    dmc: DMCConfig = field(default_factory=DMCConfig)
    atari: AtariConfig = field(default_factory=AtariConfig)
    reset: DreamerResetConfig = field(default_factory=DreamerResetConfig)
    replay: SequenceReplayConfig = field(default_factory=SequenceReplayConfig)
    eval: DreamerEvalConfig = field(default_factory=DreamerEvalConfig)
    plasticity: bool = setting(True, "log dormant fraction, rank and norm of the transition predictor at each "
                                     "evaluation and around each reset")
    run: RunConfig = field(default_factory=RunConfig)

    def __post_init__(self) -> None:
        super().__post_init__()
        need(self.env.startswith(("dmc/", "atari/", "gym/")) and bool(self.task),
             f"env for dreamer is dmc/DOMAIN-TASK, atari/GAME or gym/ID, got {self.env!r}")
        positive("action_repeat", self.action_repeat)
        need(self.batch_size >= 1 and self.batch_length >= 2, "batch_size must be >= 1 and batch_length >= 2")
        positive("train_every", self.train_every)
        need(self.utd_mult > 0, f"utd_mult must be > 0, got {self.utd_mult}")
        at_least("prefill", self.prefill, self.batch_length)
        at_least("pretrain", self.pretrain, 0)
        at_least("max_episode_steps", self.max_episode_steps, 0)
        need(not (self.domain == "atari" and self.obs is ObsKind.state), "obs=state exists only for dmc/ and gym/ envs")
        need(self.domain == "gym" or self.obs is not ObsKind.render, "obs=render exists only for gym/ envs (dmc/ and "
                                                                      "atari/ are pixels already)")

    @property
    def domain(self) -> str:
        return self.env.split("/", 1)[0]

    @property
    def task(self) -> str:
        return self.env.split("/", 1)[1] if "/" in self.env else ""
