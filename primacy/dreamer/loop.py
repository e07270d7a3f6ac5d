"""DreamerV2 with transition-predictor resetting on the run shell (the paper, Sec. 4.1).

:func:`train` is the loop: act in the env (uniform random actions during the prefill),
store each step in the sequence replay, train the world model and then the actor-critic
on one batch of sequences every ``train_every / utd_mult`` agent steps, and reset the
transition predictor when ``reset.interval`` (counted in ``reset.unit``) has passed.
:class:`Dreamer` composes the shell, the env, the replay, the world model and the
actor-critic, and owns the steps.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import torch

from primacy.data.sequence import SequenceReplay, step_spec
from primacy.dreamer.behaviour import ActorCritic
from primacy.dreamer.config import DreamerConfig, ObsKind
from primacy.dreamer.networks import use_channels_last
from primacy.dreamer.rssm import State
from primacy.dreamer.world_model import WorldModel, autocast, clip_decay_step, make_adam, preprocess
from primacy.envs.snapshot import backend_for, restore_env, snapshot_env
from primacy.metrics.plasticity import dormant_fraction, effective_rank, parameter_norm
from primacy.nn.ensemble import precision_note
from primacy.nn.reset import ResetSpec, reset_
from primacy.run.algorithm import only_seed
from primacy.run.counters import Counters
from primacy.run.metrics import Metric
from primacy.run.rundir import RunDir
from primacy.run.schedule import Ratio, ResetSchedule
from primacy.run.shell import RunShell, evaluate_first

__all__ = ["METRICS", "Dreamer", "make_env", "train"]

REPLAY_DIR = "replay"
"""Folder of the run directory holding the replay's finished chunks."""

METRICS = [
    Metric("eval_return", "mean return of eval.episodes episodes acting with the actor's mode"),
    Metric("eval_return_std", "standard deviation of those returns"),
    Metric("train_return", "return of the last finished training episode"),
    Metric("episodes", "training episodes finished so far"),
    Metric("env_frames", "env steps so far: agent steps x action_repeat (DMC env steps, Atari frames)"),
    Metric("updates", "world-model (and actor-critic) updates so far"),
    Metric("model_loss", "world-model loss of the last update"),
    Metric("image_loss", "image (or state) reconstruction loss, 0.5 * squared error summed per step"),
    Metric("reward_loss", "reward loss, 0.5 * squared error"),
    Metric("discount_loss", "discount head cross-entropy (model.discount_head)"),
    Metric("kl", "KL(posterior || prior) per step, summed over latents"),
    Metric("post_entropy", "entropy of the posterior latents per step"),
    Metric("prior_entropy", "entropy of the transition predictor's latents per step"),
    Metric("model_grad_norm", "world-model gradient norm before clipping"),
    Metric("actor_loss", "actor loss of the last update"),
    Metric("critic_loss", "critic loss of the last update"),
    Metric("actor_entropy", "entropy of the actor on imagined states"),
    Metric("imagined_reward", "mean predicted reward along imagined trajectories"),
    Metric("imagined_return", "mean lambda-return of imagined start states"),
    Metric("actor_grad_norm", "actor gradient norm before clipping"),
    Metric("critic_grad_norm", "critic gradient norm before clipping"),
    Metric("predictor_dormant", "dormant fraction of the transition predictor's hidden units (ReDo score)"),
    Metric("predictor_srank", "effective rank of the transition predictor's last hidden features"),
    Metric("predictor_param_norm", "parameter norm of the transition predictor"),
    Metric("reset_count", "resets so far"),
]


def make_env(cfg: DreamerConfig, seed: int):
    """The run's env: :class:`~primacy.envs.dmc.DMCEnv`, :class:`~primacy.envs.atari.AtariEnv` or
    :class:`~primacy.envs.gym_task.GymTask`."""
    if cfg.domain == "gym":
        from primacy.envs.gym_task import GymTask

        return GymTask(cfg.task, seed, cfg.obs.value, cfg.action_repeat)
    if cfg.domain == "dmc":
        from primacy.envs.dmc import DMCEnv

        return DMCEnv(cfg.task, seed, cfg.dmc, cfg.action_repeat, pixels=cfg.obs is ObsKind.pixels)
    from primacy.envs.atari import AtariEnv

    return AtariEnv(cfg.task, seed, cfg.atari, cfg.action_repeat)


