"""DreamerV2's registry entry (DMC from pixels, Atari 100k; one seed per run)."""

from primacy.dreamer.config import DreamerConfig
from primacy.run.algorithm import Algorithm, domain_preset_name

__all__ = ["DREAMER_ENTRY"]

DREAMER_ENTRY = Algorithm("dreamer", "DreamerV2 with transition-predictor resetting (DMC, Atari 100k)", DreamerConfig,
                          "primacy.dreamer.loop:Dreamer", "dreamer", domain_preset_name,
                          "primacy.dreamer.validate:check_dreamer", utd_axis="utd_mult")
