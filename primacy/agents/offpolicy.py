"""A SAC agent acting in a Box env: the part MBPO and SAC alone both compose.

:class:`OffPolicyLearner` builds, on a run shell, the env stepper, D_env, the SAC agent and
its behaviour policy, declares them as checkpoint parts, and offers the steps both loops
call: :meth:`env_step`, :meth:`update`, :meth:`reset_agent`, :meth:`evaluate`,
:meth:`plasticity` and :meth:`finish`. Each step returns a dict of declared metrics.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import torch

from primacy.agents.behaviour import Behaviour
from primacy.agents.policy_file import POLICY_FILE, policy_meta, save_policy
from primacy.agents.sac import SAC
from primacy.data.replay import ReplayBuffer
from primacy.data.replay_file import REPLAY_FILE, save_replay
from primacy.envs import box_env_facts, known_env, unknown_env_message
from primacy.envs.stepper import BoxStepper
from primacy.errors import ConfigError
from primacy.metrics.plasticity import plasticity
from primacy.nn.ensemble import resolve_precision
from primacy.run.counters import Counters
from primacy.run.memory import check_memory
from primacy.run.metrics import Metric
from primacy.run.shell import RunShell, resolve_device

__all__ = ["AGENT_METRICS", "OffPolicyLearner", "check_offpolicy", "plasticity_metrics", "transition_bytes"]

Batches = Callable[[int, torch.Generator], dict[str, torch.Tensor]]


def plasticity_metrics(net: str, where: str) -> list[Metric]:
    return [Metric(f"{net}_dormant", f"fraction of dormant units of the {net} (ReDo score <= threshold) {where}"),
            Metric(f"{net}_param_norm", f"L2 norm of all {net} parameters"),
            Metric(f"{net}_srank", f"effective rank (srank, delta 0.01) of the {net}'s last hidden features {where}")]


AGENT_METRICS = [
    Metric("eval_return", "mean return of eval.episodes episodes of the deterministic policy"),
    Metric("eval_return_std", "standard deviation of those returns"),
    Metric("train_return", "return of the last finished training episode"),
    *plasticity_metrics("critic", "on a uniform D_env batch"),
    *plasticity_metrics("actor", "on a uniform D_env batch"),
    Metric("sac_critic_loss", "0.5 * sum over the twin critics of the TD MSE, last update"),
    Metric("sac_actor_loss", "mean of alpha*log_pi - min Q, last update"),
    Metric("sac_alpha", "temperature used in the last update"),
    Metric("sac_entropy", "-mean log_pi of the actor's sample, last update"),
    Metric("sac_q_mean", "mean online Q of the batch, last update"),
    Metric("sac_updates", "SAC gradient steps so far"),
    Metric("reset_count", "resets so far"),
]


class OffPolicyLearner:
    """Stepper, D_env, SAC and behaviour of one run, declared on ``shell``.

    Args:
        cfg: an :class:`~primacy.agents.behaviour.OffPolicySettings` config with ``agent``,
            ``init``, ``eval``, ``replay`` and ``diag`` nodes.
        shell: the run shell (device, generators; the parts are declared on it).
        default_entropy: ``(env_id, act_dim) -> target entropy`` used when
            ``agent.target_entropy`` is null (MBPO: official MBPO's per-env values; SAC alone: −|A|).
    """

    def __init__(self, cfg: Any, shell: RunShell, default_entropy: Callable[[str, int], float]):
        self.cfg, self.shell = cfg, shell
        dev, self.gen, self.diag_gen = shell.device, shell.seeds["main"], shell.seeds["diag"]
        self.stepper = BoxStepper(cfg.env, cfg.seed, cfg.max_episode_steps, dev)
        o, a = self.obs_dim, self.act_dim = self.stepper.obs_dim, self.stepper.act_dim
        self.env_buffer = ReplayBuffer(o, a, cfg.total_steps, dev)
        ent = default_entropy(cfg.env, a) if cfg.agent.target_entropy is None else cfg.agent.target_entropy
        self.agent = SAC(o, a, cfg.agent, target_entropy=ent, device=dev, graphs=cfg.cuda_graphs)
        self.behaviour = Behaviour(self.agent, a, cfg.warmup_steps, cfg.init, cfg.env, (o, a), self.gen)
        self.counters = Counters(resets=0, updates=0)
        shell.declare(stepper=self.stepper, env_buffer=self.env_buffer, agent=self.agent, agent_counters=self.counters)
        shell.watch("agent", lambda: [*self.agent.actor.parameters(), *self.agent.critic.parameters(),
                                      self.agent.log_alpha])
        shell.after_save.append(self.save_policy)
        if cfg.cuda_graphs:
            shell.notes.append("CUDA graphs: each env step's SAC updates (and MBPO's model minibatch steps) replay "
                               "from graphs recorded on first use")

    def env_step(self, policy: Callable[[torch.Tensor], torch.Tensor] | None = None) -> dict[str, float]:
        """One env step with ``policy`` (default: the behaviour's), stored in D_env (the shell's step advances)."""
        policy = policy or self.behaviour(self.shell.step)
        transition, metrics = self.stepper.step(policy, self.shell.step + 1)
        self.env_buffer.add(*transition[:4], float(transition[4]))
        self.shell.step += 1
        return metrics

    def update(self, n: int, batches: Batches | None = None) -> dict[str, Any]:
        """``n`` SAC updates on ``batches(n, generator)`` (default: uniform D_env batches)."""
        if n <= 0:
            return {}
        if batches is None:
            b = self.cfg.agent.batch_size
            batch = {k: v.view(n, b, *v.shape[1:]) for k, v in self.env_buffer.sample(n * b, self.gen).items()}
        else:
            batch = batches(n, self.gen)
        out = self.agent.updates(batch)
        self.counters.updates += n
        return {**{f"sac_{k}": v for k, v in out.items()}, "sac_updates": self.counters.updates}

    def record_reset(self, target: str, what: str) -> dict[str, int]:
        """Count a reset and log it as an event."""
        self.counters.resets += 1
        self.shell.event(what, target=target, count=self.counters.resets)
        return {"reset_count": self.counters.resets}

    def reset_agent(self) -> dict[str, int]:
        """The agent reset of Nikishin et al. (2022)."""
        self.agent.reset_agent(self.gen)
        return self.record_reset("agent", "reset actor, critics, targets, temperature and their optimizers")

    def plasticity(self, batch: dict[str, torch.Tensor]) -> dict[str, float]:
        """Dormant fraction, parameter norm and srank of critic and actor on ``batch``."""
        obs, act = batch["obs"], batch["act"]
        out = {}
        for name, (net, x) in {"critic": (self.agent.critic, torch.cat([obs, act], -1)),
                               "actor": (self.agent.actor, obs)}.items():
            out.update({f"{name}_{k}": v for k, v in plasticity(net, x, self.cfg.diag.dormant_threshold).items()})
        return out

    def evaluate(self) -> dict[str, Any]:
        """Deterministic-policy returns and the counters every row carries."""
        out = self.stepper.evaluate(lambda obs: self.agent.act(obs, deterministic=True), self.cfg.eval.episodes)
        return {**out, "reset_count": self.counters.resets, "sac_updates": self.counters.updates}

    def save_policy(self) -> None:
        a = self.cfg.agent
        save_policy(self.shell.dir.file(POLICY_FILE), self.agent.actor, env=self.cfg.env, obs_dim=self.obs_dim,
                    act_dim=self.act_dim, hidden=a.hidden, act=a.act, env_step=self.shell.step,
                    precision=resolve_precision(a.precision, self.shell.device).value)

    def finish(self) -> None:
        """End of the run: the final ``policy.pt`` and, with ``replay.save``, D_env as ``replay.npz``."""
        self.save_policy()  # again: a kill between the last checkpoint and its policy.pt must not leave it stale
        if self.cfg.replay.save:
            path = save_replay(self.shell.dir.file(REPLAY_FILE), self.env_buffer, self.cfg.env, self.shell.step)
            self.shell.log.print(f"replay buffer ({len(self.env_buffer)} transitions): {path}")


def transition_bytes(obs_dim: int, act_dim: int) -> int:
    """Bytes of one float32 transition in a :class:`ReplayBuffer`."""
    return 4 * (2 * obs_dim + act_dim + 2)


def check_offpolicy(cfg: Any, extra_buffers: dict[str, int] | None = None) -> tuple[int, int]:
    """Env-dependent checks of a SAC-based run before anything is built; returns (obs_dim, act_dim).

    The env is known, has Box actions and can be snapshotted; ``init.policy`` fits it; D_env
    (``total_steps`` transitions) and ``extra_buffers`` (name → transitions) fit the device's memory.
    """
    if not known_env(cfg.env):
        raise ConfigError(unknown_env_message(cfg.env))
    o, a, problem = box_env_facts(cfg.env)
    if problem:
        raise ConfigError(problem)
    if cfg.init.policy:
        policy_meta(cfg.init.policy, env=cfg.env, dims=(o, a))
    device = resolve_device(cfg.device)
    if cfg.cuda_graphs and device.type != "cuda":
        raise ConfigError(f"cuda_graphs=true needs a CUDA device, but this run's device is {device.type}")
    per = transition_bytes(o, a)
    sizes = {"D_env": cfg.total_steps * per, **{k: n * per for k, n in (extra_buffers or {}).items()}}
    check_memory(sizes, device, "lower total_steps (or the model buffer's rollout settings)")
    return o, a
