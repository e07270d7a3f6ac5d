"""AutoMBPO as a plug-in of MBPO (Lai et al. 2021; the paper's Sec. 4.3 baseline).

MBPO registers itself (``mbpo/entry.py``), exposes a schedule hook (``mbpo/schedule_hook.py``) and
knows nothing of AutoMBPO. :func:`with_controller` is what the registry (``algos.py``) applies to MBPO's
entry to give ``primacy train mbpo`` the controller; the setting that switches it on is the plug-in's own,
``autombpo.controller`` (empty: plain MBPO):

- :class:`~primacy.autombpo.config.ControlledMBPOConfig`: MBPO's config with the ``autombpo.*`` node;
- :data:`AUTOMBPO`: the :class:`~primacy.mbpo.schedule_hook.SchedulePlugin` whose hook is an
  :class:`~primacy.autombpo.schedule.AutoSchedule`;
- :func:`build_mbpo`: an MBPO run with the plug-in when ``autombpo.controller`` is set, plain
  MBPO otherwise;
- :func:`check_controlled_mbpo`: MBPO's checks with D_model sized for the controller's longest
  rollouts, and the controller's own (readable, trained on this env).
"""

from __future__ import annotations

import dataclasses
from typing import Any, cast

from primacy.autombpo.config import ControlledMBPOConfig
from primacy.autombpo.controller_file import read_controller
from primacy.autombpo.knobs import KnobBounds
from primacy.autombpo.schedule import DECISIONS_FILE, SCHEDULE_METRICS, UNIFORM_LOG_PROB, AutoSchedule
from primacy.fields import need
from primacy.mbpo.config import MBPOConfig
from primacy.mbpo.loop import MBPO
from primacy.mbpo.schedule_hook import Knobs
from primacy.mbpo.validate import check_mbpo
from primacy.run.algorithm import Algorithm
from primacy.run.rundir import RunDir

__all__ = ["AUTOMBPO", "AutoMBPOPlugin", "build_mbpo", "check_controlled_mbpo", "with_controller"]


class AutoMBPOPlugin:
    """The controller as MBPO's schedule hook: decisions every ``autombpo.interval`` env steps."""

    name = "autombpo"  # the checkpoint part
    metrics = SCHEDULE_METRICS

    def build(self, run: MBPO) -> AutoSchedule:
        cfg = cast(ControlledMBPOConfig, run.cfg)
        auto = cfg.autombpo
        bounds = KnobBounds(cfg.agent.batch_size, auto.max_utd, auto.max_length or cfg.rollout.max_length)
        initial = Knobs(cfg.real_ratio, auto.start_utd, cfg.rollout.min_length)  # the original's start
        run.learner.record_action_log_probs(UNIFORM_LOG_PROB)  # the policy shift's stored densities
        return AutoSchedule(auto, max(cfg.warmup_steps, 1), cfg.total_steps, cfg.rollout.epoch_length, initial,
                            bounds, cfg.seed, run.shells[0].device, log=run.shells[0].dir.file(DECISIONS_FILE))


AUTOMBPO = AutoMBPOPlugin()


def build_mbpo(cfgs: list[ControlledMBPOConfig], run_dirs: list[RunDir],
               checkpoints: list[dict[str, Any]] | None = None) -> MBPO:
    """An MBPO run of ``len(cfgs)`` seeds, scheduled by the controller when ``autombpo.controller`` is set
    (one seed only: the config refuses ``seeds=`` with a controller)."""
    return MBPO(cast(list[MBPOConfig], cfgs), run_dirs, checkpoints, AUTOMBPO if cfgs[0].autombpo.enabled else None)


def check_controlled_mbpo(cfg: ControlledMBPOConfig) -> None:
    """MBPO's checks (D_model sized for the controller's longest rollouts), and a controller that
    is readable and was trained on this env."""
    auto = cfg.autombpo
    check_mbpo(cfg, auto.max_length if auto.enabled else 0)
    if auto.enabled:
        trained_on = read_controller(auto.controller).env
        need(trained_on == cfg.env, f"autombpo.controller was trained on {trained_on}, not on {cfg.env} "
                                    "(its state scales and baseline are per task)")


def with_controller(entry: Algorithm) -> Algorithm:
    """MBPO's registry entry ``entry`` with the controller plug-in: its config gains ``autombpo.*``, its runs
    are built by :func:`build_mbpo`, checked by :func:`check_controlled_mbpo`, and leave the decisions log."""
    return dataclasses.replace(entry, config=ControlledMBPOConfig, runner=build_mbpo, check=check_controlled_mbpo,
                               artifacts=(*entry.artifacts, "primacy.autombpo.schedule:DECISIONS_FILE"))
