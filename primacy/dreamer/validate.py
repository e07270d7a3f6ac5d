"""Checks of a DreamerV2 config that need the env packages, before anything is built."""

from __future__ import annotations

from dataclasses import replace

from primacy.dreamer.config import DreamerConfig, DreamerResetTarget
from primacy.errors import ConfigError

__all__ = ["check_dreamer"]

_DMC = "dmc/ envs need dm_control: pip install 'primacy[dmc]'"
_ATARI = "atari/ envs need ale-py and OpenCV: pip install 'primacy[atari]'"


def check_dreamer(cfg: DreamerConfig) -> None:
    """Refuse (``ConfigError``) a missing env package, an unknown task or game, a gym/ env that does not fit
    (``envs/gym_task.py``), or a reset of unknown layers."""
    if cfg.domain == "gym":
        from primacy.envs.gym_task import check_gym_task

        try:
            import cv2  # noqa: F401 - the resize to 64x64 needs it
        except ImportError:
            if cfg.obs.value != "state":
                raise ConfigError("gym/ envs from images need OpenCV: pip install 'primacy[atari]'") from None
        check_gym_task(cfg.task, cfg.obs.value)
    elif cfg.domain == "dmc":
        from primacy.envs.dmc import dmc_tasks, split_task

        split_task(cfg.task)
        try:
            tasks = dmc_tasks()
        except ImportError:
            raise ConfigError(_DMC) from None
        if cfg.task not in tasks:
            raise ConfigError(f"unknown dmc task {cfg.task!r} (e.g. {', '.join(tasks[:3])}, ...)")
    else:
        from primacy.envs.atari import known_games

        try:
            import cv2  # noqa: F401 - the max-pool resize needs it

            games = known_games()
        except ImportError:
            raise ConfigError(_ATARI) from None
        if cfg.task not in games:
            raise ConfigError(f"unknown atari game {cfg.task!r}: not one of ale-py's ROMs (e.g. pong, ms_pacman)")
    if cfg.reset.target is DreamerResetTarget.model and cfg.reset.parsed_layers[0] == "names":
        from primacy.dreamer.rssm import RSSM

        tiny = RSSM(4, 2, replace(cfg.model, deter=2, hidden=2, stoch=2, classes=2))
        for name in cfg.reset.parsed_layers[2]:
            try:
                tiny.get_submodule(name)
            except AttributeError:
                raise ConfigError(f"reset.layers: the RSSM has no module {name!r} (it has recurrent, representation, "
                                  "transition_predictor.hidden, transition_predictor.logits)") from None
