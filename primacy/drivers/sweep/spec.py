"""Sweep presets: a YAML file of run groups, expanded into one :class:`RunSpec` per run.

A preset (``primacy/presets/sweeps/<name>.yaml``) looks like::

    description: Fig. 3 - Hopper at model UTD 1x..10x dUTD
    seeds: [0, 1, 2, 3, 4]
    algo: NAME                            # a registry name (algos.py); default: algos.DEFAULT_ALGORITHM
    groups:
      model_utd:                          # a group may name its own algo: too
        tasks: [Hopper-v5]                # seeds: [0] here replaces the sweep's seeds for this group
        settings: [agent.utd=20]          # every run of the group
        axes:                             # the grid: every combination
          model.utd_mult: [1, 2, 5, 10]
      preinit:
        after: [model_utd]                # runs once those have finished
        settings: ["init.policy={sweep}/runs/model_utd-{task}-model.utd_mult=10-s{seed}"]
    labels:                               # how reports name a run's setting (the paper's wording)
      model_utd: "Ours {model.utd_mult}× dUTD{reset.target}"   # per group: {axis} is the axis value's text
      reset.target: {none: "", model: " + reset"}               # per axis: value -> text (default: the value)
    score_last: 1                         # a run's score: mean of its last K evaluations (default 5)
    plan:                                 # a comparison fixed before its runs (optional; printed by the report)
      score: the mean of the last evaluation of each run
      test: paired over seeds, t interval and sign-flip p
      power: 5 pairs detect 1.6 sd of the paired differences (80%, 5%)
      compare:                            # the pairs the report tests, X - Y, by their labels
        - ["Ours 10× dUTD + reset", "Ours 10× dUTD"]
    smoke:                                # the `<name>-smoke` variant: tiny budgets
      seeds: [0, 1]                       # also cuts a group's own seeds to these
      settings: [overlay=tiny]
      axes: {model.utd_mult: [1, 10]}     # optional: a smaller grid

Settings are ``key=value`` strings as on the command line; later ones win: the group's,
the preset's (and the smoke variant's), the axis values, then the command line's, which
may not name an axis. ``{sweep}``, ``{task}`` and
``{seed}`` are filled in per run (in group and preset settings). Runs are named
``<group>-<task>-<axis=value,...>-s<seed>``, which is also their directory under ``runs/``.
A group without a ``labels`` entry is named in reports by its name and ``axis=value`` pairs; a
group's label must name each of its axes.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from primacy.algos import DEFAULT_ALGORITHM
from primacy.config import ConfigError

__all__ = ["Plan", "RunSpec", "SweepSpec", "expand", "list_presets", "load_preset"]

SMOKE_SUFFIX = "-smoke"


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: what to train and how it is labelled in reports."""

    name: str
    group: str
    algo: str
    task: str
    seed: int
    axes: dict[str, Any]
    settings: list[str]
    after: list[str] = field(default_factory=list)
    display: str = ""  # the preset's label for the setting (``labels:``); empty: :meth:`label`

    def label(self) -> str:
        """The setting this run belongs to (group and axis values), without task and seed."""
        return self.group + "".join(f" {k}={v}" for k, v in self.axes.items())

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "group": self.group, "algo": self.algo, "task": self.task, "seed": self.seed,
                "axes": self.axes, "settings": self.settings, "after": self.after,
                **({"display": self.display} if self.display else {})}


@dataclass(frozen=True)
class Plan:
    """A comparison as its preset fixed it before the runs (``plan:``): the score, the test, the power at its
    n, and the pairs of settings (by label) the report tests as X − Y; the report prints it beside the result."""

    score: str
    test: str
    power: str
    compare: list[tuple[str, str]]
    column: str = ""  # the metrics column scored, where not the algorithm's own score (``Score.scored_by``)

    def to_json(self) -> dict[str, Any]:
        return {"score": self.score, "test": self.test, "power": self.power,
                "compare": [list(pair) for pair in self.compare], **({"column": self.column} if self.column else {})}


