"""SAC alone's registry entry (the model-free baseline of Fig. 2)."""

from primacy.agents.behaviour import AGENT_ARTIFACTS
from primacy.modelfree.config import SACRunConfig
from primacy.run.algorithm import Algorithm, gym_preset_name

__all__ = ["SAC_ENTRY"]

SAC_ENTRY = Algorithm("sac", "SAC alone with high UTD and agent resets (Fig. 2)", SACRunConfig,
                      "primacy.modelfree.loop:SACAlone", "sac", gym_preset_name,
                      "primacy.agents.offpolicy:check_offpolicy", artifacts=AGENT_ARTIFACTS, seed_axis=True)
