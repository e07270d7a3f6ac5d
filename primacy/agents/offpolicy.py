"""A SAC agent acting in a Box env: the part MBPO and SAC alone both compose.

:class:`OffPolicyLearner` builds, for each of a run's S seeds (a single run: one), the env
stepper, D_env and behaviour policy on that seed's shell, and one SAC of S seeds; it declares each
seed's parts (its slice of the SAC included) on its shell, and offers the steps both loops call:
:meth:`env_step`, :meth:`update`, :meth:`reset_agent`, :meth:`evaluate`, :meth:`plasticity` and
:meth:`finish`. Each step returns declared metrics, one dict per seed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import torch

from primacy.agents.behaviour import Behaviour
from primacy.agents.policy_file import POLICY_FILE, policy_meta, save_policy
from primacy.agents.sac import SAC
from primacy.data.action_log_probs import ActionLogProbs
from primacy.data.replay import ReplayBuffer
from primacy.data.replay_file import REPLAY_FILE, save_replay
from primacy.envs import box_env_facts, known_env, unknown_env_message
from primacy.envs.stepper import BoxStepper
from primacy.errors import ConfigError
from primacy.metrics.plasticity import plasticity, plasticity_metrics
from primacy.nn.ensemble import resolve_precision
from primacy.nn.seed_slices import seed_views
from primacy.run.counters import Counters
from primacy.run.memory import check_memory
from primacy.run.metrics import Metric, PerSeed
from primacy.run.shell import RunShell, resolve_device

__all__ = ["AGENT_METRICS", "OffPolicyLearner", "check_offpolicy", "transition_bytes"]

Batches = Callable[[int, torch.Generator], dict[str, torch.Tensor]]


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
    """Steppers, D_env buffers, behaviours and counters of ``S`` seeds and one SAC of ``S`` seeds, each
    seed's parts declared on its shell (a single run: ``S = 1``).

    Args:
        cfgs: one :class:`~primacy.agents.behaviour.OffPolicySettings` config per seed (equal but for
            ``seed`` and ``run.*``), with ``agent``, ``init``, ``eval``, ``replay`` and ``diag`` nodes.
        shells: each seed's run shell (device, generators; the seed's parts are declared on it).
        default_entropy: ``(env_id, act_dim) -> target entropy`` used when
            ``agent.target_entropy`` is null (MBPO: official MBPO's per-env values; SAC alone: −|A|).

    Each seed's checkpoint holds its stepper, D_env, counters and its slice of the SAC
    (``agent``, a one-seed SAC's state); its ``policy.pt`` is its actor.
    """

    def __init__(self, cfgs: list[Any], shells: list[RunShell], default_entropy: Callable[[str, int], float]):
        self.cfgs, self.shells = cfgs, shells
        self.cfg = cfg = cfgs[0]
        dev = shells[0].device
        self.gens = [sh.seeds["main"] for sh in shells]
        self.diag_gens = [sh.seeds["diag"] for sh in shells]
        self.steppers = [BoxStepper(c.env, c.seed, c.max_episode_steps, dev) for c in cfgs]
        o, a = self.obs_dim, self.act_dim = self.steppers[0].obs_dim, self.steppers[0].act_dim
        self.env_buffers = [ReplayBuffer(o, a, cfg.total_steps, dev, grow_on_load=True) for _ in cfgs]
        ent = default_entropy(cfg.env, a) if cfg.agent.target_entropy is None else cfg.agent.target_entropy
        self.agent = SAC(o, a, cfg.agent, target_entropy=ent, device=dev, seeds=len(cfgs), graphs=cfg.cuda_graphs)
        self.behaviours = [Behaviour(a, cfg.warmup_steps, cfg.init, cfg.env, (o, a), g) for g in self.gens]
        self.counters = [Counters(resets=0, updates=0) for _ in cfgs]
        self.action_log_probs: list[ActionLogProbs] | None = None
        self._warmup_log_prob = float("nan")
        for shell, stepper, buffer, view, counters, s in zip(shells, self.steppers, self.env_buffers,
                                                              seed_views(self.agent, len(cfgs)), self.counters,
                                                              range(len(cfgs)), strict=True):
            shell.declare(stepper=stepper, env_buffer=buffer, agent=view, agent_counters=counters)
            if stepper.inexact_note():
                shell.notes.append(stepper.inexact_note())
            shell.watch("agent", lambda: [*self.agent.actor.parameters(), *self.agent.critic.parameters(),
                                          self.agent.log_alpha])
            shell.after_save.append(lambda s=s: self.save_policy(s))
        if cfg.cuda_graphs:
            shells[0].notes.append("CUDA graphs: each env step's SAC updates (and MBPO's model minibatch steps) "
                                   "replay from graphs recorded on first use")

    @property
    def seeds(self) -> int:
        return len(self.shells)

    def record_action_log_probs(self, warmup_log_prob: float) -> None:
        """From now on keep, per seed, the log-density of each collected action under the policy that drew
        it (a checkpoint part, ``action_log_probs``): the agent's for its own actions, ``warmup_log_prob``
        for the warm-up's uniform ones, ``nan`` for a saved policy's. Call before the shells start."""
        self._warmup_log_prob = float(warmup_log_prob)
        self.action_log_probs = [ActionLogProbs(c.total_steps, self.shells[0].device) for c in self.cfgs]
        for shell, record in zip(self.shells, self.action_log_probs, strict=True):
            shell.declare(action_log_probs=record)

    def env_step(self) -> PerSeed:
        """One env step of every seed, stored in its D_env (each shell's step advances); past the warm-up one
        batched forward acts for all seeds."""
        step = self.shells[0].step
        logp: list[float | torch.Tensor]
        if self.behaviours[0].uses_agent(step):
            obs = torch.stack([st.tensor(st.obs) for st in self.steppers])
            if self.action_log_probs is None:
                actions, logp = self.agent.act(obs), []  # [S, a]
            else:
                actions, lp = self.agent.act_with_log_prob(obs)
                logp = list(lp)
            policies = [lambda _, a=actions[s]: a for s in range(self.seeds)]
        else:
            policies = [b(step) for b in self.behaviours]
            warm = step >= self.behaviours[0].init_steps
            logp = [self._warmup_log_prob if warm else float("nan")] * self.seeds
        metrics = PerSeed()
        for s, (shell, stepper, buffer, policy) in enumerate(zip(self.shells, self.steppers, self.env_buffers,
                                                                 policies, strict=True)):
            transition, out = stepper.step(policy, shell.step + 1)
            buffer.add(*transition[:4], float(transition[4]))
            if self.action_log_probs is not None:
                self.action_log_probs[s].append(logp[s])
            shell.step += 1
            metrics.append(out)
        return metrics

    def update(self, n: int, batches: Sequence[Batches] | None = None) -> PerSeed:
        """``n`` SAC updates of every seed, seed ``s`` on ``batches[s](n, its generator)`` (default: uniform
        D_env batches), each ``[n, B, ...]``."""
        if n <= 0:
            return PerSeed.empty(self.seeds)
        b = self.cfg.agent.batch_size
        if batches is None:
            draws = [{k: v.view(n, b, *v.shape[1:]) for k, v in buf.sample(n * b, g).items()}
                     for buf, g in zip(self.env_buffers, self.gens, strict=True)]
        else:
            draws = [draw(n, g) for draw, g in zip(batches, self.gens, strict=True)]
        batch = {k: torch.stack([d[k] for d in draws], 1) for k in draws[0]}  # [n, S, B, ...]
        out = self.agent.updates(batch)
        metrics = PerSeed()
        for s, counters in enumerate(self.counters):
            counters.updates += n
            metrics.append({**{f"sac_{k}": v[s] for k, v in out.items()}, "sac_updates": counters.updates})
        return metrics

    def record_reset(self, s: int, target: str, what: str) -> dict[str, int]:
        """Count seed ``s``'s reset and log it as an event."""
        counters = self.counters[s]
        counters.resets += 1
        self.shells[s].event(what, target=target, count=counters.resets)
        return {"reset_count": counters.resets}

    def reset_agent(self) -> PerSeed:
        """The agent reset (``reset.agent_parts``: Nikishin et al. 2022's, or the paper's code's), each seed's
        fresh weights drawn with its generator."""
        parts = self.cfgs[0].reset.agent_parts
        self.agent.reset_agent(self.gens, parts)
        return PerSeed(self.record_reset(s, "agent", parts.describe()) for s in range(self.seeds))

    def plasticity(self, s: int, batch: dict[str, torch.Tensor]) -> dict[str, float]:
        """Dormant fraction, parameter norm and srank of seed ``s``'s critics and actor on ``batch``."""
        obs, act = batch["obs"], batch["act"]
        out = {}
        for name, (net, x, rows) in {"critic": (self.agent.critic, torch.cat([obs, act], -1), 2),
                                     "actor": (self.agent.actor, obs, 1)}.items():
            members = torch.arange(rows * s, rows * (s + 1), device=x.device)
            out.update({f"{name}_{k}": v for k, v in plasticity(net, x, self.cfg.diag.dormant_threshold,
                                                                  members).items()})
        return out

    def evaluate(self, s: int) -> dict[str, Any]:
        """Seed ``s``'s deterministic-policy returns and the counters every row carries."""
        out = self.steppers[s].evaluate(lambda obs: self.agent.act(obs, deterministic=True, seed=s),
                                        self.cfg.eval.episodes, self.shells[s].step)
        return {**out, "reset_count": self.counters[s].resets, "sac_updates": self.counters[s].updates}

    def save_policy(self, s: int) -> None:
        a, shell = self.cfg.agent, self.shells[s]
        save_policy(shell.dir.file(POLICY_FILE), self.agent.actor_state(s), env=self.cfg.env, obs_dim=self.obs_dim,
                    act_dim=self.act_dim, hidden=a.hidden, act=a.act, env_step=shell.step,
                    precision=resolve_precision(a.precision, shell.device).value)

    def finish(self) -> None:
        """End of the run: each seed's final ``policy.pt`` and, with ``replay.save``, its D_env as ``replay.npz``."""
        for s, (shell, buffer) in enumerate(zip(self.shells, self.env_buffers, strict=True)):
            self.save_policy(s)  # again: a kill between the last checkpoint and its policy.pt must not leave it stale
            if self.cfg.replay.save:
                path = save_replay(shell.dir.file(REPLAY_FILE), buffer, self.cfg.env, shell.step)
                shell.log.print(f"replay buffer ({len(buffer)} transitions): {path}")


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
