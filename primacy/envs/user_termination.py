"""A termination function of your own for model rollouts (``termination=module:function``).

The function takes batched torch tensors ``(obs [N, o], act [N, a], next_obs [N, o])`` and returns
``[N]`` booleans: whether the real env would return ``terminated=True`` for the transition into
``next_obs`` (not ``truncated``: time limits are the env's, never the model's). An integer or float
tensor of 0s and 1s is taken as booleans (1: terminated); other values are refused. It is called on
the dynamics model's predictions, float32, on the run's device.

:func:`load_termination` imports it; :func:`check_termination` runs it once, before anything of
the run is built, on real transitions of the env (random actions, the run's seed) and refuses it
with one line naming the first transition where it disagrees with the env. The comparison
feeds float64 observations, so a correct function is not refused for float32 rounding at a
bound; a float32 call must give the same shape.
"""

from __future__ import annotations

import numpy as np
import torch

from primacy.envs.entry_point import import_named, is_entry_point_spec
from primacy.envs.make import make_env
from primacy.envs.termination import TerminationFn
from primacy.errors import ConfigError

__all__ = ["CHECK_STEPS", "check_termination", "is_function_spec", "load_termination"]

CHECK_STEPS = 2000
"""Real env steps (random actions) a user's function is checked on."""

def is_function_spec(value: str) -> bool:
    """Whether ``value`` reads as ``module:function``."""
    return is_entry_point_spec(value)


def load_termination(spec: str) -> TerminationFn:
    """The function named by ``module:function``, its 0/1 results read as booleans; :class:`ConfigError`
    (one line) if it cannot be used."""
    where = f"termination={spec}"
    if not is_function_spec(spec):
        raise ConfigError(f"{where}: expected auto, never, learned or module:function (e.g. mytask.terms:done)")
    fn, problem = import_named(spec, where, "function")
    if fn is None:
        raise ConfigError(problem)

    def terminated(obs: torch.Tensor, act: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
        return _as_bool(fn(obs, act, next_obs))

    terminated.__wrapped__ = fn  # type: ignore[attr-defined]
    return terminated


def _as_bool(out: torch.Tensor) -> torch.Tensor:
    """A termination result as booleans: bool as it is, 0/1 of another dtype as ``!= 0``."""
    return out if not isinstance(out, torch.Tensor) or out.dtype == torch.bool else out != 0


def random_transitions(env_id: str, seed: int, steps: int) -> dict[str, np.ndarray]:
    """``steps`` real transitions of ``env_id`` under uniform random actions (float64 ``obs``, ``act``,
    ``next_obs``; bool ``terminated``), episodes restarted at termination or truncation."""
    env = make_env(env_id, seed=seed)
    rows: dict[str, list] = {"obs": [], "act": [], "next_obs": [], "terminated": []}
    try:
        obs, _ = env.reset()
        for _ in range(steps):
            act = env.action_space.sample()
            next_obs, _, terminated, truncated, _ = env.step(act)
            for k, v in zip(rows, (obs, act, next_obs, terminated), strict=True):
                rows[k].append(np.asarray(v, dtype=np.float64).ravel() if k != "terminated" else bool(v))
            obs = next_obs
            if terminated or truncated:
                obs, _ = env.reset()
    finally:
        env.close()
    return {k: np.stack(v) if k != "terminated" else np.array(v) for k, v in rows.items()}


def _call(fn: TerminationFn, where: str, obs: torch.Tensor, act: torch.Tensor, next_obs: torch.Tensor
          ) -> torch.Tensor:
    """The user's function (the one :func:`load_termination` wraps) on one batch, its result checked."""
    try:
        out = getattr(fn, "__wrapped__", fn)(obs, act, next_obs)
    except Exception as exc:
        raise ConfigError(f"{where}: raised {type(exc).__name__} on a batch of {len(obs)} transitions "
                          f"of shape obs {tuple(obs.shape)}, act {tuple(act.shape)}: {exc}") from None
    if not isinstance(out, torch.Tensor):
        raise ConfigError(f"{where}: returned a {type(out).__name__}; it must return a torch bool tensor [N]")
    if tuple(out.shape) != (len(obs),):
        raise ConfigError(f"{where}: returned shape {tuple(out.shape)} for {len(obs)} transitions; "
                          f"it must return [N] = ({len(obs)},)")
    other = out[(out != 0) & (out != 1)] if out.dtype != torch.bool else out[:0]  # only 0/1 read as booleans
    if other.numel():
        raise ConfigError(f"{where}: returned {out.dtype} values other than 0 and 1 (e.g. {other[0].item():g}); "
                          "it must return booleans, or 0/1 for terminated")
    return _as_bool(out)


def check_termination(fn: TerminationFn, spec: str, env_id: str, seed: int, steps: int = CHECK_STEPS) -> int:
    """Refuse ``fn`` (one line) unless it returns the env's ``terminated`` flag on ``steps`` real transitions
    of ``env_id`` with uniformly random actions; returns how many of them terminated."""
    where = f"termination={spec}"
    data = random_transitions(env_id, seed, steps)
    t = {k: torch.as_tensor(v) for k, v in data.items() if k != "terminated"}
    _call(fn, where, t["obs"].float(), t["act"].float(), t["next_obs"].float())  # as rollouts call it
    got = _call(fn, where, t["obs"], t["act"], t["next_obs"]).cpu().numpy()
    wrong = np.flatnonzero(got != data["terminated"])
    if wrong.size:
        i = int(wrong[0])
        shown = np.array2string(data["next_obs"][i][:6], precision=3, separator=", ")
        raise ConfigError(f"{where}: disagrees with {env_id} on {wrong.size} of {steps} real transitions; the "
                          f"first, #{i}: env terminated={bool(data['terminated'][i])}, function "
                          f"{bool(got[i])} (next_obs[:6] = {shown})")
    return int(data["terminated"].sum())