def train(run: Dreamer) -> None:
    """DreamerV2 (Hafner et al. 2021, Alg. 1) with the paper's reset, from ``run.shell.step`` on."""
    cfg, shell = run.cfg, run.shell
    while shell.step < cfg.total_steps:
        metrics, evaluated = run.env_step(), None  # act (random during the prefill), store the step in the replay
        for _ in range(run.updates_due() - run.counters.updates):
            metrics |= run.update()  # world model, then actor-critic in imagination
        if run.reset_due():
            if cfg.eval.before_reset:  # this step's evaluation comes before the reset
                evaluated = evaluate_first([shell], lambda s: run.evaluate())
            metrics |= run.reset()  # EMA reset of the transition predictor's hidden layer
        shell.end_step(metrics, run.evaluate, evaluated)  # evaluation, metrics row, checkpoint, progress


class Acting:
    """The training env between steps: its snapshot, the last observation, the agent's filtered
    latent state and the running episode (a checkpointed part)."""

    def __init__(self, env):
        self.env = env
        self.obs: np.ndarray | None = None
        self.latent: State | None = None  # None: filter ``obs`` as an episode start before acting
        self.episode_return, self.episode_length = 0.0, 0

    def state_dict(self) -> dict[str, Any]:
        latent = None if self.latent is None else {"deter": self.latent.deter, "stoch": self.latent.stoch,
                                                    "logits": self.latent.logits}
        return {"env": snapshot_env(self.env), "obs": self.obs, "latent": latent,
                "episode_return": self.episode_return, "episode_length": self.episode_length}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        restore_env(self.env, state["env"])
        self.obs = np.asarray(state["obs"])
        lat = state["latent"]
        self.latent = None if lat is None else State(lat["deter"], lat["stoch"], lat["logits"])
        self.episode_return, self.episode_length = float(state["episode_return"]), int(state["episode_length"])


class PlasticityBatch:
    """Deterministic states of the last training batch, on which the transition predictor's
    plasticity is measured (checkpointed, so a resumed run logs the same numbers)."""

    def __init__(self):
        self.deter: torch.Tensor | None = None

    def state_dict(self) -> dict[str, Any]:
        return {"deter": self.deter}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.deter = state["deter"]


