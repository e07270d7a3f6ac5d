"""MBPO's registry entry: plain MBPO with world model resetting (Algorithm 1); ``primacy/algos.py`` adds the
AutoMBPO plug-in to it."""

from primacy.agents.behaviour import AGENT_ARTIFACTS
from primacy.mbpo.config import MBPOConfig
from primacy.run.algorithm import Algorithm, gym_preset_name

__all__ = ["MBPO_ENTRY"]

MBPO_ENTRY = Algorithm("mbpo", "MBPO with world model resetting (Algorithm 1)", MBPOConfig, "primacy.mbpo.loop:MBPO",
                       "mbpo", gym_preset_name, "primacy.mbpo.validate:check_mbpo", artifacts=AGENT_ARTIFACTS,
                       seed_axis=True, utd_axis="model.utd_mult")
