"""``controller.pt``: a trained (or fresh) AutoMBPO controller and what a run needs to use it.

Written atomically and read without unpickling code (``run/checkpoint.py``). Besides the
weights it holds the env it was trained on and ``horizon``, the env steps of its training
runs (for information: the progress feature is measured against each run's own length, as
the original measures it).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from primacy.autombpo.controller import Controller
from primacy.errors import ConfigError
from primacy.run.checkpoint import CheckpointError, load_safe, save_safe

__all__ = ["CONTROLLER_FILE", "ControllerFile", "controller_path", "read_controller", "write_controller"]

CONTROLLER_FILE = "controller.pt"
FORMAT = "primacy-autombpo-controller-1"


@dataclass(frozen=True)
class ControllerFile:
    """The content of a controller file."""

    state: dict[str, Any]
    state_dim: int
    hidden: int
    horizon: int
    env: str
    stage: int

    def build(self) -> Controller:
        net = Controller(self.state_dim, self.hidden)
        net.load_state_dict(self.state)
        return net


def controller_path(where: str | Path) -> Path:
    """``where`` itself, or ``where/controller.pt`` for the run dir of ``primacy train autombpo``."""
    path = Path(where).expanduser()
    return path / CONTROLLER_FILE if path.is_dir() else path


def write_controller(path: str | Path, net: Controller, horizon: int, env: str, stage: int) -> None:
    save_safe(path, {"format": FORMAT, "state": net.state_dict(), "state_dim": net.state_dim,
                     "hidden": net.hidden, "horizon": int(horizon), "env": env, "stage": int(stage)})


def read_controller(where: str | Path) -> ControllerFile:
    """The controller at ``where`` (a file or an autombpo run dir); :class:`ConfigError` if unusable."""
    path = controller_path(where)
    if not path.exists():
        raise ConfigError(f"autombpo.controller={where}: no controller there (expected a {CONTROLLER_FILE} "
                          "or the run dir of `primacy train autombpo`)")
    try:
        data = load_safe(path)
    except CheckpointError as exc:
        raise ConfigError(f"autombpo.controller: {exc}") from None
    if data.get("format") != FORMAT:
        raise ConfigError(f"autombpo.controller: {path} is not an AutoMBPO controller file")
    out = ControllerFile(data["state"], int(data["state_dim"]), int(data["hidden"]), int(data["horizon"]),
                         str(data["env"]), int(data["stage"]))
    try:
        out.build()
    except RuntimeError as exc:
        raise ConfigError(f"autombpo.controller: {path} does not hold a controller "
                          f"({str(exc).splitlines()[0][:120]})") from None
    return out