@dataclass
class SweepSpec:
    name: str
    description: str
    runs: list[RunSpec]
    score_last: int | None = None  # the preset's scoring rule (mean of a run's last K evaluations); None: not declared
    plan: Plan | None = None  # the preset's plan: (what it compares, and how), if it declares one


def _preset_dir() -> Path:
    return Path(str(resources.files("primacy") / "presets" / "sweeps"))


def list_presets() -> list[str]:
    """Every preset name, each with its ``-smoke`` variant."""
    names = sorted(p.stem for p in _preset_dir().glob("*.yaml"))
    return [n for name in names for n in (name, name + SMOKE_SUFFIX)]


def load_preset(name: str) -> tuple[dict[str, Any], bool]:
    """The preset mapping for ``name`` (a preset name, ``NAME-smoke`` or a YAML path), and whether smoke."""
    smoke = name.endswith(SMOKE_SUFFIX)
    base = name[: -len(SMOKE_SUFFIX)] if smoke else name
    path = Path(base)
    if not (path.suffix in (".yaml", ".yml") and path.exists()):
        path = _preset_dir() / f"{base}.yaml"
    if not path.exists():
        raise ConfigError(f"unknown sweep preset {name!r}; choose from {', '.join(list_presets())} or a YAML path")
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"sweep preset {path} is not valid YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(data, dict) or not isinstance(data.get("groups"), dict) or not data["groups"]:
        raise ConfigError(f"sweep preset {path} needs a non-empty `groups:` mapping")
    for group, g in data["groups"].items():
        if g is not None and not isinstance(g, dict):
            raise ConfigError(f"sweep preset {path}: group {group!r} must be a mapping")
    return data, smoke


def _seeds(value: Any, where: str) -> list[int]:
    if not (isinstance(value, list) and value and all(isinstance(v, int) for v in value)):
        raise ConfigError(f"{where} must be a non-empty list of integers, got {value!r}")
    return value


def _fill(setting: str, fill: dict[str, Any], where: str) -> str:
    try:
        return setting.format(**fill)
    except (KeyError, IndexError, ValueError) as exc:
        raise ConfigError(f"{where}: {setting!r} names an unknown placeholder {exc}; "
                          "use {sweep}, {task} or {seed}") from None


def _check_after(groups: dict[str, Any], name: str) -> None:
    """Every ``after`` names a group, and the dependencies have no cycle."""
    deps = {g: set((spec or {}).get("after") or []) for g, spec in groups.items()}
    unknown = set().union(*deps.values()) - set(deps)
    if unknown:
        raise ConfigError(f"sweep preset {name!r}: `after` names unknown groups {sorted(unknown)}")
    done: set[str] = set()
    while len(done) < len(deps):
        ready = {g for g, d in deps.items() if g not in done and d <= done}
        if not ready:
            raise ConfigError(f"sweep preset {name!r}: circular `after` between {sorted(set(deps) - done)}")
        done |= ready


def _settings(value: Any, where: str) -> list[str]:
    if value is None:
        return []
    if isinstance(value, dict):
        return [f"{k}={_fmt(v)}" for k, v in value.items()]
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        return list(value)
    raise ConfigError(f"{where}: settings must be a list of key=value strings or a mapping")


def _fmt(v: Any) -> str:
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, list):
        return "[" + ",".join(_fmt(x) for x in v) + "]"
    return str(v)


def _axis_settings(point: dict[str, Any]) -> list[str]:
    """``key=value`` for each axis value; a linked axis ``a+b`` with value ``"1+2"`` sets ``a=1 b=2``."""
    out = []
    for key, value in point.items():
        keys = key.split("+")
        values = str(value).split("+") if len(keys) > 1 else [value]
        out += [f"{k}={_fmt(v)}" for k, v in zip(keys, values, strict=True)]
    return out


