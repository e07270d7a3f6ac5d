"""MBPO with world model resetting: Algorithm 1 of the paper, and the parts it is made of.

:func:`train` is Algorithm 1; :class:`MBPO` composes the run shell (``run/shell.py``), the
SAC learner in its Box env (``agents/offpolicy.py``), the dynamics ensemble, D_model and
the batch mixer, and owns the steps the loop calls. Each step returns declared metrics.
"""

from __future__ import annotations

import math
from typing import Any

import torch

from primacy.agents.offpolicy import AGENT_METRICS, OffPolicyLearner, plasticity_metrics, transition_bytes
from primacy.data.replay import ReplayBuffer
from primacy.data.replay_file import load_replay
from primacy.envs import target_entropy, termination_fn
from primacy.mbpo.cadence import Cadence
from primacy.mbpo.config import MBPOConfig, ResetTarget, Termination
from primacy.mbpo.dynamics import ProbabilisticEnsemble, make_optimizer, minibatch_step, train_ensemble
from primacy.mbpo.mixing import BatchMixer
from primacy.mbpo.rollout import branched_rollout, model_buffer_capacity, rollout_batch, rollout_length
from primacy.mbpo.schedule_hook import ScheduleHook, SchedulePlugin
from primacy.metrics.model_error import model_errors
from primacy.metrics.plasticity import plasticity
from primacy.nn.ensemble import precision_note
from primacy.nn.reset import reset_
from primacy.nn.step_graph import StepGraph
from primacy.run.counters import Counters
from primacy.run.memory import human
from primacy.run.metrics import Metric
from primacy.run.rundir import RunDir
from primacy.run.shell import RunShell

__all__ = ["MBPO", "METRICS", "train"]

_ERR = {"recent": "the newest diag.batch D_env transitions", "uniform": "diag.batch uniform D_env transitions",
        "reserved": "diag.batch fixed transitions of diag.reserved_buffer (Sec. 4.2)"}

METRICS = [
    *AGENT_METRICS[:3],
    Metric("model_train_loss", "mean training loss (NLL + bounds + weight decay) of the last epoch"),
    Metric("model_train_nll", "mean Gaussian NLL of the last epoch"),
    Metric("model_holdout_mse", "holdout MSE of the mean prediction, mean over the elites"),
    Metric("model_holdout_mse_all", "holdout MSE of the mean prediction, mean over all members"),
    Metric("model_epochs", "epochs of the last model training"),
    Metric("model_updates", "gradient steps of the last model training"),
    Metric("model_best_epoch_mean", "members' mean epoch of their kept (best holdout) weights"),
    Metric("model_max_logvar", "mean learned upper log-variance bound"),
    Metric("model_min_logvar", "mean learned lower log-variance bound"),
    Metric("model_train_size", "training transitions of the last model training"),
    Metric("model_holdout_size", "holdout transitions of the last model training"),
    Metric("model_trainings", "model trainings so far"),
    *[Metric(f"model_{e}_{name}", f"{e.upper()} (Appendix A) on {where}")
      for name, where in _ERR.items() for e in ("mmse", "vme")],
    *plasticity_metrics("model", "on standardised inputs of a uniform D_env batch"),
    Metric("rollout_length", "rollout length k of the last rollout event"),
    Metric("rollout_mean_length", "model transitions added per start state in the last rollout event"),
    Metric("rollout_buffer_size", "transitions in D_model"),
    *AGENT_METRICS[3:],
]


def train(run: MBPO) -> None:
    """Algorithm 1 (MBPO with model reset), from ``run.shell.step`` to ``cfg.total_steps``.

    Where the order follows official MBPO and the paper's code rather than the listing of
    Algorithm 1: the listing rolls out and updates the agent at every step and trains the
    model after them. Here the model trains first when due (every ``train_every / utd_mult``
    steps, on D_env including the step just taken), rollouts come right after it (coupled, as
    the paper's code does; or every ``rollout.every`` steps), and only then the agent updates,
    so the agent always learns from rollouts of the freshest model. The reset comes last, as in
    the listing; a rollout that finds the reset (stale) model retrains it first, so a reset
    model is never rolled out before it has been retrained (REFERENCE §1). A schedule hook
    (``mbpo/schedule_hook.py``, e.g. AutoMBPO's controller) decides after the model training, so
    it sees the newest holdout loss and acts on this step's rollout and agent updates.
    """
    cfg, when, shell = run.cfg, run.cadence, run.shell
    while shell.step < cfg.total_steps:
        metrics = run.learner.env_step()  # act (random during warm-up), add to D_env
        step = shell.step
        if when.model(step):
            metrics |= run.train_model()  # maximum likelihood on D_env, early stopping, elites
        if run.schedule is not None and run.schedule.due(step):
            metrics |= run.schedule.decide(step, run, metrics)  # a plug-in moves real ratio, agent UTD, k
        if when.rollout(step):
            metrics |= run.rollout()  # k-step branched rollouts from D_env into D_model
        if when.learning(step):
            metrics |= run.update_agent(run.agent_utd)  # U_a SAC updates on D_env ∪ D_model
        if when.reset(step):
            metrics |= run.reset()  # the paper's world model reset (or the agent reset)
        shell.end_step(metrics, run.evaluate)  # evaluation, metrics row, checkpoint, progress
    run.learner.finish()


