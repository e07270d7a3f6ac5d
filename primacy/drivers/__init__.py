"""Programs that run many runs, above the algorithm registry: sweeps (``drivers/sweep/``) and the AutoMBPO
controller training (``drivers/autombpo_training.py``, with its episodes). :data:`DRIVERS` holds the entries
of those ``primacy train`` runs; their modules are imported only when a run of one is built or checked, so
:func:`program` imports no driver."""

from __future__ import annotations

from primacy.algos import ALGORITHMS
from primacy.autombpo.config import AutoMBPOTrainConfig
from primacy.errors import ConfigError
from primacy.run.algorithm import Algorithm
from primacy.run.score import Report, Score

__all__ = ["CONTROLLER_TRAINING", "DRIVERS", "program", "programs"]

_TRAINING = "primacy.drivers.autombpo_training"

CONTROLLER_TRAINING = Algorithm(
    "autombpo", "AutoMBPO controller training, the scheduling baseline (Sec. 4.3, Fig. 15)", AutoMBPOTrainConfig,
    f"{_TRAINING}:ControllerTraining", "autombpo", lambda env: "default", f"{_TRAINING}:check_autombpo",
    check_inputs=f"{_TRAINING}:check_baseline",
    score=Score("stage_score", label="stage score (return above the baseline / scale)", x_label="stage",
                spread="± std over runs", report=Report.curves),
    artifacts=("primacy.autombpo.controller_file:CONTROLLER_FILE", f"{_TRAINING}:STAGES"))
"""The controller training (``primacy train autombpo``): a driver of MBPO sweeps, so not in the algorithm
registry, which it depends on."""

DRIVERS: dict[str, Algorithm] = {CONTROLLER_TRAINING.name: CONTROLLER_TRAINING}


def program(name: str) -> Algorithm:
    """The entry ``primacy train NAME`` runs: a registry algorithm or a driver (``ConfigError`` for neither)."""
    found = ALGORITHMS.get(name) or DRIVERS.get(name)
    if found is None:
        raise ConfigError(f"unknown algorithm {name!r}; choose one of {sorted(programs())}")
    return found


def programs() -> dict[str, Algorithm]:
    """Every entry ``primacy train`` runs: the registry's algorithms and the drivers."""
    return {**ALGORITHMS, **DRIVERS}
