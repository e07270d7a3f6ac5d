"""MBPO with world model resetting: Algorithm 1 of the paper, and the parts it is made of.

:func:`train` is Algorithm 1; :class:`MBPO` composes, for a run of S >= 1 seeds, their run
shells (``run/shell.py``), the SAC learner in their Box envs (``agents/offpolicy.py``), one
dynamics ensemble of S seeds and its trainer (``mbpo/trainer.py``), each seed's D_model and
batch mixer, and owns the steps the loop calls. Each step returns declared metrics, one dict
per seed.
"""

from __future__ import annotations

import functools
import math
from typing import Any

from primacy.agents.offpolicy import AGENT_METRICS, OffPolicyLearner, transition_bytes
from primacy.data.replay import ReplayBuffer
from primacy.data.replay_file import fixed_subset
from primacy.envs import target_entropy, termination_fn
from primacy.envs.user_termination import load_termination
from primacy.mbpo.cadence import Cadence
from primacy.mbpo.config import TERMINATION_AUTO, TERMINATION_LEARNED, TERMINATION_NEVER, MBPOConfig, ResetTarget
from primacy.mbpo.learned_termination import TERM_METRICS, TerminationHead, make_term_optimizer, train_termination
from primacy.mbpo.mixing import BatchMixer
from primacy.mbpo.model_learner import MODEL_METRICS, ModelLearner
from primacy.mbpo.rollout import branched_rollout, model_buffer_capacity, rollout_batch, rollout_length
from primacy.mbpo.schedule_hook import ScheduleHook, SchedulePlugin
from primacy.metrics.model_error import model_errors
from primacy.metrics.plasticity import plasticity_metrics
from primacy.nn.ensemble import precision_note
from primacy.nn.seed_slices import seed_views
from primacy.run.memory import human
from primacy.run.metrics import Metric, PerSeed
from primacy.run.rundir import RunDir
from primacy.run.seeding import init_per_seed, same_but_seed
from primacy.run.shell import end_steps, evaluate_first, group_shells, start_shells

__all__ = ["MBPO", "METRICS", "train"]

_ERR = {"recent": "the newest diag.batch D_env transitions", "uniform": "diag.batch uniform D_env transitions",
        "reserved": "diag.batch fixed transitions of diag.reserved_buffer (Sec. 4.2)"}

METRICS = [
    *AGENT_METRICS[:3],
    *MODEL_METRICS,
    *[Metric(f"model_{e}_{name}", f"{e.upper()} (Appendix A) on {where}")
      for name, where in _ERR.items() for e in ("mmse", "vme")],
    *plasticity_metrics("model", "on standardised inputs of a uniform D_env batch"),
    Metric("rollout_length", "rollout length k of the last rollout event"),
    Metric("rollout_mean_length", "model transitions added per start state in the last rollout event"),
    Metric("rollout_buffer_size", "transitions in D_model"),
    *AGENT_METRICS[3:],
]


def train(run: MBPO) -> None:
    """Algorithm 1 (MBPO with model reset) for every seed of ``run``, from its env step to ``cfg.total_steps``.

    Where the order follows official MBPO and the paper's code rather than the listing of
    Algorithm 1: the listing rolls out and updates the agent at every step and trains the
    model after them. Here the model trains first when due (every ``train_every / utd_mult``
    steps, on D_env including the step just taken), rollouts come right after it (coupled, as
    the paper's code does; or every ``rollout.every`` steps), and only then the agent updates,
    so the agent always learns from rollouts of the freshest model. The reset comes last, as in
    the listing; a rollout that finds the reset (stale) model retrains it first, so a reset
    model is never rolled out before it has been retrained (REFERENCE §1). A schedule hook
    (``mbpo/schedule_hook.py``, e.g. a learned hyper-controller) decides after the model training, so
    it sees the newest holdout loss and acts on this step's rollout and agent updates.
    """
    cfg, when = run.cfg, run.cadence
    while run.step < cfg.total_steps:
        metrics, evaluated = run.learner.env_step(), None  # act (random during warm-up), add to D_env
        step = run.step
        if when.model(step):
            metrics |= run.train_model()  # maximum likelihood on D_env, early stopping, elites
        if run.schedule is not None and run.schedule.due(step):
            metrics |= [run.schedule.decide(step, run, metrics[0])]  # a plug-in moves real ratio, agent UTD, k
        if when.rollout(step):
            metrics |= run.rollout()  # k-step branched rollouts from D_env into D_model
        if when.learning(step):
            metrics |= run.update_agent(run.agent_utd)  # U_a SAC updates on D_env ∪ D_model
        if when.reset(step, run.learner.counters[0].resets):  # never at the last step
            if cfg.eval.before_reset:  # this step's evaluation measures the agent before the reset (paper's code)
                evaluated = evaluate_first(run.shells, run.evaluate)
            metrics |= run.reset()  # the paper's world model reset (or the agent reset)
        end_steps(run.shells, metrics, run.evaluate, evaluated)  # evaluation, metrics row, checkpoint, progress
    run.learner.finish()


