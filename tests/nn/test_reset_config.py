"""The reset.* configs of every algorithm share one base: an Enum target, an interval, and (MBPO, Dreamer)
the ResetSpec knobs, refused unless reset.target=model."""

import pytest

from primacy.config import ConfigError, build_config
from primacy.dreamer.config import DreamerResetConfig, DreamerResetTarget
from primacy.mbpo.config import ModelResetConfig, ResetTarget
from primacy.modelfree.config import AgentResetConfig, AgentResetTarget
from primacy.nn.reset_config import ResetConfig, SpecResetConfig


def _error(algo: str, settings: list[str]) -> str:
    with pytest.raises(ConfigError) as exc:
        build_config(algo, ["overlay=tiny", *settings])
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


@pytest.mark.parametrize("algo, layers", [("mbpo", "last:1"), ("dreamer", "transition_predictor.hidden.0")])
def test_spec_knobs_need_target_model(algo, layers):
    assert _error(algo, [f"reset.layers={layers}"]) == (
        "reset.layers applies to reset.target=model only (reset.target=none)")
    assert build_config(algo, ["overlay=tiny", "reset.target=model", f"reset.layers={layers}"]).reset.layers == layers


def test_mbpos_agent_reset_takes_no_spec_knobs():
    assert _error("mbpo", ["reset.target=agent", "reset.members=2"]) == (
        "reset.members applies to reset.target=model only (reset.target=agent)")


def test_sac_alone_has_no_spec_knobs():
    assert "reset.layers" in _error("sac", ["reset.layers=last:1"])
    assert "reset.target" in _error("sac", ["reset.target=model"])


def test_targets_are_enums_of_each_algorithm():
    assert issubclass(ModelResetConfig, SpecResetConfig) and issubclass(DreamerResetConfig, SpecResetConfig)
    assert issubclass(AgentResetConfig, ResetConfig) and not issubclass(AgentResetConfig, SpecResetConfig)
    assert build_config("dreamer", ["reset.target=model"]).reset.target is DreamerResetTarget.model
    assert ModelResetConfig(target="agent").target is ResetTarget.agent  # a string from Python code is coerced
    with pytest.raises(ConfigError, match=r"reset.target must be one of none \| agent, got 'model'"):
        AgentResetConfig(target="model")


def test_the_schedule_never_fires_without_a_target():
    assert ModelResetConfig(interval=10).schedule(100).interval == 0
    assert AgentResetConfig(target=AgentResetTarget.agent, interval=10).schedule(100, start=5).interval == 10
