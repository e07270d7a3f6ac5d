"""The one algorithm registry, used by the CLI, sweeps and reports.

An :class:`Algorithm` names its config class, where its run is built (imported only when
a run starts), its preset folder and how an env id maps to a preset file, and its
env-dependent checks. A new algorithm adds one entry here (see ``docs/new-algorithm.md``).
MBPO's entry is MBPO with its AutoMBPO schedule plug-in (``autombpo/plugin.py``). Programs that
run many runs (the AutoMBPO controller training, sweeps) are drivers above this registry: the
command line knows them (``api.program``), this module does not.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from primacy.errors import ConfigError
from primacy.run.score import RETURN, Report, Score

__all__ = ["ALGORITHMS", "DEFAULT_ALGORITHM", "Algorithm", "algorithm", "domain_preset_name", "gym_preset_name"]


def gym_preset_name(env_id: str) -> str:
    """Preset file stem for a gymnasium id: ``Hopper-v5`` → ``hopper``."""
    return env_id.split("/")[-1].split("-")[0].lower()


@dataclass(frozen=True)
class Algorithm:
    """One trainable algorithm.

    Attributes:
        name: what ``primacy train NAME`` takes.
        summary: one line for ``--help``.
        config: the root config dataclass (its defaults are the algorithm's defaults).
        runner: ``"module:Class"`` (or the class itself) that builds a run. With ``seed_axis``,
            ``Class(cfgs, run_dirs, checkpoints)`` builds a run of ``len(cfgs) >= 1`` seeds (``shells``,
            ``start()``, ``train()``); without, ``Class(cfg, run_dir, checkpoint)`` builds a run of one
            seed (``shell``, ``train()``).
        presets: folder under ``primacy/presets/`` with ``<preset>.yaml`` and ``overlays/``.
        preset_for: env id → preset stem.
        check: env-dependent checks before anything is built (raises ``ConfigError``); ``primacy config``
            runs them too.
        check_inputs: checks of what a run reads from other runs (a baseline's run directory), made when
            training starts or resumes, before anything is written, but not by ``primacy config``, which
            prints the resolved settings before those inputs exist.
        score: what its runs are judged by (``run/score.py``): the column, its direction and how the
            learning curve and the report draw and table it.
        artifacts: the files and folders its parts write into a run directory beyond the generic ones,
            as ``"module:CONSTANT"`` (imported only when a run starts; :meth:`artifact_names`).
        seed_axis: whether one run may train several seeds in one process (``seeds=0,1,2``).
        utd_axis: the config key of the model UTD ratio (what a report's best-over-ratios view
            maximises over); empty without a model.
    """

    name: str
    summary: str
    config: type
    runner: str | Callable[..., Any]
    presets: str
    preset_for: Callable[[str], str]
    check: Callable[[Any], None]
    check_inputs: Callable[[Any], None] | None = None
    score: Score = RETURN
    artifacts: tuple[str, ...] = ()
    seed_axis: bool = False
    utd_axis: str = ""

    def artifact_names(self) -> list[str]:
        """The names :attr:`artifacts` refers to (their modules imported now)."""
        return [str(_find(ref)) for ref in self.artifacts]

    def build(self, cfgs: list[Any], run_dirs: list[Any], checkpoints: list[dict[str, Any]] | None) -> Any:
        """The run of ``cfgs`` (one per seed) in ``run_dirs``, restored from ``checkpoints`` when resuming."""
        if self.seed_axis:
            return _find(self.runner)(cfgs, run_dirs, checkpoints)
        if len(cfgs) != 1:
            raise ConfigError(f"seeds= (several seeds in one process) is not built for {self.name}; "
                              f"train one seed per process (seed=N, or a sweep)")
        return _OneSeed(_find(self.runner)(cfgs[0], run_dirs[0], (checkpoints or [None])[0]))


class _OneSeed:
    """A run of one seed built as ``Class(cfg, run_dir, checkpoint)``, seen as a run of ``shells`` (its other
    attributes are the run's)."""

    def __init__(self, run: Any):
        self.run, self.shells = run, [run.shell]

    def __getattr__(self, name: str) -> Any:
        return getattr(self.run, name)

    def start(self) -> None:
        self.run.shell.start()

    def train(self) -> None:
        self.run.train()


def _find(where: str | Callable[..., Any]) -> Any:
    if callable(where):
        return where
    module, _, attr = where.partition(":")
    return getattr(importlib.import_module(module), attr)


def _check_mbpo(cfg: Any) -> None:
    from primacy.autombpo.plugin import check_controlled_mbpo

    check_controlled_mbpo(cfg)


def _check_sac(cfg: Any) -> None:
    from primacy.agents.offpolicy import check_offpolicy

    check_offpolicy(cfg)


def _check_dreamer(cfg: Any) -> None:
    from primacy.dreamer.validate import check_dreamer

    check_dreamer(cfg)


def _check_probe(cfg: Any) -> None:
    from primacy.probe.loop import check_probe

    check_probe(cfg)


AGENT_ARTIFACTS = ("primacy.agents.policy_file:POLICY_FILE", "primacy.data.replay_file:REPLAY_FILE")
"""What a run of an off-policy agent leaves beside the generic files: its actor and its D_env."""

MODEL_ERROR = Score("model_mse_new", higher_is_better=False, label="model MSE on the next window",
                    x_label="stream transitions", spread="± std over runs", log_scale=True, report=Report.errors,
                    curves=(("model_mse_new", "model MSE on the next window (not trained on)"),
                            ("model_mse_buffer", "model MSE on D_env"),
                            ("model_mse_reserved", "model MSE on the reserved buffer")))
"""The probe's score: the world model's error on the next window of its stream (no agent, no returns)."""


def domain_preset_name(env_id: str) -> str:
    """Preset file stem for ``dmc/walker-walk`` → ``dmc``, ``atari/pong`` → ``atari``."""
    return env_id.split("/", 1)[0].lower()


def _registry() -> dict[str, Algorithm]:
    from primacy.autombpo.config import ControlledMBPOConfig
    from primacy.dreamer.config import DreamerConfig
    from primacy.modelfree.config import SACRunConfig
    from primacy.probe.config import ProbeConfig

    return {
        "mbpo": Algorithm("mbpo", "MBPO with world model resetting (Algorithm 1)", ControlledMBPOConfig,
                          "primacy.autombpo.plugin:build_mbpo", "mbpo", gym_preset_name, _check_mbpo,
                          artifacts=(*AGENT_ARTIFACTS, "primacy.autombpo.schedule:DECISIONS_FILE"),
                          seed_axis=True, utd_axis="model.utd_mult"),
        "sac": Algorithm("sac", "SAC alone with high UTD and agent resets (Fig. 2)", SACRunConfig,
                         "primacy.modelfree.loop:SACAlone", "sac", gym_preset_name, _check_sac,
                         artifacts=AGENT_ARTIFACTS, seed_axis=True),
        "dreamer": Algorithm("dreamer", "DreamerV2 with transition-predictor resetting (DMC, Atari 100k)",
                             DreamerConfig, "primacy.dreamer.loop:Dreamer", "dreamer", domain_preset_name,
                             _check_dreamer, utd_axis="utd_mult"),
        "probe": Algorithm("probe", "the world model alone on a recorded stream: its primacy bias and the reset's "
                           "effect, no agent", ProbeConfig, "primacy.probe.loop:Probe", "probe",
                           gym_preset_name, _check_probe, score=MODEL_ERROR, seed_axis=True,
                           utd_axis="model.utd_mult"),
    }


ALGORITHMS: dict[str, Algorithm] = _registry()

DEFAULT_ALGORITHM = "mbpo"
"""What a sweep group runs when neither it nor its preset names an ``algo``."""


def algorithm(name: str) -> Algorithm:
    """The registry entry of ``name`` (``ConfigError`` when there is none)."""
    if name not in ALGORITHMS:
        raise ConfigError(f"unknown algorithm {name!r}; choose one of {sorted(ALGORITHMS)}")
    return ALGORITHMS[name]
