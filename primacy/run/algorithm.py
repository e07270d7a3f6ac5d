"""What a registry entry is: an :class:`Algorithm` names its config class, where its run is built (imported
only when a run starts), its preset folder, how an env id maps to a preset file, its checks, its score and
its artifacts.

Each algorithm's package defines its own entry (its ``entry.py``); ``primacy/algos.py`` collects them into
the registry, where a plug-in may extend an entry. Every run class is built
the same way, ``Class(cfgs, run_dirs, checkpoints)``, one config, run directory and checkpoint per seed; an
algorithm without a seed axis is built with lists of one and refuses more itself (:func:`only_seed`).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

from primacy.errors import ConfigError
from primacy.run.score import RETURN, Score

__all__ = ["Algorithm", "Ref", "domain_preset_name", "gym_preset_name", "only_seed", "resolve", "several_seeds"]

Ref = str | Callable[..., Any]
"""A callable, or ``"module:name"`` for one imported only when it is used."""

T = TypeVar("T")


def resolve(ref: Ref | str) -> Any:
    """What ``ref`` names: itself when it is not a string, else ``name`` of ``module`` (imported now)."""
    if not isinstance(ref, str):
        return ref
    module, _, attr = ref.partition(":")
    return getattr(importlib.import_module(module), attr)


def gym_preset_name(env_id: str) -> str:
    """Preset file stem for a gymnasium id: ``Hopper-v5`` → ``hopper``."""
    return env_id.split("/")[-1].split("-")[0].lower()


def domain_preset_name(env_id: str) -> str:
    """Preset file stem for ``dmc/walker-walk`` → ``dmc``, ``atari/pong`` → ``atari``."""
    return env_id.split("/", 1)[0].lower()


def several_seeds(name: str) -> ConfigError:
    """The refusal of several seeds in one process by an algorithm without a seed axis."""
    return ConfigError(f"seeds= (several seeds in one process) is not built for {name}; "
                       "train one seed per process (seed=N, or a sweep)")


def only_seed(name: str, cfgs: list[T], run_dirs: list[Any], checkpoints: list[Any] | None
              ) -> tuple[T, Any, Any]:
    """The one config, run directory and checkpoint of a run of an algorithm without a seed axis
    (``ConfigError`` for several)."""
    if len(cfgs) != 1 or len(run_dirs) != 1:
        raise several_seeds(name)
    return cfgs[0], run_dirs[0], (checkpoints or [None])[0]


@dataclass(frozen=True)
class Algorithm:
    """One trainable algorithm (or a driver that runs many runs), as ``primacy train NAME`` finds it.

    Attributes:
        name: what ``primacy train NAME`` takes.
        summary: one line for ``--help``.
        config: the root config dataclass (its defaults are the algorithm's defaults).
        runner: the run class (or ``"module:Class"``), built as ``Class(cfgs, run_dirs, checkpoints)``: one
            config, locked run directory and loaded checkpoint (``None`` when starting) per seed. It has
            ``shells`` (one per seed), ``start()`` (restores them) and ``train()``.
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
        seed_axis: whether one run may train several seeds in one process (``seeds=0,1,2``); without it
            several seeds are refused before anything is written, and by the run class itself.
        utd_axis: the config key of the model UTD ratio (what a report's best-over-ratios view
            maximises over); empty without a model.
    """

    name: str
    summary: str
    config: type
    runner: Ref
    presets: str
    preset_for: Callable[[str], str]
    check: Ref
    check_inputs: Ref | None = None
    score: Score = RETURN
    artifacts: tuple[str, ...] = ()
    seed_axis: bool = False
    utd_axis: str = ""

    def artifact_names(self) -> list[str]:
        """The names :attr:`artifacts` refers to (their modules imported now)."""
        return [str(resolve(ref)) for ref in self.artifacts]

    def run_check(self, cfg: Any) -> None:
        """:attr:`check` on ``cfg``."""
        resolve(self.check)(cfg)

    def run_check_inputs(self, cfg: Any) -> None:
        """:attr:`check_inputs` on ``cfg``, where there is one."""
        if self.check_inputs is not None:
            resolve(self.check_inputs)(cfg)

    def build(self, cfgs: list[Any], run_dirs: list[Any], checkpoints: list[dict[str, Any]] | None) -> Any:
        """The run of ``cfgs`` (one per seed) in ``run_dirs``, restored from ``checkpoints`` when resuming."""
        if len(cfgs) > 1 and not self.seed_axis:
            raise several_seeds(self.name)
        return resolve(self.runner)(cfgs, run_dirs, checkpoints)
