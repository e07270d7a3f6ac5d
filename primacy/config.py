"""Composing a config: defaults ← the env's preset ← overlays ← ``key=value`` overrides.

Each component owns its config (a frozen dataclass beside its code, with Enum choices and
checks in ``__post_init__``); each algorithm's root config composes them and is named in
the registry (``algos.py``). This module only resolves: OmegaConf structured configs check
key names and types, the dataclasses check values, then the algorithm's env-dependent
checks run. Every field carries a one-line help string that ``primacy config`` prints.
"""

from __future__ import annotations

import dataclasses
from enum import Enum
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import yaml
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from primacy.algos import ALGORITHMS, algorithm
from primacy.errors import ConfigError
from primacy.run.algorithm import Algorithm
from primacy.run.config import parse_seeds

__all__ = ["ENV_SECTION", "ConfigError", "build_config", "describe", "load_preset", "overlay_names", "pin_precision",
           "run_path_keys", "to_yaml"]

ENV_SECTION = "envs"
TARGET_SECTION = "reset_targets"
"""An overlay's section of settings for one ``reset.target`` only (how that target's reset is done)."""
"""A preset's or overlay's ``envs: {ENV_ID: {...}}`` mapping: settings applied only when the run's env is ENV_ID."""


def _preset_dir(folder: str) -> Path:
    return Path(str(resources.files("primacy") / "presets" / folder))


def load_preset(folder: str, name: str) -> dict:
    """The YAML mapping of ``presets/<folder>/<name>.yaml`` ({} when there is none)."""
    path = _preset_dir(folder) / f"{name}.yaml"
    if not path.exists():
        return {}
    data = yaml.safe_load(path.read_text()) or {}
    if not isinstance(data, dict):
        raise ConfigError(f"preset {path.name} is not a mapping")
    return data


def overlay_names(folder: str) -> list[str]:
    """Named overlays (``presets/<folder>/overlays/*.yaml``) usable with ``overlay=NAME``."""
    d = _preset_dir(folder) / "overlays"
    return sorted(p.stem for p in d.glob("*.yaml")) if d.exists() else []


def _split(overrides: list[str]) -> tuple[list[str], list[str]]:
    overlays: list[str] = []
    rest: list[str] = []
    for item in overrides:
        if "=" not in item or item.startswith("="):
            raise ConfigError(f"bad argument {item!r}: settings are key=value (e.g. env=Hopper-v5)")
        key, value = item.split("=", 1)
        if key == "overlay":
            overlays += [v for v in value.split(",") if v]
        elif key == "seeds":  # seeds=0,1,2 (or [0,1,2]) as the command line writes it
            rest.append(f"seeds=[{','.join(str(s) for s in parse_seeds(value))}]")
        else:
            rest.append(item)
    return overlays, rest


def build_config(algo: str | Algorithm, overrides: list[str] | None = None, base: dict | None = None,
                 check: bool = True) -> Any:
    """Resolve a config of ``algo``: defaults ← env preset ← overlays ← ``key=value`` overrides.

    Args:
        algo: a registry name (``mbpo``, ``sac``) or an entry (a driver's, from ``drivers.program``).
        overrides: ``key=value`` strings (dotted keys, OmegaConf grammar for lists).
            ``overlay=a,b`` applies ``presets/<algo>/overlays/{a,b}.yaml`` after the env preset.
        base: a resolved config mapping to start from instead of the defaults (resume).
        check: also run the algorithm's env-dependent checks (builds the env once).

    Returns:
        The validated, frozen dataclass instance.

    Raises:
        ConfigError: unknown key, wrong type, unknown env or overlay, impossible value.
    """
    entry = algo if isinstance(algo, Algorithm) else algorithm(algo)
    overlays, rest = _split(list(overrides or []))
    schema = OmegaConf.structured(entry.config)
    try:
        cli = OmegaConf.from_dotlist(rest)
        if base is not None:
            cfg = OmegaConf.merge(schema, with_before(entry.config, base))
        else:
            env = str(cli.get("env", schema.env))
            preset = load_preset(entry.presets, entry.preset_for(env))
            per_env = preset.pop(ENV_SECTION, None) or {}
            cfg = OmegaConf.merge(schema, preset, per_env.get(env, {}))  # a preset may also hold envs: sections
        for name in overlays:
            if name not in overlay_names(entry.presets):
                raise ConfigError(f"unknown overlay {name!r}; choose from {overlay_names(entry.presets)}")
            data = load_preset(entry.presets, f"overlays/{name}")
            per_env = data.pop(ENV_SECTION, None) or {}
            per_target = data.pop(TARGET_SECTION, None) or {}
            cfg = OmegaConf.merge(cfg, data)
            env = str(cli.get("env", cfg.env))
            if env in per_env:  # an overlay's settings for one env only
                cfg = OmegaConf.merge(cfg, per_env[env])
            target = OmegaConf.select(cli, "reset.target", default=OmegaConf.select(cfg, "reset.target"))
            target = target.value if isinstance(target, Enum) else str(target)
            if target in per_target:  # an overlay's settings for one reset target only
                cfg = OmegaConf.merge(cfg, per_target[target])
        cfg = OmegaConf.merge(cfg, cli)
        obj = OmegaConf.to_object(cfg)
    except (OmegaConfBaseException, yaml.YAMLError) as exc:
        raise ConfigError(_one_line(exc, rest)) from None
    except ValueError as exc:  # a component's __post_init__ that raised a plain ValueError
        raise ConfigError(_one_line(exc, rest)) from None
    if base is None:
        obj = pin_precision(obj)
    if check:
        entry.run_check(obj)
    return obj