class MBPO:
    """The parts of one MBPO run and the steps Algorithm 1 is made of.

    Args:
        cfg: the resolved config.
        run_dir: the (locked) run directory.
        checkpoint: the loaded checkpoint when resuming (restored by ``shell.start()``).
        schedule: a plug-in that moves the real ratio, agent UTD and rollout length during the run
            (``mbpo/schedule_hook.py``); ``None``: they follow the config.
    """

    def __init__(self, cfg: MBPOConfig, run_dir: RunDir, checkpoint: dict[str, Any] | None = None,
                 schedule: SchedulePlugin | None = None):
        self.cfg = cfg
        metrics = METRICS + (list(schedule.metrics) if schedule is not None else [])
        self.shell = shell = RunShell(run_dir, cfg, metrics, cfg.eval.every, checkpoint)
        self.learner = learner = OffPolicyLearner(cfg, shell, target_entropy)  # official MBPO's per-env targets
        self.gen, self.diag_gen, dev = learner.gen, learner.diag_gen, shell.device
        o, a = learner.obs_dim, learner.act_dim
        model_every = cfg.model.interval
        reset_every = cfg.reset.every  # 0 (never) with reset.target=none
        rollout_every = cfg.rollout_interval
        self.cadence = Cadence.build(cfg.warmup_steps, model_every, rollout_every, reset_every)
        self.term_fn = termination_fn("never" if cfg.termination is Termination.never else cfg.env)
        capacity = model_buffer_capacity(cfg.rollout.max_length, cfg.rollout, rollout_every)
        self.model_buffer = ReplayBuffer(o, a, capacity, dev)
        per = transition_bytes(o, a)
        shell.notes.append(f"buffers: D_env {human(cfg.total_steps * per)} ({cfg.total_steps:,} transitions), "
                           f"D_model up to {human(capacity * per)} ({capacity:,} at k={cfg.rollout.max_length}), "
                           "allocated as they fill")
        shell.notes.append(precision_note({"agent": cfg.agent.precision, "model": cfg.model.precision}, dev))
        self.model = ProbabilisticEnsemble(o, a, cfg.model).to(dev)
        self.model_optim = make_optimizer(self.model, cfg.model)
        self.model_graph = StepGraph(minibatch_step(self.model, self.model_optim, cfg.model), [self.model],
                                     [self.model_optim], enabled=cfg.cuda_graphs)
        self.mixer = BatchMixer(learner.env_buffer, self.model_buffer, cfg.real_ratio, cfg.agent.batch_size)
        self.reserved = _fixed_subset(cfg, (o, a), dev) if cfg.diag.reserved_buffer else None
        self.counters = Counters(trainings=0, stale=False)
        shell.declare(model=self.model, model_optim=self.model_optim, model_buffer=self.model_buffer,
                      model_counters=self.counters)
        shell.watch("model", self.model.parameters)
        shell.summary = self.summary
        self.schedule: ScheduleHook | None = None
        if schedule is not None:
            self.schedule = schedule.build(self)
            shell.declare(**{schedule.name: self.schedule})
            shell.after_save.append(self.schedule.after_save)

    def train(self) -> None:
        """Algorithm 1 from the current step (what the run launcher calls)."""
        train(self)

    # ------------------------------------------------------------------ model
    def train_model(self) -> dict[str, Any]:
        """Fit the ensemble on all of D_env (early stopping, per-member best weights, elites)."""
        data = self.learner.env_buffer.all()
        stats = train_ensemble(self.model, self.model_optim, data["obs"], data["act"], data["rew"],
                               data["next_obs"], self.cfg.model, self.gen, graph=self.model_graph)
        return self.trained(stats)

    def trained(self, stats: dict[str, float]) -> dict[str, Any]:
        """After a model training with ``stats`` (here, or on a seed axis): counters, metrics and diagnostics."""
        stats = {k: v for k, v in stats.items() if k != "seconds"}  # a clock: metrics.csv keeps one (wall_s)
        self.counters.stale = False
        self.counters.trainings += 1
        return {**{f"model_{k}": float(v) for k, v in stats.items()}, "model_trainings": self.counters.trainings,
                **self.diagnostics()}

    def diagnostics(self) -> dict[str, float]:
        """MMSE and VME (Appendix A) on the newest and on uniformly drawn D_env transitions (and on
        the reserved buffer, Sec. 4.2), and plasticity of model, critic and actor on the uniform
        batch; sent to TensorBoard at once."""
        diag, n, env_buffer = self.cfg.diag, self.cfg.diag.batch, self.learner.env_buffer
        if not (diag.model_error or diag.plasticity):
            return {}
        out: dict[str, float] = {}
        uniform = env_buffer.sample(n, self.diag_gen)
        if diag.model_error:
            batches = {"recent": env_buffer.recent(n), "uniform": uniform}
            if self.reserved is not None:
                batches["reserved"] = self.reserved
            for name, batch in batches.items():
                for k, v in model_errors(self.model, self.learner.agent, batch, self.diag_gen).items():
                    out[f"model_{k}_{name}"] = v
        if diag.plasticity:
            x = self.model.standardise(uniform["obs"], uniform["act"])
            out.update({f"model_{k}": v for k, v in plasticity(self.model.net, x, diag.dormant_threshold).items()})
            out.update(self.learner.plasticity(uniform))
        self.shell.scalars(out)
        return out

    def rollout(self) -> dict[str, Any]:
        """Branched rollouts of length k into D_model (retrains a stale model first); k follows the
        schedule of epochs, or the schedule hook's setting."""
        metrics = self.train_model() if self.counters.stale else {}
        if self.schedule is not None:
            k = self.schedule.knobs.rollout_length
        else:
            k = rollout_length(self.shell.step - self.cfg.warmup_steps, self.cfg.rollout)  # epochs from warm-up end
        self.model_buffer.set_capacity(model_buffer_capacity(k, self.cfg.rollout, self.cadence.rollout.every))
        out = branched_rollout(self.model, self.learner.agent.act, self.learner.env_buffer, self.model_buffer,
                               rollout_batch(self.cfg.rollout, self.cadence.rollout.every), k, self.term_fn, self.gen)
        return {**metrics, "rollout_length": k, "rollout_mean_length": out["mean_length"],
                "rollout_buffer_size": len(self.model_buffer)}

    # ------------------------------------------------------------------ agent
    @property
    def agent_utd(self) -> int:
        """SAC updates per env step: ``agent.utd``, or the schedule hook's setting."""
        return self.cfg.agent.utd if self.schedule is None else self.schedule.knobs.agent_utd

    def update_agent(self, n: int) -> dict[str, Any]:
        """``n`` SAC updates on batches of ``real_ratio`` D_env and the rest D_model data."""
        if self.schedule is not None:  # the hook's ratio (restored with it on resume)
            self.mixer.real_ratio = self.schedule.knobs.real_ratio
        return self.learner.update(n, self.mixer)

    # ------------------------------------------------------------------ reset
    def reset(self) -> dict[str, Any]:
        """Reset the world model (the paper's method) or the agent, and log the event."""
        if self.cfg.reset.target is ResetTarget.agent:
            return self.learner.reset_agent()
        # the reset config is a ResetSpec (layers, members, alpha, optimizer)
        report = reset_(self.model.net, self.cfg.reset, generator=self.gen, optimizer=self.model_optim)
        self.counters.stale = True
        return self.learner.record_reset("model", report.describe())

    # ------------------------------------------------------------------ evaluation
    def evaluate(self) -> dict[str, Any]:
        return {**self.learner.evaluate(), "model_trainings": self.counters.trainings}

    def summary(self, row: dict[str, Any]) -> str:
        return (f"return {row['eval_return']:9.1f} ± {row['eval_return_std']:7.1f} | "
                f"k {row.get('rollout_length', 0)} | model mse {row.get('model_holdout_mse', math.nan):.4g} | "
                f"resets {row['reset_count']}")


def _fixed_subset(cfg: MBPOConfig, dims: tuple[int, int], device: torch.device) -> dict[str, torch.Tensor]:
    """``diag.batch`` transitions of the reserved buffer, drawn once (from the run's seed, with
    a generator of their own) so every model training is measured on the same states."""
    data, meta = load_replay(cfg.diag.reserved_buffer, cfg.env, dims)
    gen = torch.Generator().manual_seed(cfg.seed + 7919)
    n = min(cfg.diag.batch, meta["size"])
    idx = torch.randperm(meta["size"], generator=gen)[:n]
    return {k: v[idx].to(device) for k, v in data.items()}