class MBPO:
    """The parts of an MBPO run of ``S`` seeds (a single run: one) and the steps Algorithm 1 is made of.

    Each seed has its own shell and run directory, env, D_env, D_model, generators and counters; one
    SAC and one dynamics ensemble carry every seed on a leading axis, and each seed's checkpoint holds
    its slice of them in the single-run format. Every step returns one metrics dict per seed.

    Args:
        cfgs: the resolved config of each seed (equal but for ``seed`` and ``run.*``).
        run_dirs: each seed's (locked) run directory.
        checkpoints: each seed's loaded checkpoint when resuming (restored by :meth:`start`).
        schedule: a plug-in that moves the real ratio, agent UTD and rollout length during the run
            (``mbpo/schedule_hook.py``; one seed only); ``None``: they follow the config.
    """

    def __init__(self, cfgs: list[MBPOConfig], run_dirs: list[RunDir],
                 checkpoints: list[dict[str, Any]] | None = None, schedule: SchedulePlugin | None = None):
        same_but_seed(cfgs)
        self.cfgs, self.cfg = cfgs, cfgs[0]
        cfg, seeds = cfgs[0], len(cfgs)
        learned = cfg.termination == TERMINATION_LEARNED
        metrics = METRICS + (TERM_METRICS if learned else []) + (list(schedule.metrics) if schedule is not None else [])
        self.shells = shells = group_shells(run_dirs, cfgs, metrics, cfg.eval.every, checkpoints)
        self.learner = learner = OffPolicyLearner(cfgs, shells, target_entropy)  # official MBPO's per-env targets
        self.gens, self.diag_gens, dev = learner.gens, learner.diag_gens, shells[0].device
        o, a = learner.obs_dim, learner.act_dim
        model_every = cfg.model.interval
        reset_every = cfg.reset.every  # 0 (never) with reset.target=none
        rollout_every = cfg.rollout_interval
        self.cadence = Cadence.build(cfg.warmup_steps, model_every, rollout_every, reset_every, cfg.total_steps)
        capacity = model_buffer_capacity(cfg.rollout.max_length, cfg.rollout, rollout_every)
        self.model_buffers = [ReplayBuffer(o, a, capacity, dev) for _ in cfgs]
        per = transition_bytes(o, a)
        shells[0].notes.append(f"buffers: D_env {human(cfg.total_steps * per)} ({cfg.total_steps:,} transitions), "
                               f"D_model up to {human(capacity * per)} ({capacity:,} at k={cfg.rollout.max_length}), "
                               "allocated as they fill (each seed's)")
        shells[0].notes.append(precision_note({"agent": cfg.agent.precision, "model": cfg.model.precision}, dev))
        self.model_learner = ModelLearner(o, a, cfg.model, shells, self.gens, graphs=cfg.cuda_graphs)
        self.model = self.model_learner.model
        self.term_head = TerminationHead(o, a, cfg.term, seeds).to(dev) if learned else None
        inits = [learner.agent.init_seed, self.model_learner.init_seed]
        init_per_seed([c.seed for c in cfgs], *inits, *([self.term_head.init_seed] if self.term_head else []))
        if self.term_head is not None:
            self.term_optim = make_term_optimizer(self.term_head)
            self.term_fns = [self.term_head.fn(s) for s in range(seeds)]
            for shell, head, optim in zip(shells, seed_views(self.term_head, seeds), seed_views(self.term_optim, seeds),
                                          strict=True):
                shell.declare(term_head=head, term_optim=optim)
                shell.watch("termination head", self.term_head.parameters)
        else:
            fn = (termination_fn(cfg.env) if cfg.termination == TERMINATION_AUTO else termination_fn("never")
                  if cfg.termination == TERMINATION_NEVER else load_termination(cfg.termination))
            self.term_fns = [fn] * seeds
        self.mixers = [BatchMixer(env, model, cfg.real_ratio, cfg.agent.batch_size)
                       for env, model in zip(learner.env_buffers, self.model_buffers, strict=True)]
        self.reserved = [fixed_subset(c.diag.reserved_buffer, c.env, (o, a), c.seed, c.diag.batch, dev,
                                     c.diag.reserved_last)
                         if cfg.diag.reserved_buffer else None for c in cfgs]
        for shell, buffer in zip(shells, self.model_buffers, strict=True):
            shell.declare(model_buffer=buffer)
            shell.summary = self.summary
        self.schedule: ScheduleHook | None = None
        if schedule is not None:
            self.schedule = schedule.build(self)
            shells[0].declare(**{schedule.name: self.schedule})
            shells[0].after_save.append(self.schedule.after_save)

    @property
    def step(self) -> int:
        """Env steps taken (by every seed)."""
        return self.shells[0].step

    def start(self) -> None:
        """Start every seed's shell (on resume: restore each seed's parts)."""
        start_shells(self.shells)

    def train(self) -> None:
        """Algorithm 1 from the current step (what the run launcher calls)."""
        train(self)

    # ------------------------------------------------------------------ model
    def train_model(self) -> PerSeed:
        """Fit every seed's ensemble on all of its D_env (early stopping, per-member best weights, elites)."""
        data = [buffer.all() for buffer in self.learner.env_buffers]
        out = self.model_learner.train(data)
        if self.term_head is not None:  # after the model, on the same D_env and generators
            term = train_termination(self.term_head, self.term_optim, data, self.cfg.model, self.gens)
            out = [{**st, **{f"model_{k}": float(v) for k, v in t.items()}} for st, t in zip(out, term, strict=True)]
        return PerSeed({**st, **self.diagnostics(s)} for s, st in enumerate(out))

    def diagnostics(self, s: int) -> dict[str, float]:
        """Seed ``s``'s MMSE and VME (Appendix A) on the newest and on uniformly drawn D_env transitions (and
        on the reserved buffer, Sec. 4.2), and plasticity of model, critic and actor on the uniform batch;
        sent to TensorBoard at once."""
        diag, n, env_buffer, gen = self.cfg.diag, self.cfg.diag.batch, self.learner.env_buffers[s], self.diag_gens[s]
        if not (diag.model_error or diag.plasticity):
            return {}
        out: dict[str, float] = {}
        uniform = env_buffer.sample(n, gen)
        if diag.model_error:
            batches = {"recent": env_buffer.recent(n), "uniform": uniform}
            reserved = self.reserved[s]
            if reserved is not None:
                batches["reserved"] = reserved
            for name, batch in batches.items():
                for k, v in model_errors(self.model, self.learner.agent, batch, gen, seed=s).items():
                    out[f"model_{k}_{name}"] = v
        if diag.plasticity:
            out.update(self.model_learner.plasticity(s, uniform, diag.dormant_threshold))
            out.update(self.learner.plasticity(s, uniform))
        self.shells[s].scalars(out)
        return out

    def rollout(self) -> PerSeed:
        """Each seed's branched rollouts of length k into its D_model (retrains a stale model first); k
        follows the schedule of epochs, or the schedule hook's setting."""
        metrics = self.train_model() if self.model_learner.counters[0].stale else PerSeed.empty(len(self.shells))
        if self.schedule is not None:
            k = self.schedule.knobs.rollout_length
        else:
            k = rollout_length(self.step - self.cfg.warmup_steps, self.cfg.rollout)  # epochs from warm-up end
        every, agent = self.cadence.rollout.every, self.learner.agent
        for s, (buffer, env_buffer) in enumerate(zip(self.model_buffers, self.learner.env_buffers, strict=True)):
            buffer.set_capacity(model_buffer_capacity(k, self.cfg.rollout, every))
            out = branched_rollout(self.model, functools.partial(agent.act, seed=s), env_buffer, buffer,
                                   rollout_batch(self.cfg.rollout, every), k, self.term_fns[s], self.gens[s], seed=s)
            metrics[s] |= {"rollout_length": k, "rollout_mean_length": out["mean_length"],
                           "rollout_buffer_size": len(buffer)}
        return metrics

    # ------------------------------------------------------------------ agent
    @property
    def agent_utd(self) -> int:
        """SAC updates per env step: ``agent.utd``, or the schedule hook's setting."""
        return self.cfg.agent.utd if self.schedule is None else self.schedule.knobs.agent_utd

    def update_agent(self, n: int) -> PerSeed:
        """``n`` SAC updates of every seed on batches of ``real_ratio`` D_env and the rest D_model data."""
        if self.schedule is not None:  # the hook's ratio (restored with it on resume)
            for mixer in self.mixers:
                mixer.real_ratio = self.schedule.knobs.real_ratio
        return self.learner.update(n, self.mixers)

    # ------------------------------------------------------------------ reset
    def reset(self) -> PerSeed:
        """Reset every seed's world model (the paper's method) or agent, and log the events."""
        if self.cfg.reset.target is ResetTarget.agent:
            return self.learner.reset_agent()
        reports = self.model_learner.reset(self.cfg.reset)  # the reset config is a ResetSpec (layers, members, ...)
        return PerSeed(self.learner.record_reset(s, "model", r.describe()) for s, r in enumerate(reports))

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, s: int) -> dict[str, Any]:
        return {**self.learner.evaluate(s), "model_trainings": self.model_learner.counters[s].trainings}

    def summary(self, row: dict[str, Any]) -> str:
        return (f"return {row['eval_return']:9.1f} ± {row['eval_return_std']:7.1f} | "
                f"k {row.get('rollout_length', 0)} | model mse {row.get('model_holdout_mse', math.nan):.4g} | "
                f"resets {row['reset_count']}")
