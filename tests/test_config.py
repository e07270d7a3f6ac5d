import pytest
import yaml

from primacy.config import ConfigError, build_config, describe, to_yaml


def test_hopper_preset_follows_the_paper():
    cfg = build_config("mbpo", ["env=Hopper-v5"])
    assert cfg.total_steps == 130_000 and cfg.agent.utd == 20
    assert cfg.model.members == 7 and cfg.model.hidden == [400, 400, 400, 400]
    assert cfg.agent.hidden == [256, 256, 256] and cfg.agent.batch_size == 256 and cfg.agent.lr == 3e-4
    assert cfg.model.interval == 250 and cfg.warmup_steps == 5000
    assert (cfg.reset.interval, cfg.reset.layers, cfg.reset.members) == (20_000, "last:2", "all")
    assert build_config("mbpo", ["env=HalfCheetah-v5"]).agent.utd == 40


def test_overrides_and_overlays_apply_in_order():
    cfg = build_config("mbpo", ["env=Hopper-v5", "overlay=official_model", "model.hidden=[300,300]", "seed=3"])
    assert cfg.model.hidden == [300, 300] and cfg.model.act == "swish" and cfg.seed == 3
    assert build_config("mbpo", ["model.utd_mult=10"]).model.interval == 25


@pytest.mark.parametrize(
    "override, needle",
    [
        ("model.hiden=[3]", "hiden"),
        ("seed=abc", "seed"),
        ("env=NoSuchEnv-v0", "NoSuchEnv-v0"),
        ("reset.interval=-5", "reset.interval"),
        ("reset.target=model reset.layers=last:9", "last:9"),
        ("reset.target=model reset.members=9", "member"),
        ("reset.layers=last:1", "applies to reset.target=model only"),
        ("reset.target=critic", "reset.target"),
        ("overlay=nope", "nope"),
        ("novalue", "key=value"),
        ("model.elites=9", "model.elites"),
        ("device=tpu", "device"),
        ("env=Ant-v4", "termination=never"),
        ("diag.reserved_last=-1", "diag.reserved_last must be >= 0"),
    ],
)
def test_bad_settings_raise_one_line_errors(override, needle):
    with pytest.raises(ConfigError) as exc:
        build_config("mbpo", override.split(" "))
    msg = str(exc.value)
    assert needle in msg and "\n" not in msg


def test_every_key_is_documented():
    rows = describe(build_config("mbpo", []))
    assert len(rows) > 50
    assert all(help for _, _, help in rows), [k for k, _, h in rows if not h]


@pytest.mark.parametrize("fast", [True, False])
def test_precision_defaults_to_auto_and_a_new_config_pins_what_it_resolves_to(monkeypatch, fast):
    """Issue 12: bf16 is the default where the hardware has it; a new run's config names the
    precision it trains in, and a resume reads it back unchanged wherever it runs."""
    from primacy.agents.sac import SACConfig
    from primacy.mbpo.dynamics import DynamicsConfig

    assert SACConfig().precision == "auto" and DynamicsConfig().precision == "auto"
    monkeypatch.setattr("primacy.nn.ensemble.fast_bf16", lambda device_type: fast)
    want = "bf16" if fast else "fp32"
    cfg = build_config("mbpo", ["env=Hopper-v5", "device=cpu"])
    assert cfg.agent.precision == want and cfg.model.precision == want
    assert build_config("sac", ["env=Hopper-v5", "device=cpu"]).agent.precision == want
    assert build_config("mbpo", ["device=cpu", "agent.precision=fp32"]).agent.precision == "fp32"
    for algo in ("mbpo", "sac"):  # the small CI and smoke networks stay fp32 (bf16 is slower there on a CPU)
        for overlay in ("ci", "tiny"):
            assert build_config(algo, [f"overlay={overlay}", "device=cpu"]).agent.precision == "fp32"
    saved = yaml.safe_load(to_yaml(cfg))  # what config.yaml holds
    monkeypatch.setattr("primacy.nn.ensemble.fast_bf16", lambda device_type: not fast)
    resumed = build_config("mbpo", [], base=saved)
    assert resumed.agent.precision == want and resumed.model.precision == want
    unpinned = build_config("mbpo", [], base=saved | {"agent": saved["agent"] | {"precision": "auto"}})
    assert unpinned.agent.precision == "auto"  # a resume's config is taken as it is, not pinned again
