"""MBPO with world model resetting: Algorithm 1 of the paper, and the run around it.

:func:`train` is Algorithm 1. Per env step: act and store in D_env; when due, train the
ensemble on D_env; when due, roll it out into D_model; ``agent.utd`` SAC updates on
batches mixing ``real_ratio`` real and model data; when due, reset the world model (or
the agent). A reset model is never rolled out before it is retrained (REFERENCE §1): the
reset comes after that step's training and rollout, and a rollout that finds the model
stale retrains it first. :class:`MBPORun` builds the components (``mbpo/build.py``) and
owns the small steps the loop calls.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from primacy.mbpo.build import MBPOParts
from primacy.mbpo.dynamics import train_ensemble
from primacy.mbpo.rollout import branched_rollout, model_buffer_capacity, rollout_length
from primacy.metrics.model_error import model_errors
from primacy.metrics.plasticity import plasticity
from primacy.nn.reset import ResetSpec, reset_

__all__ = ["MBPORun", "train"]

DIAG_PREFIXES = ("model_mmse", "model_vme", "model_dormant", "model_param_norm", "model_srank", "critic_", "actor_")


def train(run: MBPORun) -> None:
    """Algorithm 1 (MBPO with model reset), from ``run.step`` to ``cfg.total_steps``."""
    cfg, when = run.cfg, run.cadence
    while run.step < cfg.total_steps:
        run.env_step()  # act (random during warm-up), add to D_env
        step = run.step
        if when.model_due(step):
            run.train_model()  # maximum likelihood on D_env, early stopping, elites
        if when.rollout_due(step):
            run.rollout()  # k-step branched rollouts from D_env into D_model
        if when.learning(step):
            run.update_agent(cfg.agent.utd)  # U_a SAC updates on D_env ∪ D_model
        if when.reset_due(step):
            run.reset()  # the paper's world model reset (or the agent reset)
        if when.eval_due(step):
            run.evaluate_and_log()
        if when.checkpoint_due(step, cfg.total_steps):
            run.save()
        run.log.advance(1)


class MBPORun(MBPOParts):
    """The state of one MBPO run and the steps Algorithm 1 is made of."""

    # ------------------------------------------------------------------ environment
    def env_step(self) -> None:
        """One env step with the current policy (uniform random during warm-up)."""
        if self.step < self.cfg.warmup_steps:
            act = torch.rand(self.act_dim, generator=self.gen, device=self.gen.device) * 2 - 1
        else:
            act = self.agent.act(torch.as_tensor(self.obs, dtype=torch.float32, device=self.device))
        act_np = act.cpu().numpy().astype(np.float64)
        next_obs, rew, terminated, truncated, _ = self.env.step(self.scale_action(act_np))
        self.ep_return += float(rew)
        self.ep_length += 1
        truncated = truncated or self.ep_length >= self.cfg.max_episode_steps
        self.env_buffer.add(self.obs, act_np, float(rew), next_obs, float(terminated))
        self.obs = next_obs
        self.step += 1
        if terminated or truncated:
            self.stats["train_return"] = self.ep_return
            self.obs, _ = self.env.reset()
            self.ep_return, self.ep_length = 0.0, 0

    # ------------------------------------------------------------------ model
    def train_model(self) -> None:
        """Fit the ensemble on all of D_env (early stopping, per-member best weights, elites)."""
        data = self.env_buffer.all()
        stats = train_ensemble(self.model, self.model_optim, data["obs"], data["act"], data["rew"],
                               data["next_obs"], self.cfg.model, self.gen)
        self.model_stale = False
        self.model_trainings += 1
        self.stats.update({f"model_{k}": float(v) for k, v in stats.items()})
        self.log_diagnostics()

    def log_diagnostics(self) -> None:
        """MMSE and VME (Appendix A) on the newest and on uniformly drawn D_env transitions,
        and plasticity metrics of model, critic and actor on the uniform batch."""
        diag, n = self.cfg.diag, self.cfg.diag.batch
        if not (diag.model_error or diag.plasticity):
            return
        uniform = self.env_buffer.sample(n, self.gen)
        if diag.model_error:
            for name, batch in (("recent", self.env_buffer.recent(n)), ("uniform", uniform)):
                for k, v in model_errors(self.model, self.agent, batch, self.gen).items():
                    self.stats[f"model_{k}_{name}"] = v
        if diag.plasticity:
            obs, act = uniform["obs"], uniform["act"]
            inputs = {"model": (self.model.net, self.model.standardise(obs, act)),
                      "critic": (self.agent.critic, torch.cat([obs, act], -1)), "actor": (self.agent.actor, obs)}
            for name, (net, x) in inputs.items():
                for k, v in plasticity(net, x, diag.dormant_threshold).items():
                    self.stats[f"{name}_{k}"] = v
        self.log.scalars(self.step, {k: v for k, v in self.stats.items() if k.startswith(DIAG_PREFIXES)})

    def rollout(self) -> None:
        """Branched rollouts of length k(step) into D_model (retrains a stale model first)."""
        if self.model_stale:
            self.train_model()
        k = rollout_length(self.step, self.cfg.rollout)
        self.model_buffer.set_capacity(model_buffer_capacity(k, self.cfg.rollout, self.cadence.rollout))
        out = branched_rollout(self.model, self.agent.act, self.env_buffer, self.model_buffer,
                               self.cfg.rollout.batch, k, self.term_fn, self.gen)
        self.stats.update({"rollout_length": k, "rollout_mean_length": out["mean_length"],
                           "rollout_buffer_size": len(self.model_buffer)})

    # ------------------------------------------------------------------ agent
    def update_agent(self, n: int) -> None:
        """``n`` SAC updates on batches of ``real_ratio`` D_env and the rest D_model data."""
        if n <= 0:
            return
        b = self.cfg.agent.batch_size
        n_real = b if len(self.model_buffer) == 0 else int(b * self.cfg.real_ratio)
        real = self.env_buffer.sample(n * n_real, self.gen)
        if n_real < b:
            fake = self.model_buffer.sample(n * (b - n_real), self.gen)
            real = {k: torch.cat([real[k].view(n, n_real, *real[k].shape[1:]),
                                  fake[k].view(n, b - n_real, *fake[k].shape[1:])], 1) for k in real}
        else:
            real = {k: v.view(n, b, *v.shape[1:]) for k, v in real.items()}
        for i in range(n):
            out = self.agent.update({k: v[i] for k, v in real.items()})
        self.agent_updates += n
        self.last_agent_stats = out

    # ------------------------------------------------------------------ reset
    def reset(self) -> None:
        """Reset the world model (the paper's method) or the agent, and log the event."""
        target = self.cfg.reset.target
        if target == "model":
            r = self.cfg.reset
            spec = ResetSpec(layers=r.layers, members=r.members, alpha=r.alpha, optimizer=r.optimizer)
            report = reset_(self.model.net, spec, generator=self.gen, optimizer=self.model_optim)
            self.model_stale = True
            what = report.describe()
        else:
            self.agent.reset_agent(self.gen)
            what = "reset actor, critics, targets, temperature and their optimizers"
        self.reset_count += 1
        self.pending_events.append(what)
        self.log.event(self.step, target=target, what=what, count=self.reset_count)
        self.log.print(f"[step {self.step}] {target} reset #{self.reset_count}: {what}")

    # ------------------------------------------------------------------ evaluation
    @torch.no_grad()
    def evaluate(self) -> tuple[float, float]:
        """Mean and std of the return of ``eval.episodes`` deterministic episodes."""
        returns = []
        obs, _ = self.eval_env.reset(seed=self.cfg.seed + 1_000_000 + self.evals)
        for _ in range(self.cfg.eval.episodes):
            total, done, t = 0.0, False, 0
            while not done:
                act = self.agent.act(torch.as_tensor(obs, dtype=torch.float32, device=self.device), deterministic=True)
                obs, rew, term, trunc, _ = self.eval_env.step(self.scale_action(act.cpu().numpy()))
                total, t = total + float(rew), t + 1
                done = term or trunc or t >= self.cfg.max_episode_steps
            returns.append(total)
            obs, _ = self.eval_env.reset()
        self.evals += 1
        return float(np.mean(returns)), float(np.std(returns))

    def evaluate_and_log(self) -> None:
        ret, std = self.evaluate()
        row = {"env_step": self.step, "eval_return": ret, "eval_return_std": std, "wall_s": self.clock(),
               "reset_count": self.reset_count, "reset_events": "; ".join(self.pending_events),
               "model_trainings": self.model_trainings, "sac_updates": self.agent_updates, **self.stats}
        row.update({f"sac_{k}": float(v) for k, v in self.last_agent_stats.items()})
        self.pending_events = []
        self.log.row(row)
        sps = self.step / max(self.clock(), 1e-9)
        self.log.print(
            f"step {self.step:>8d} | return {ret:9.1f} ± {std:7.1f} | k {row.get('rollout_length', 0)} | "
            f"model mse {row.get('model_holdout_mse', math.nan):.4g} | resets {self.reset_count} | {sps:.1f} steps/s"
        )
