"""The primacy-bias probe: a dynamics ensemble trained along a recorded stream, no agent.

:class:`Probe` feeds each seed's D_env one transition of the stream per step and composes MBPO's
world model part (``mbpo/model_learner.py``: the ensemble, its optimizer, the one trainer, counters,
reset) with MBPO's cadence (``mbpo/cadence.py``: a training at the end of the warm-up, then every
``train_every / utd_mult`` steps, on all of D_env); it resets the model as MBPO's ``reset.target=model``
does (the same :class:`~primacy.nn.reset.ResetSpec`),
and after every training measures, per seed:

- ``model_mse_new`` / ``model_mmse_new``: on the next ``diag.window`` transitions of the stream,
  which the model has not trained on (the data the primacy bias is about: what comes next);
- ``model_mse_buffer`` / ``model_mmse_buffer``: on ``diag.batch`` uniform D_env transitions;
- ``model_mse_reserved`` / ``model_mmse_reserved``: on ``diag.batch`` fixed transitions of
  ``diag.reserved_buffer`` (the paper's near-optimal buffer, Sec. 4.2), when given;
- the model's plasticity (dormant units, parameter norm, srank) on the uniform batch;
- at the fed steps of ``refit.at``, the plasticity test (:meth:`Probe.refit`): the run's model and a fresh one
  trained apart from the run on the same D_env until early stopping, each scored on the next window and the
  holdout (``refit_*``; ``refit_step`` says which test a row's numbers are from).

``mse`` is the squared error of each member's mean next state, averaged over members (no sampling
noise); ``mmse`` is the paper's MMSE (Appendix A: each member samples). Rows of ``metrics.csv``
come every ``diag.every`` transitions and show the latest training's numbers. A run resumes exactly:
its checkpoint holds the model, its optimizer, D_env, counters and generators; the stream position
is the step.
"""

from __future__ import annotations

import copy
import math
from dataclasses import replace
from typing import Any

import torch

from primacy.data.replay import ReplayBuffer
from primacy.data.replay_file import fixed_subset, load_replay
from primacy.errors import ArtifactError, ConfigError
from primacy.mbpo.cadence import Cadence
from primacy.mbpo.dynamics import ProbabilisticEnsemble
from primacy.mbpo.model_learner import MODEL_METRICS, ModelLearner
from primacy.mbpo.trainer import make_optimizer, train_ensemble
from primacy.metrics.model_error import mmse, sample_next_obs
from primacy.metrics.plasticity import plasticity_metrics
from primacy.probe.config import ProbeConfig
from primacy.run.metrics import Metric, PerSeed
from primacy.run.rundir import RunDir
from primacy.run.seeding import init_per_seed, same_but_seed
from primacy.run.shell import end_steps, group_shells, start_shells

__all__ = ["METRICS", "REFIT_METRICS", "Probe", "check_probe", "train"]

_WHERE = {"new": "the next diag.window transitions of the stream (not trained on)",
          "buffer": "diag.batch uniform D_env transitions",
          "reserved": "diag.batch fixed transitions of diag.reserved_buffer (Sec. 4.2)"}

METRICS = [
    *[Metric(f"model_{kind}_{name}", f"{what} on {where}")
      for name, where in _WHERE.items()
      for kind, what in (("mse", "squared error of the members' mean next state, mean over members"),
                         ("mmse", "MMSE (Appendix A: each member samples its next state)"))],
    *MODEL_METRICS,
    *plasticity_metrics("model", "on standardised inputs of a uniform D_env batch"),
    Metric("reset_count", "resets so far"),
]

REFIT_METRICS = [
    Metric("refit_step", "fed step of the latest plasticity test (refit.at); the refit_* numbers are from then"),
    *[Metric(f"refit_{who}_{name}", f"{what}, {whose}")
      for who, whose in (("continued", "the run's model trained on (with its optimizer state)"),
                         ("fresh", "a freshly initialised model"))
      for name, what in (("mse_new", "squared error of the members' mean next state on the next diag.window "
                                     "transitions, mean over members"),
                         ("holdout_mse", "holdout MSE of the mean prediction, mean over the elites"),
                         ("updates", "gradient steps of its training to early stopping"))],
]
"""The plasticity test's columns (only in a run with ``refit.at``)."""


def check_probe(cfg: ProbeConfig) -> None:
    """One-line refusals before anything is built: a missing or foreign stream, or one too short."""
    from primacy.data.replay_file import replay_meta

    if not cfg.stream:  # here, not in the config: a sweep checks its configs before the stream is recorded
        raise ConfigError("stream= is required: a replay.npz, or a run dir holding one (replay.save=true)")
    try:
        meta = replay_meta(cfg.stream, cfg.env)
        if cfg.diag.reserved_buffer:
            reserved = replay_meta(cfg.diag.reserved_buffer, cfg.env, (meta["obs_dim"], meta["act_dim"]))
            if cfg.diag.reserved_last > reserved["size"]:
                raise ConfigError(f"diag.reserved_last={cfg.diag.reserved_last:,} is more than the "
                                  f"{reserved['size']:,} transitions of {reserved['path']}")
    except ArtifactError as exc:
        raise ConfigError(str(exc)) from None
    need = cfg.stride * (cfg.total_steps + cfg.diag.window)
    if meta["size"] < need:
        raise ConfigError(f"stream {meta['path']} holds {meta['size']:,} transitions; total_steps={cfg.total_steps:,} "
                          f"and diag.window={cfg.diag.window:,} at stride={cfg.stride} need {need:,}")