def pin_precision(cfg: Any) -> Any:
    """``cfg`` with every ``precision=auto`` replaced by what it resolves to on the run's device.

    A new run's ``config.yaml`` then names the precision it trains in, so a resume on a machine
    where ``auto`` resolves otherwise continues exactly as the run began (a resume's config comes
    from that file and is not pinned again). Left as ``auto`` where the device cannot be resolved
    here (``device=cuda`` without CUDA: the run itself refuses that)."""
    from primacy.nn.ensemble import Precision, resolve_precision
    from primacy.run.shell import resolve_device

    try:
        device = resolve_device(getattr(cfg, "device", "cpu"))
    except ConfigError:
        return cfg

    def pinned(node: Any) -> Any:
        changes = {}
        for f in dataclasses.fields(node):
            value = getattr(node, f.name)
            if value is Precision.auto:
                changes[f.name] = resolve_precision(value, device)
            elif dataclasses.is_dataclass(value) and (new := pinned(value)) is not value:
                changes[f.name] = new
        return dataclasses.replace(node, **changes) if changes else node

    return pinned(cfg)


def _one_line(exc: Exception, overrides: list[str]) -> str:
    if isinstance(exc, yaml.YAMLError):
        bad = next((o for o in overrides if o.count("[") != o.count("]") or o.count("{") != o.count("}")), "")
        nested = next((o for o in overrides if "[" in o.partition("[")[2]), "")
        if not bad and nested:  # e.g. mbpo=[model.hidden=[64,64]]: the inner item needs quotes
            return (f"cannot parse {nested}: quote list items that hold brackets, "
                    f"e.g. mbpo=['model.hidden=[64,64]']")
        return f"cannot parse {bad or 'a setting'}: {str(exc).splitlines()[0]}"
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    msg = lines[0] if lines else type(exc).__name__
    key = next((ln.split(":", 1)[1].strip() for ln in lines if ln.startswith("full_key:")), "")
    return f"{msg} (key: {key})" if key and key not in msg else msg


def _plain(value: Any) -> Any:
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def to_yaml(cfg: Any) -> str:
    """The resolved config as YAML (Enum choices as their names)."""

    def plain(d: Any) -> Any:
        return {k: plain(v) for k, v in d.items()} if isinstance(d, dict) else _plain(d)

    return yaml.safe_dump(plain(dataclasses.asdict(cfg)), sort_keys=False)


def describe(cfg: Any, prefix: str = "") -> list[tuple[str, Any, str]]:
    """``(dotted key, value, help)`` for every leaf of the config, in declaration order."""
    rows: list[tuple[str, Any, str]] = []
    for f in dataclasses.fields(cfg):
        value = getattr(cfg, f.name)
        key = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(value):
            rows += describe(value, prefix=f"{key}.")
        else:
            rows.append((key, _plain(value), f.metadata.get("help", "")))
    return rows


def with_before(config: type, base: dict) -> dict:
    """``base`` (a run's ``config.yaml``) with each setting it lacks that declares a ``before`` value
    (``setting(..., before=...)``: how runs ran before the setting existed) set to that value, so an old
    run resumes as it started."""
    out = dict(base)
    for f in dataclasses.fields(config):
        node = _node_type(f)
        if node is not None and isinstance(out.get(f.name, {}), dict):
            filled = with_before(node, out.get(f.name, {}))
            if filled or f.name in out:
                out[f.name] = filled
        elif f.name not in out and "before" in f.metadata:
            out[f.name] = f.metadata["before"]
    return out


def _node_type(f: dataclasses.Field) -> type | None:
    """The dataclass type of config node ``f`` (a field built by ``field(default_factory=Node)``)."""
    factory = f.default_factory
    return factory if isinstance(factory, type) and dataclasses.is_dataclass(factory) else None


@cache
def run_path_keys(configs: tuple[type, ...] | None = None) -> frozenset[str]:
    """Dotted keys, in ``configs`` (default: every registered algorithm's), of fields marked
    ``setting(..., run_path=True)``: paths to what another run writes."""

    def marked(cfg: Any, prefix: str) -> set[str]:
        keys: set[str] = set()
        for f in dataclasses.fields(cfg):
            value = getattr(cfg, f.name)
            if dataclasses.is_dataclass(value):
                keys |= marked(value, f"{prefix}{f.name}.")
            elif f.metadata.get("run_path"):
                keys.add(f"{prefix}{f.name}")
        return keys

    types = [entry.config for entry in ALGORITHMS.values()] if configs is None else list(configs)
    return frozenset().union(*(marked(config(), "") for config in types))
