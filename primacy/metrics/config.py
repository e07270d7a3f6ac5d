"""Settings of the diagnostics (``diag.*``; the paper's Appendix A and plasticity measures)."""

from __future__ import annotations

from dataclasses import dataclass

from primacy.fields import at_least, positive, setting

__all__ = ["PlasticityDiagConfig"]


@dataclass(frozen=True)
class PlasticityDiagConfig:
    """Plasticity of the agent's networks (``diag.*``)."""

    batch: int = setting(1000, "env transitions per diagnostic estimate")
    plasticity: bool = setting(True, "log dormant fraction, parameter norm and srank of the networks")
    dormant_threshold: float = setting(0.025, "ReDo score at or below which a unit counts as dormant")

    def __post_init__(self) -> None:
        positive("diag.batch", self.batch)
        at_least("diag.dormant_threshold", self.dormant_threshold, 0.0)
