"""The paper's reported numbers (``paper_results.yaml``) and Atari's human/random scores."""

from __future__ import annotations

import functools
from functools import cache
from importlib import resources
from typing import Any

import yaml

__all__ = ["ATARI_SCORES", "human_normalised", "paper_aggregate", "paper_aggregates", "paper_cell", "paper_cells",
           "paper_note", "utd_axes"]

# Atari 100k (the paper's Table 4: 26 games): (random, human) scores of the usual protocol
# (Mnih et al. 2015 / Badia et al. 2020), used for human-normalised scores.
ATARI_SCORES: dict[str, tuple[float, float]] = {
    "Alien": (227.8, 7127.7), "Amidar": (5.8, 1719.5), "Assault": (222.4, 742.0), "Asterix": (210.0, 8503.3),
    "BankHeist": (14.2, 753.1), "BattleZone": (2360.0, 37187.5), "Boxing": (0.1, 12.1), "Breakout": (1.7, 30.5),
    "ChopperCommand": (811.0, 7387.8), "CrazyClimber": (10780.5, 35829.4), "DemonAttack": (152.1, 1971.0),
    "Freeway": (0.0, 29.6), "Frostbite": (65.2, 4334.7), "Gopher": (257.6, 2412.5), "Hero": (1027.0, 30826.4),
    "Jamesbond": (29.0, 302.8), "Kangaroo": (52.0, 3035.0), "Krull": (1598.0, 2665.5),
    "KungFuMaster": (258.5, 22736.3), "MsPacman": (307.3, 6951.6), "Pong": (-20.7, 14.6),
    "PrivateEye": (24.9, 69571.3), "Qbert": (163.9, 13455.0), "RoadRunner": (11.5, 7845.0),
    "Seaquest": (68.4, 42054.7), "UpNDown": (533.4, 11693.2),
}  # fmt: skip


def _game(task: str) -> str:
    """``ALE/Pong-v5``, ``PongNoFrameskip-v4`` or ``atari/pong`` → ``Pong``; ``atari/ms_pacman`` → ``MsPacman``."""
    name = task.split("/")[-1].split("-")[0]
    if task.startswith("atari/"):
        name = "".join(w.capitalize() for w in name.split("_"))
    return name.removesuffix("NoFrameskip").removesuffix("Deterministic")


def human_normalised(task: str, score: float) -> float | None:
    """(score − random) / (human − random) for an Atari 100k game, ``None`` for other tasks."""
    scores = ATARI_SCORES.get(_game(task))
    if scores is None:
        return None
    random, human = scores
    return (score - random) / (human - random)


@cache
def paper_cells() -> list[dict[str, Any]]:
    """Every transcribed cell of Tables 9 and 11-14."""
    path = resources.files("primacy") / "report" / "paper_results.yaml"
    return yaml.safe_load(path.read_text())["cells"]


def paper_cell(table: str, task: str, match: dict[str, str]) -> dict[str, Any] | None:
    """The paper's cell of ``table`` for ``task`` (``Hopper-v5`` → Hopper) and a setting's group/axis values.

    A cell fits when each of its ``match`` entries equals the setting's value (as text).
    """
    name = task.split("-")[0]
    for cell in paper_cells():
        if cell["table"] == table and cell["task"] == name and all(
            str(match.get(k)) == str(v) for k, v in cell["match"].items()
        ):
            return cell
    return None


@cache
def utd_axes() -> dict[str, str]:
    """Each registered algorithm's model-UTD axis (``Algorithm.utd_axis``) and its default value, as text:
    what a sweep without that axis runs (``dmc`` runs the default ratio)."""
    from primacy.algos import ALGORITHMS

    axes = {}
    for entry in ALGORITHMS.values():
        if entry.utd_axis:
            default = functools.reduce(getattr, entry.utd_axis.split("."), entry.config())
            axes[entry.utd_axis] = f"{default:g}" if isinstance(default, float) else str(default)
    return axes


_AGGREGATE_TABLES = {"dmc": ("10",), "dmc-utd": ("10", "dmc")}  # sweep preset -> the paper's aggregate tables


@cache
def paper_aggregates() -> list[dict[str, Any]]:
    """The paper's DMC aggregates: the main-text DMC table and appendix Table 10."""
    path = resources.files("primacy") / "report" / "paper_results.yaml"
    return yaml.safe_load(path.read_text()).get("aggregates", [])


def paper_aggregate(preset: str, view: str, match: dict[str, str]) -> dict[str, Any] | None:
    """The paper's aggregate row (``iqm``/``median``/``mean`` as ``[point, lo, hi]``) for a setting of ``preset``."""
    tables = _AGGREGATE_TABLES.get(preset.removesuffix("-smoke"), ())
    for row in paper_aggregates():
        if row["table"] in tables and row["view"] == view and all(
            str(match.get(k, utd_axes().get(k))) == str(v) for k, v in row["match"].items()
        ):
            return row
    return None


def paper_note(preset: str) -> str:
    """What a reader must know about the paper's numbers for ``preset``."""
    if preset.removesuffix("-smoke") in _AGGREGATE_TABLES:
        return ("Note: the paper's main-text DMC table (IQM 762 without, 783 with reset, best over model UTD ratios) "
                "and its appendix Table 10 disagree: the best IQMs in Table 10 are 687 (without reset, 1x) and 700 "
                "(with reset, 5x).")
    return ""