def _group_axes(group: str, g: dict[str, Any], smoke_cfg: dict[str, Any] | None) -> dict[str, list]:
    axes = dict(g.get("axes") or {})
    if smoke_cfg is not None:
        axes.update({k: v for k, v in (smoke_cfg.get("axes") or {}).items() if k in axes})
    for key, values in axes.items():
        if not isinstance(values, list) or not values:
            raise ConfigError(f"groups.{group}.axes.{key} must be a non-empty list")
        width = len(key.split("+"))
        if width > 1 and not all(isinstance(v, list) and len(v) == width for v in values):
            raise ConfigError(f"groups.{group}.axes.{key}: each value must be a list of {width} values")
    return axes


def _value_text(labels: dict[str, Any], key: str, value: Any) -> str:
    texts = labels.get(key)
    if isinstance(texts, dict):
        for k, text in texts.items():
            if _fmt(k) == _fmt(value):
                return str(text)
    return _fmt(value)


def _display(labels: dict[str, Any], group: str, axes: dict[str, list], name: str) -> Any:
    """``point -> label`` of a group with a ``labels`` entry (``None`` without one); a label that does not
    name every axis of its group is refused (two settings would share it)."""
    template = labels.get(group)
    if template is None:
        return None
    if not isinstance(template, str):
        raise ConfigError(f"sweep preset {name!r}: labels.{group} must be a string")
    missing = [k for k in axes if "{" + k + "}" not in template]
    if missing:
        raise ConfigError(f"sweep preset {name!r}: labels.{group} does not name its axis {missing[0]} "
                          f"(write {{{missing[0]}}} where its value goes)")

    def label(point: dict[str, Any]) -> str:
        out = template
        for k, v in point.items():
            out = out.replace("{" + k + "}", _value_text(labels, k, v))
        return " ".join(out.split())

    return label


def _plan(data: Any, runs: list[RunSpec], name: str, smoke: bool) -> Plan | None:
    """The preset's ``plan:`` checked: three texts and pairs of labels its runs have (a smoke variant keeps
    the pairs its smaller grid has)."""
    if data is None:
        return None
    where = f"sweep preset {name!r}: plan"
    if not isinstance(data, dict) or not {"score", "test", "power", "compare"} <= set(data) <= {
            "score", "test", "power", "compare", "column"}:
        raise ConfigError(f"{where} needs exactly score, test, power and compare (and may name its column)")
    column = data.get("column", "")
    if not isinstance(column, str) or (column and not _scorable(column, runs)):
        raise ConfigError(f"{where}.column {column!r} is no error its runs' algorithms log")
    for key in ("score", "test", "power"):
        if not isinstance(data[key], str) or not data[key].strip():
            raise ConfigError(f"{where}.{key} must be a non-empty text")
    pairs = data["compare"]
    if not (isinstance(pairs, list) and pairs and all(isinstance(p, list) and len(p) == 2 for p in pairs)):
        raise ConfigError(f"{where}.compare must be a non-empty list of [X, Y] pairs of setting labels")
    labels = {r.display or r.label() for r in runs}
    compare = []
    for x, y in pairs:
        missing = [str(v) for v in (x, y) if v not in labels]
        if missing and not smoke:
            raise ConfigError(f"{where}.compare names {missing[0]!r}, which is no setting's label; the labels are: "
                              + "; ".join(sorted(labels)))
        if not missing:
            compare.append((str(x), str(y)))
    return Plan(data["score"].strip(), data["test"].strip(), data["power"].strip(), compare, column)


def _scorable(column: str, runs: list[RunSpec]) -> bool:
    """Whether every scored run's algorithm declares ``column`` among its score's columns (the runs a plan
    compares: those of an algorithm whose score has curves or secondary errors)."""
    from primacy.drivers import programs

    scores = [programs()[r.algo].score for r in runs if r.algo in programs()]
    scores = [sc for sc in scores if sc.secondary]
    return bool(scores) and all(column in sc.columns() for sc in scores)