class Dreamer:
    """The parts of one DreamerV2 run and the steps :func:`train` calls. Built as every run is
    (``run/algorithm.py``), with one seed: several are refused.

    Args:
        cfgs: the resolved config, in a list of one.
        run_dirs: the (locked) run directory, in a list of one.
        checkpoints: the loaded checkpoint when resuming, in a list of one.
    """

    def __init__(self, cfgs: list[DreamerConfig], run_dirs: list[RunDir],
                 checkpoints: list[dict[str, Any]] | None = None):
        cfg, run_dir, checkpoint = only_seed("dreamer", cfgs, run_dirs, checkpoints)
        self.cfg = cfg
        self.shell = shell = RunShell(run_dir, cfg, METRICS, cfg.eval.every, checkpoint)
        self.shells = [shell]
        self.gen, dev = shell.seeds["main"], shell.device
        env = make_env(cfg, cfg.seed)
        backend_for(env)  # an env that cannot be snapshotted is refused now, not at the first checkpoint
        self.discrete, self.act_dim = env.discrete, env.act_dim
        self.wm = WorldModel(env.obs_shape, env.act_dim, cfg.model).to(dev)
        if dev.type == "cuda" and cfg.model.channels_last:
            use_channels_last(self.wm)
        self.wm_optim = make_adam(self.wm.parameters(), cfg.model.lr, cfg.model.eps)
        self.ac = ActorCritic(cfg.model.feat_dim, env.act_dim, env.discrete, cfg.behaviour).to(dev)
        self.replay = SequenceReplay(run_dir.path / REPLAY_DIR, step_spec(env.obs_shape, env.obs_dtype, env.act_dim),
                                     cfg.replay)
        self.acting = Acting(env)
        self.counters = Counters(updates=0, resets=0, episodes=0, evaluations=0)
        self.reset_spec = ResetSpec(cfg.reset.layers, cfg.reset.members, cfg.reset.alpha, cfg.reset.optimizer)
        self.update_rate = Ratio(cfg.train_every, cfg.utd_mult)
        self.reset_schedule: ResetSchedule = cfg.reset.schedule(cfg.total_steps,  # none at the last step
                                                                factor=cfg.reset.unit.per_step(cfg.action_repeat))
        self.plasticity_batch = PlasticityBatch()
        shell.declare(world_model=self.wm, model_optim=self.wm_optim, behaviour=self.ac, replay=self.replay,
                      acting=self.acting, counters=self.counters,
                      probe=self.plasticity_batch)  # its checkpoint key from before the rename
        shell.watch("world model", self.wm.parameters)
        shell.watch("actor-critic", self.ac.parameters)
        shell.after_save.append(self.replay.prune)  # chunks dropped for capacity go once no checkpoint needs them
        shell.summary = self.summary
        shell.notes.append(precision_note({"world model": cfg.model.precision,
                                           "actor-critic": cfg.behaviour.precision}, dev))
        shell.notes.append(f"replay: {run_dir.path / REPLAY_DIR} (chunks of {cfg.replay.chunk} steps, written as "
                           f"they fill); {sum(p.numel() for p in self.wm.parameters()):,} world-model parameters")

    def start(self) -> None:
        self.shell.start()

    def train(self) -> None:
        train(self)

    # ------------------------------------------------------------------ acting
    def _random_action(self) -> torch.Tensor:
        g = self.gen
        if self.discrete:
            idx = torch.randint(self.act_dim, (1,), generator=g, device=g.device)
            return torch.nn.functional.one_hot(idx, self.act_dim).float().to(self.shell.device)
        return (torch.rand(1, self.act_dim, generator=g, device=g.device) * 2 - 1).to(self.shell.device)

    @torch.no_grad()
    def _filter(self, latent: State | None, action: torch.Tensor, obs: np.ndarray,
                generator: torch.Generator | None) -> State:
        """One posterior step of the agent's latent state on a new observation."""
        dev = self.shell.device
        x = preprocess({"obs": obs[None, None]}, dev, 1.0)["obs"]
        first = latent is None
        latent = self.wm.rssm.initial(1, dev) if first else latent
        with autocast(self.cfg.model.precision, dev):
            embed = self.wm.encoder(x)[:, 0]
            post, _ = self.wm.rssm.obs_step(latent, action, embed, torch.full((1,), float(first), device=dev),
                                            generator)
        return post.map(lambda t: t.float())

    def _record(self, obs: np.ndarray, action: torch.Tensor, reward: float, first: bool, terminal: bool) -> None:
        self.replay.add({"obs": obs, "action": action[0].cpu().numpy(), "reward": reward, "is_first": float(first),
                         "is_terminal": float(terminal)})
        self.acting.obs = obs

    def env_step(self) -> dict[str, Any]:
        """One agent step in the training env; starts the next episode when this one ends."""
        acting, shell = self.acting, self.shell
        if acting.obs is None:  # the run's first episode
            self._record(acting.env.reset(), torch.zeros(1, self.act_dim), 0.0, True, False)
        if shell.step < self.cfg.prefill:
            action = self._random_action()
        else:
            if acting.latent is None:
                acting.latent = self._filter(None, torch.zeros(1, self.act_dim, device=shell.device), acting.obs,
                                             self.gen)
            with torch.no_grad():
                action = self.ac.act(acting.latent.feat, explore=True, generator=self.gen)
        obs, reward, terminal, last = acting.env.step(action[0].cpu().numpy())
        self._record(obs, action, reward, False, terminal)
        acting.episode_return += reward
        acting.episode_length += 1
        cap = self.cfg.max_episode_steps
        last = last or (cap > 0 and acting.episode_length >= cap)
        if shell.step >= self.cfg.prefill and not last:
            acting.latent = self._filter(acting.latent, action, obs, self.gen)
        shell.step += 1
        out: dict[str, Any] = {"env_frames": shell.step * self.cfg.action_repeat}
        if last:
            self.counters.episodes += 1
            out |= {"train_return": acting.episode_return, "episodes": self.counters.episodes}
            acting.episode_return, acting.episode_length, acting.latent = 0.0, 0, None
            self._record(acting.env.reset(), torch.zeros(1, self.act_dim), 0.0, True, False)
        return out

    # ------------------------------------------------------------------ learning
    def updates_due(self) -> int:
        """Updates the schedule asks for by now: ``pretrain`` at the end of the prefill, then one per
        ``train_every / utd_mult`` agent steps (fractions carry over, so 2× gives two per step at 1)."""
        done_prefill = self.shell.step - self.cfg.prefill
        if done_prefill < 0:
            return 0
        return self.cfg.pretrain + self.update_rate.count(done_prefill)

    def update(self) -> dict[str, Any]:
        """One world-model update and one actor-critic update on a batch of replayed sequences."""
        cfg, dev = self.cfg, self.shell.device
        raw = self.replay.sample(cfg.batch_size, cfg.batch_length, self.gen)
        data = preprocess(raw, dev, cfg.behaviour.discount, cfg.reward_transform.value)
        with autocast(cfg.model.precision, dev):
            loss, post, metrics = self.wm.loss(data, self.gen)
        self.wm_optim.zero_grad(set_to_none=True)
        loss.backward()
        metrics["model_grad_norm"] = clip_decay_step(self.wm_optim, cfg.model.clip, cfg.model.weight_decay)
        metrics |= self.ac.update(self.wm, post, data["is_terminal"], self.gen)
        self.plasticity_batch.deter = post.deter.detach().reshape(-1, post.deter.shape[-1])[:1024].clone()
        self.counters.updates += 1
        return {**metrics, "updates": self.counters.updates}

    # ------------------------------------------------------------------ reset
    def reset_due(self) -> bool:
        """Whether ``reset.interval`` (in ``reset.unit``) has passed once more since the last reset. Never at
        the run's last step, where nothing would use the reset model (so 2e5 frames fire once in Atari 100k)."""
        return self.reset_schedule(self.shell.step, done=self.counters.resets)

    def reset(self) -> dict[str, Any]:
        """The paper's reset: φ ← (1−α)φ + α·φ_fresh of the transition predictor's hidden layer."""
        before = self.predictor_plasticity()
        report = reset_(self.wm.rssm, self.reset_spec, generator=self.gen, optimizer=self.wm_optim)
        self.counters.resets += 1
        after = self.predictor_plasticity()
        if after:
            self.shell.scalars(after)
        self.shell.event(report.describe(), target="transition_predictor", count=self.counters.resets,
                         **{f"{k}_before": v for k, v in before.items()}, **{f"{k}_after": v for k, v in after.items()})
        return {"reset_count": self.counters.resets}

    @torch.no_grad()
    def predictor_plasticity(self) -> dict[str, float]:
        """Dormant fraction, effective rank and norm of the transition predictor on the last batch's states."""
        if not self.cfg.plasticity or self.plasticity_batch.deter is None:
            return {}
        hidden = self.wm.rssm.transition_predictor.hidden
        x, acts = self.plasticity_batch.deter, []
        for layer in hidden:
            x = layer(x)
            if isinstance(layer, torch.nn.ELU):
                acts.append(x[None])
        return {"predictor_dormant": dormant_fraction(acts), "predictor_srank": effective_rank(acts[-1]),
                "predictor_param_norm": parameter_norm(self.wm.rssm.transition_predictor)}

    # ------------------------------------------------------------------ evaluation
    @torch.no_grad()
    def evaluate(self) -> dict[str, Any]:
        """``eval.episodes`` episodes in a fresh env (its own seed per evaluation), actions from the actor's
        mode; latents are sampled as in DreamerV2's evaluation, from a generator of the evaluation's own."""
        cfg, dev = self.cfg, self.shell.device
        self.counters.evaluations += 1
        seed = (cfg.seed * 1_000_003 + self.counters.evaluations) % 2**31
        env, gen = make_env(cfg, seed), torch.Generator(device=self.gen.device).manual_seed(seed)
        returns = []
        for _ in range(cfg.eval.episodes):
            obs, latent, action = env.reset(), None, torch.zeros(1, self.act_dim, device=dev)
            total, steps, last = 0.0, 0, False
            while not last:
                latent = self._filter(latent, action, obs, gen)
                action = self.ac.act(latent.feat, explore=False)
                obs, reward, _, last = env.step(action[0].cpu().numpy())
                total += reward
                steps += 1
                last = last or (cfg.max_episode_steps > 0 and steps >= cfg.max_episode_steps)
            returns.append(total)
        out = {"eval_return": float(np.mean(returns)), "eval_return_std": float(np.std(returns)),
               "updates": self.counters.updates, "reset_count": self.counters.resets}
        return out | self.predictor_plasticity()

    def summary(self, row: dict[str, Any]) -> str:
        return (f"return {row['eval_return']:9.1f} ± {row['eval_return_std']:7.1f} | "
                f"model loss {row.get('model_loss', math.nan):.4g} | updates {row.get('updates', 0)} | "
                f"resets {row.get('reset_count', 0)}")
