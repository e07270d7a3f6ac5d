"""Named counters of a run (resets, updates, trainings, flags), checkpointed as one part."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__all__ = ["Counters"]


class Counters:
    """Attributes given at construction, saved and restored as a dict: ``Counters(resets=0)``."""

    def __init__(self, **initial: Any):
        self.__dict__.update(initial)

    if TYPE_CHECKING:  # its attributes are the names it was built with
        def __getattr__(self, name: str) -> Any: ...

        def __setattr__(self, name: str, value: Any) -> None: ...

    def state_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)

    def load_state_dict(self, state: dict[str, Any]) -> None:
        unknown = state.keys() - self.__dict__.keys()
        if unknown:
            raise KeyError(f"unknown counters {sorted(unknown)}")
        self.__dict__.update(state)
