"""The one algorithm registry, used by the command line, sweeps and reports.

Each algorithm's package defines its entry (:class:`~primacy.run.algorithm.Algorithm`, in its
``entry.py``); this module collects them, and gives MBPO's entry its AutoMBPO schedule plug-in
(``autombpo/plugin.py``; switched on by ``autombpo.controller``). A new algorithm adds one entry here (see
``docs/new-algorithm.md``). Programs that run many runs (sweeps, the AutoMBPO controller training) are
drivers above this registry (``primacy/drivers/``); this module does not know them.
"""

from __future__ import annotations

from primacy.autombpo.plugin import with_controller
from primacy.dreamer.entry import DREAMER_ENTRY
from primacy.errors import ConfigError
from primacy.mbpo.entry import MBPO_ENTRY
from primacy.modelfree.entry import SAC_ENTRY
from primacy.probe.entry import PROBE_ENTRY
from primacy.run.algorithm import Algorithm

__all__ = ["ALGORITHMS", "DEFAULT_ALGORITHM", "algorithm"]

ALGORITHMS: dict[str, Algorithm] = {e.name: e for e in (with_controller(MBPO_ENTRY), SAC_ENTRY, DREAMER_ENTRY,
                                                        PROBE_ENTRY)}

DEFAULT_ALGORITHM = "mbpo"
"""What a sweep group runs when neither it nor its preset names an ``algo``."""


def algorithm(name: str) -> Algorithm:
    """The registry entry of ``name`` (``ConfigError`` when there is none)."""
    if name not in ALGORITHMS:
        raise ConfigError(f"unknown algorithm {name!r}; choose one of {sorted(ALGORITHMS)}")
    return ALGORITHMS[name]