def _check_overrides(overrides: list[str]) -> None:
    for item in overrides:
        if item.split("=", 1)[0] in ("env", "seed", "run.dir"):
            raise ConfigError(f"{item.split('=', 1)[0]} is set per run by the sweep (its tasks, seeds and "
                              "directories); change the preset instead")


def expand(name: str, overrides: list[str] | None = None, sweep_dir: str | Path = "") -> SweepSpec:
    """All runs of preset ``name`` with ``overrides`` appended to every run's settings."""
    data, smoke = load_preset(name)
    smoke_cfg = data.get("smoke") or {}
    if smoke and not smoke_cfg:
        raise ConfigError(f"sweep preset {name!r} has no smoke variant")
    seeds = _seeds(smoke_cfg.get("seeds", data.get("seeds", [0])) if smoke else data.get("seeds", [0]), "seeds")
    _check_after(data["groups"], name)
    common = _settings(data.get("settings"), "settings")
    if smoke:
        common += _settings(smoke_cfg.get("settings"), "smoke.settings")
    overrides = list(overrides or [])
    _check_overrides(overrides)
    runs: list[RunSpec] = []
    for group, g in data["groups"].items():
        g = g or {}
        algo = g.get("algo", data.get("algo", DEFAULT_ALGORITHM))
        tasks = g.get("tasks", data.get("tasks", ["Hopper-v5"]))
        if smoke and "tasks" in smoke_cfg:
            tasks = [t for t in tasks if t in smoke_cfg["tasks"]] or smoke_cfg["tasks"][:1]
        axes = _group_axes(group, g, smoke_cfg if smoke else None)
        clash = sorted({o.split("=", 1)[0] for o in overrides} & set(axes))
        if clash:
            raise ConfigError(f"{clash[0]} is an axis of sweep {name!r}; it cannot be overridden for every run")
        group_settings = _settings(g.get("settings"), f"groups.{group}.settings")
        if smoke:
            group_settings += _settings((smoke_cfg.get("groups") or {}).get(group), f"smoke.groups.{group}")
        group_seeds = _seeds(g.get("seeds", seeds), f"groups.{group}.seeds")
        if smoke and "seeds" in g:  # a group's own seeds, cut to the smoke's (or its first, when none is one)
            group_seeds = [s for s in group_seeds if s in seeds] or group_seeds[:1]
        display = _display(data.get("labels") or {}, group, axes, name)
        for task, combo, seed in itertools.product(tasks, itertools.product(*axes.values()), group_seeds):
            point = {k: ("+".join(map(_fmt, v)) if "+" in k else v) for k, v in zip(axes, combo, strict=True)}
            tag = ",".join(f"{k}={_fmt(v)}" for k, v in point.items())
            run_name = "-".join(p for p in (group, task.replace("/", "-"), tag, f"s{seed}") if p)  # dmc/x: one folder
            fill = {"sweep": str(sweep_dir), "task": task, "seed": seed}
            settings = [f"env={task}", *(_fill(s, fill, f"groups.{group}") for s in group_settings),
                        *(_fill(s, fill, "settings") for s in common), *_axis_settings(point), *overrides,
                        f"seed={seed}"]
            runs.append(RunSpec(run_name, group, algo, task, int(seed), point, settings, list(g.get("after") or []),
                                display(point) if display else ""))
    names = [r.name for r in runs]
    if len(set(names)) != len(names):
        raise ConfigError(f"sweep preset {name!r} expands to duplicate run names")
    score_last = data.get("score_last")
    if score_last is not None and (isinstance(score_last, bool) or not isinstance(score_last, int) or score_last < 1):
        raise ConfigError(f"sweep preset {name!r}: score_last must be a positive integer, got {score_last!r}")
    plan = _plan(data.get("plan"), runs, name, smoke)
    return SweepSpec(name, str(data.get("description", "")), runs, score_last, plan)
