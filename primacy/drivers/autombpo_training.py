"""``primacy train autombpo``: training the AutoMBPO controller in stages (Lai et al. 2021).

Each stage (one "step" of the run shell, one row of ``metrics.csv``, one checkpoint):

1. the current controller is frozen into ``stages/stage-NN/controller.pt`` with this stage's
   exploration ε (falling linearly from 1 to 0 over the first ``ppo.explore`` of the stages);
2. ``runs`` shortened MBPO runs (warm-up + ``epochs`` epochs, the ``mbpo`` settings) are driven
   by it, on the sweep backends (a local process pool or Ray), as a sweep in the stage folder;
3. each run's decisions get their reward-to-go against the baseline curve
   (``drivers/autombpo_episodes.py``), and PPO-clip takes ``ppo.updates`` minibatch steps.

Where this differs from the original, and why:

- a run that fails is retried once (it resumes from its last checkpoint, exactly) and, if it
  fails again, stops the training with its error instead of being skipped silently;
  ``primacy resume`` continues from the last finished stage;
- the best controller (``controller.pt`` in the run dir) is the one whose stage scored best
  among the stages run without exploration (ε = 0), as it will be used; when no stage ran
  with ε = 0 it is the last controller;
- the decisions record their behaviour probability (ε-mixture, ``controller.py``) and the real
  ratio has a floor (``knobs.py``);
- the three settings are heads of one network trained together, each head seeing the whole
  state; the original trains one controller per setting on its MuJoCo tasks, one after
  another, each seeing the shared features and its own setting (``controller.py``).

As the original: a head whose setting cannot move within its bounds (k on Walker2d and
HalfCheetah, whose rollout length is 1) is left out of PPO's loss, and PPO's minibatches are
drawn without replacement.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from primacy.autombpo.config import AutoMBPOTrainConfig
from primacy.autombpo.controller import Controller, ppo_clip_loss
from primacy.autombpo.controller_file import CONTROLLER_FILE, write_controller
from primacy.autombpo.knobs import HEADS
from primacy.autombpo.state import STATE_DIM
from primacy.config import build_config
from primacy.drivers.autombpo_episodes import Curve, Episode, baseline_curve, read_episode
from primacy.drivers.sweep.runner import run_sweep
from primacy.drivers.sweep.spec import RunSpec, SweepSpec
from primacy.drivers.sweep.sweepdir import SweepDir
from primacy.errors import ConfigError, RunError
from primacy.run.algorithm import only_seed
from primacy.run.checkpoint import atomic_write
from primacy.run.counters import Counters
from primacy.run.metrics import Metric
from primacy.run.rundir import RunDir
from primacy.run.shell import RunShell

__all__ = ["METRICS", "STAGES", "ControllerTraining", "check_autombpo", "check_baseline",
           "episode_settings", "minibatch", "trained_heads"]

STAGES = "stages"
"""The run dir's folder of stage sweeps, ``stages/stage-NN/`` (each a sweep directory)."""

METRICS = [
    Metric("stage_score", "mean over the stage's runs of their summed rewards (return above the baseline / scale)"),
    Metric("stage_score_std", "standard deviation of the runs' summed rewards"),
    Metric("stage_final_return", "mean final evaluation return of the stage's runs"),
    Metric("stage_epsilon", "exploration epsilon of the stage"),
    Metric("stage_decisions", "decisions of the stage's runs (PPO's batch)"),
    Metric("best_score", "best stage score among stages run with epsilon 0 so far"),
    Metric("best_stage", "the stage of the kept controller (controller.pt)"),
    Metric("ppo_loss", "mean PPO-clip loss over the stage's updates (sum over the heads)"),
    Metric("ppo_clip_fraction", "share of the last update's decisions whose ratio was clipped"),
    *[Metric(f"final_{h}", f"mean over the runs of the last decision's {h.replace('_', ' ')}") for h in HEADS],
]


_PLACEHOLDER = "autombpo.controller=(each stage's controller)"  # lets autombpo.* settings resolve


def episode_settings(cfg: AutoMBPOTrainConfig) -> list[str]:
    """The settings every MBPO run of the training shares (its budget: warm-up + ``epochs``)."""
    base = build_config("mbpo", [f"env={cfg.env}", *cfg.mbpo, _PLACEHOLDER], check=False)
    steps = base.warmup_steps + cfg.epochs * base.rollout.epoch_length
    return [f"env={cfg.env}", *cfg.mbpo, f"total_steps={steps}"]