def train(run: Probe) -> None:
    """Feed the stream to every seed's D_env, training and resetting the model as MBPO's loop does."""
    when = run.cadence
    while run.step < run.cfg.total_steps:
        metrics = run.feed()  # the next transition of the stream into D_env
        step = run.step
        if when.model(step):
            metrics |= run.train_model()  # MBPO's training rule on all of D_env, then the measurements
        if step in run.cfg.refit.at:
            metrics |= run.refit()  # the plasticity test, apart from the run
        if when.reset(step, run.counters[0].resets):  # never at the last step
            metrics |= run.reset()  # the paper's world model reset, last, as in MBPO's loop
        end_steps(run.shells, metrics, lambda s: {})


class Probe:
    """The parts of a probe of ``S`` seeds (a single run: one): shells, D_env buffers, one ensemble of S seeds.

    Args:
        cfgs: each seed's resolved config (equal but for ``seed`` and ``run.*``).
        run_dirs: each seed's (locked) run directory.
        checkpoints: each seed's loaded checkpoint when resuming.
    """

    def __init__(self, cfgs: list[ProbeConfig], run_dirs: list[RunDir],
                 checkpoints: list[dict[str, Any]] | None = None):
        same_but_seed(cfgs)
        self.cfgs, self.cfg = cfgs, cfgs[0]
        cfg = cfgs[0]
        check_probe(cfg)
        self.shells = shells = group_shells(run_dirs, cfgs, METRICS + (REFIT_METRICS if cfg.refit.at else []),
                                            cfg.diag.every, checkpoints)
        dev = shells[0].device
        stream, meta = load_replay(cfg.stream, cfg.env, device=dev)
        self.stream = {k: v[:: cfg.stride] for k, v in stream.items()}  # what is fed, in order
        o, a = self.dims = meta["obs_dim"], meta["act_dim"]
        shells[0].notes.append(f"stream: {meta['path']} ({meta['size']:,} transitions of {meta['env']}); feeding "
                               f"{cfg.total_steps:,}" + (f" (every {cfg.stride}th)" if cfg.stride > 1 else "")
                               + f", each training scored on the next {cfg.diag.window:,} fed")
        self.gens = [sh.seeds["main"] for sh in shells]
        self.diag_gens = [sh.seeds["diag"] for sh in shells]
        self.env_buffers = [ReplayBuffer(o, a, cfg.total_steps, dev, grow_on_load=True) for _ in cfgs]
        self.model_learner = ModelLearner(o, a, cfg.model, shells, self.gens, counters_key="probe_counters",
                                          resets=0)  # the name and counts its checkpoints have always had
        self.model = self.model_learner.model
        init_per_seed([c.seed for c in cfgs], self.model_learner.init_seed)
        self.cadence = Cadence.build(cfg.warmup_steps, cfg.model.interval, 0, cfg.reset.every, cfg.total_steps)
        self.reserved = [fixed_subset(c.diag.reserved_buffer, c.env, (o, a), c.seed, c.diag.batch, dev,
                                     c.diag.reserved_last)
                         if cfg.diag.reserved_buffer else None for c in cfgs]
        self.counters = self.model_learner.counters
        for shell, buffer in zip(shells, self.env_buffers, strict=True):
            shell.declare(env_buffer=buffer)
            shell.summary = self.summary

    @property
    def step(self) -> int:
        """Stream transitions fed (to every seed)."""
        return self.shells[0].step

    def start(self) -> None:
        start_shells(self.shells)

    def train(self) -> None:
        train(self)

    def feed(self) -> PerSeed:
        """Add stream transition ``step`` to every seed's D_env; every shell's step advances."""
        row = {k: v[self.step: self.step + 1] for k, v in self.stream.items()}
        for buffer, shell in zip(self.env_buffers, self.shells, strict=True):
            buffer.add_batch(row)
            shell.step += 1
        return PerSeed.empty(len(self.shells))

    def train_model(self) -> PerSeed:
        """Fit every seed's ensemble on all of its D_env (MBPO's :func:`train_ensemble`), then measure it."""
        stats = self.model_learner.train([buffer.all() for buffer in self.env_buffers])
        return PerSeed({**st, **self.measure(s)} for s, st in enumerate(stats))

    @torch.no_grad()
    def measure(self, s: int) -> dict[str, float]:
        """Seed ``s``'s errors on the next window, on D_env and on the reserved buffer, and its plasticity."""
        cfg, gen = self.cfg, self.diag_gens[s]
        uniform = self.env_buffers[s].sample(cfg.diag.batch, gen)
        new = {k: v[self.step: self.step + cfg.diag.window] for k, v in self.stream.items()}
        reserved = self.reserved[s]
        batches = {"new": new, "buffer": uniform, **({"reserved": reserved} if reserved else {})}
        out: dict[str, float] = {}
        for name, batch in batches.items():
            mean, logvar = self.model(batch["obs"], batch["act"], seed=s)
            out[f"model_mse_{name}"] = _mean_mse(batch, mean)
            out[f"model_mmse_{name}"] = float(mmse(sample_next_obs(batch["obs"], mean, logvar, gen),
                                                   batch["next_obs"]))
        if cfg.diag.plasticity:
            out.update(self.model_learner.plasticity(s, uniform, cfg.diag.dormant_threshold))
        self.shells[s].scalars(out)
        return out

    def refit(self) -> PerSeed:
        """The plasticity test at this step (``refit.*``): does the model trained on since the start still fit
        its data as well as a new one can? A copy of each seed's ensemble (with its optimizer state) and a
        fresh one (initial weights from a generator of its own) train on the seed's D_env with MBPO's rule,
        patience ``refit.patience``, until early stopping or ``refit.max_updates`` steps, with the same holdout
        split, bootstraps and minibatches (one generator seeded by seed and step, drawn anew for each); both are
        scored on the next window and on that holdout. Nothing of the run changes: not its model, optimizer or
        generators (the fresh one is built under a forked global RNG)."""
        cfg, step, dev = self.cfg, self.step, self.shells[0].device
        rule = replace(cfg.model, early_stopping=True, patience=cfg.refit.patience,
                       max_updates=cfg.refit.max_updates, max_epochs=0)
        seeds = [c.seed for c in self.cfgs]

        def generators(k: int) -> list[torch.Generator]:
            return [torch.Generator(device=dev).manual_seed((seed * 1_000_003 + step) * 2 + k) for seed in seeds]

        continued = copy.deepcopy(self.model)
        continued_optim = make_optimizer(continued, rule)
        continued_optim.load_state_dict(copy.deepcopy(self.model_learner.optim.state_dict()))  # else shared
        with torch.random.fork_rng(devices=[]):
            fresh = ProbabilisticEnsemble(*self.dims, rule, seeds=len(seeds)).to(dev)
        for s, gen in enumerate(generators(1)):
            fresh.init_seed(s, gen)
        data = [buffer.all() for buffer in self.env_buffers]
        new = {k: v[step: step + cfg.diag.window] for k, v in self.stream.items()}
        out = [{"refit_step": float(step)} for _ in seeds]
        for who, model, optim in (("continued", continued, continued_optim),
                                  ("fresh", fresh, make_optimizer(fresh, rule))):
            stats = train_ensemble(model, optim, data, rule, generators(0))
            with torch.no_grad():
                for s, (st, row) in enumerate(zip(stats, out, strict=True)):
                    row[f"refit_{who}_mse_new"] = _mean_mse(new, model(new["obs"], new["act"], seed=s)[0])
                    row[f"refit_{who}_holdout_mse"] = float(st["holdout_mse"])
                    row[f"refit_{who}_updates"] = float(st["updates"])
        for shell, row in zip(self.shells, out, strict=True):
            shell.scalars(row)
            shell.say(f"plasticity test: next-window MSE of the model trained on {row['refit_continued_mse_new']:.4g}, "
                      f"of a fresh one {row['refit_fresh_mse_new']:.4g}")
        return PerSeed(out)

    def reset(self) -> PerSeed:
        """The paper's world model reset of every seed's ensemble (``reset.*``: layers, members, alpha, optimizer)."""
        out = PerSeed()
        for shell, counters, report in zip(self.shells, self.counters, self.model_learner.reset(self.cfg.reset),
                                           strict=True):
            counters.resets += 1
            shell.event(report.describe(), target="model", count=counters.resets)
            out.append({"reset_count": counters.resets})
        return out

    def summary(self, row: dict[str, Any]) -> str:
        new, buffer = row.get("model_mse_new", math.nan), row.get("model_mse_buffer", math.nan)
        if not math.isfinite(new):  # a row before the first training (warmup_steps)
            return f"model not trained yet (first training at step {self.cfg.warmup_steps}) | resets 0"
        return f"model mse new {new:.4g} | buffer {buffer:.4g} | resets {row.get('reset_count', 0)}"


def _mean_mse(batch: dict[str, torch.Tensor], mean: torch.Tensor) -> float:
    """Squared error of each member's mean next state (``obs`` + its predicted change), mean over members."""
    return float(mmse(batch["obs"].unsqueeze(0) + mean[..., 1:], batch["next_obs"]))
