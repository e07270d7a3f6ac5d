import pytest

from primacy.config import ConfigError, build_config, describe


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