def _episode_budget(cfg: AutoMBPOTrainConfig) -> tuple[int, int]:
    mbpo = build_config("mbpo", [*episode_settings(cfg), _PLACEHOLDER], check=False)
    return mbpo.warmup_steps, mbpo.total_steps


def check_autombpo(cfg: AutoMBPOTrainConfig) -> None:
    """The MBPO settings resolve (and fit the env)."""
    settings = episode_settings(cfg)  # every setting resolves (autombpo.* with a controller to come)
    build_config("mbpo", [s for s in settings if not s.startswith("autombpo.")], check=True)  # fits the env


def check_baseline(cfg: AutoMBPOTrainConfig) -> None:
    """The baseline is a finished MBPO run on the env whose curve covers the training runs (checked when
    training starts, so ``primacy config autombpo`` prints the settings before the baseline exists)."""
    if not cfg.baseline:
        raise ConfigError("baseline is required: the run dir of a finished MBPO run on this env "
                          f"(e.g. `primacy train mbpo env={cfg.env} model.utd_mult=10`)")
    _, steps = _episode_budget(cfg)
    baseline_curve(cfg.baseline, cfg.env, steps)


def minibatch(n: int, size: int, generator: torch.Generator) -> torch.Tensor:
    """``min(size, n)`` distinct decision indices out of ``n`` (without replacement, as the original draws them)."""
    return torch.randperm(n, generator=generator)[:size]


def trained_heads(episodes: list[Episode]) -> list[tuple[int, str]]:
    """``(index, head)`` of the heads PPO trains: those whose setting can move in every episode (the original
    has no head for a setting its config fixes)."""
    return [(j, h) for j, h in enumerate(HEADS) if all(h in e.movable for e in episodes)]


def _epsilon(stage: int, cfg: AutoMBPOTrainConfig) -> float:
    span = cfg.ppo.explore * cfg.stages
    return 0.0 if span <= 0 else max(0.0, 1.0 - stage / span)


class ControllerTraining:
    """The stages of one controller training (what ``primacy train autombpo`` builds), built as every run is
    (``run/algorithm.py``), with one seed."""

    def __init__(self, cfgs: list[AutoMBPOTrainConfig], run_dirs: list[RunDir],
                 checkpoints: list[dict[str, Any]] | None = None):
        cfg, run_dir, checkpoint = only_seed("autombpo", cfgs, run_dirs, checkpoints)
        self.cfg, self.dir = cfg, run_dir
        self.shell = shell = RunShell(run_dir, cfg, METRICS, 1, checkpoint)
        self.shells = [shell]
        self.controller = Controller(STATE_DIM, cfg.ppo.hidden)  # from the run's seeded global stream
        self.optim = torch.optim.Adam(self.controller.parameters(), lr=cfg.ppo.lr)
        self.counters = Counters(best_score=float("-inf"), best_stage=-1)
        shell.declare(controller=self.controller, controller_optim=self.optim, training=self.counters)
        shell.watch("controller", self.controller.parameters)
        shell.summary = lambda row: (f"score {row['stage_score']:+.3f} | eps {row['stage_epsilon']:.2f} | "
                                     f"best stage {row['best_stage']:.0f}")
        self.settings = episode_settings(cfg)
        self.warmup, self.steps = _episode_budget(cfg)
        self.baseline: Curve = baseline_curve(cfg.baseline, cfg.env, self.steps)
        shell.notes.append(f"controller training: {cfg.stages} stages x {cfg.runs} MBPO runs of {self.steps:,} "
                           f"env steps on {cfg.env} ({cfg.backend.value} backend)")

    def start(self) -> None:
        self.shell.start()

    def train(self) -> None:
        if self.shell.step == 0 and not self.dir.checkpoint.exists():
            self.shell.save()  # resumable from the first stage on
        while self.shell.step < self.cfg.stages:
            metrics = self.stage(self.shell.step)
            self.shell.step += 1
            self.shell.end_step(metrics, lambda: {})

    # ------------------------------------------------------------------ one stage
    def stage(self, k: int) -> dict[str, Any]:
        cfg, eps = self.cfg, _epsilon(k, self.cfg)
        folder = self.dir.path / STAGES / f"stage-{k:02d}"
        folder.mkdir(parents=True, exist_ok=True)
        frozen = folder / CONTROLLER_FILE
        write_controller(frozen, self.controller, self.steps, cfg.env, k)
        episodes = self._run_stage(folder, frozen, k, eps)
        scores = torch.tensor([e.score for e in episodes])
        out: dict[str, Any] = {"stage_score": float(scores.mean()),
                               "stage_score_std": float(scores.std()) if len(episodes) > 1 else 0.0,
                               "stage_final_return": sum(e.final_return for e in episodes) / len(episodes),
                               "stage_epsilon": eps, "stage_decisions": sum(len(e.states) for e in episodes)}
        out |= {f"final_{h}": sum(e.final_settings[h] for e in episodes) / len(episodes) for h in HEADS}
        if eps == 0.0 and out["stage_score"] > self.counters.best_score:
            self.counters.best_score, self.counters.best_stage = out["stage_score"], k
            atomic_write(self.dir.path / CONTROLLER_FILE, lambda f: f.write(frozen.read_bytes()))
        out |= self._ppo(episodes)
        if self.counters.best_stage < 0 and k == cfg.stages - 1:  # no stage ran without exploration
            write_controller(self.dir.path / CONTROLLER_FILE, self.controller, self.steps, cfg.env, k + 1)
            self.counters.best_stage = k + 1
        out["best_stage"] = self.counters.best_stage
        if self.counters.best_score > float("-inf"):
            out["best_score"] = self.counters.best_score
        return out

    def _specs(self, k: int, frozen: Path, eps: float) -> SweepSpec:
        runs = []
        for i in range(self.cfg.runs):
            seed = (self.cfg.seed * 1_000_003 + 1 + k * self.cfg.runs + i) % (2**31)
            settings = [*self.settings, f"autombpo.controller={frozen}", f"autombpo.epsilon={eps}",
                        f"seed={seed}"]
            runs.append(RunSpec(f"run{i:02d}", "stage", "mbpo", self.cfg.env, seed, {}, settings))
        return SweepSpec(f"autombpo-stage-{k}", f"AutoMBPO controller training, stage {k}", runs)

    def _run_stage(self, folder: Path, frozen: Path, k: int, eps: float) -> list[Episode]:
        spec, cfg = self._specs(k, frozen, eps), self.cfg
        log = self.shell.log
        assert log is not None, "the shell is started before the stages run"
        echo = log.print
        for attempt in range(2):  # a failed run is retried once: it resumes from its last checkpoint
            status = run_sweep(spec, folder, backend=cfg.backend.value, jobs=cfg.jobs, threads=cfg.threads,
                               address=cfg.address or None, echo=echo, reuse=False)
            failed = {n: s for n, s in status.items() if s.get("state") != "done"}
            if not failed:
                break
            if attempt == 0:
                echo(f"[autombpo] stage {k}: {len(failed)} run(s) failed; retrying them once")
        else:
            name, s = next(iter(failed.items()))
            raise RunError(f"stage {k}: run {name} failed twice ({s.get('error', '?')}); see "
                           f"{SweepDir(folder).log(name)}, then `primacy resume {self.dir.path}`")
        return [read_episode(SweepDir(folder).run_dir(r.name), self.baseline, self.warmup, cfg.ppo.reward_scale)
                for r in spec.runs]

    def _ppo(self, episodes: list[Episode]) -> dict[str, float]:
        """``ppo.updates`` PPO-clip steps on minibatches of the stage's decisions."""
        ppo, gen = self.cfg.ppo, self.shell.seeds["main"]
        states = torch.cat([e.states for e in episodes])
        actions = torch.cat([e.actions for e in episodes])
        old = torch.cat([e.logp for e in episodes])
        adv = torch.cat([e.advantages for e in episodes])
        heads = trained_heads(episodes)
        total, clipped = 0.0, 0.0
        for _ in range(ppo.updates):
            idx = minibatch(len(states), ppo.minibatch, gen)
            logp = self.controller.log_probs(states[idx])
            loss = torch.zeros(())
            clip = torch.zeros(())
            for j, head in heads:  # a head whose setting cannot move is not trained (the original has none)
                new = logp[head].gather(-1, actions[idx, j:j + 1]).squeeze(-1)
                loss = loss + ppo_clip_loss(new, old[idx, j], adv[idx], ppo.clip)
                ratio = torch.exp(new.detach() - old[idx, j])
                clip = clip + ((ratio - 1).abs() > ppo.clip).float().mean() / len(heads)
            self.optim.zero_grad(set_to_none=True)
            loss.backward()
            self.optim.step()
            total += float(loss.detach())
            clipped = float(clip)
        return {"ppo_loss": total / ppo.updates, "ppo_clip_fraction": clipped}
