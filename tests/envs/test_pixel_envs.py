import numpy as np
import pytest

from primacy.envs.atari import AtariConfig, AtariEnv
from primacy.envs.dmc import DMCConfig, DMCEnv


def _run(env, actions):
    return [env.step(a) for a in actions]


def _same(a, b):
    return all(np.array_equal(x[0], y[0]) and x[1:] == y[1:] for x, y in zip(a, b, strict=True))


@pytest.mark.parametrize("task, pixels", [("cartpole-swingup", True), ("cartpole-swingup", False),
                                          ("reacher-hard", True), ("finger-turn_hard", False)])
def test_dmc_snapshot_restores_bit_for_bit(task, pixels):
    # reacher and finger-turn draw their target into the *model* at each episode start
    env = DMCEnv(task, 3, DMCConfig(), 2, pixels)
    obs = env.reset()
    assert obs.dtype == (np.uint8 if pixels else np.float32) and (obs.shape == (3, 64, 64) or not pixels)
    rng = np.random.default_rng(0)
    _run(env, rng.uniform(-1, 1, (30, env.act_dim)))
    snap = env.snapshot()
    actions = rng.uniform(-1, 1, (40, env.act_dim))
    ref = _run(env, actions)
    other = DMCEnv(task, 99, DMCConfig(), 2, pixels)  # another seed: everything comes from the snapshot
    other.reset()
    other.restore(snap)
    assert _same(_run(other, actions), ref)


def test_dmc_episode_lasts_the_suite_limit_in_agent_steps():
    env = DMCEnv("cartpole-balance", 0, DMCConfig(), 2, pixels=False)
    env.reset()
    steps, last = 0, False
    while not last:
        _, reward, terminal, last = env.step(np.zeros(1))
        steps += 1
        assert not terminal and 0 <= reward <= 2
    assert steps == 500  # 1000 env steps at action repeat 2


def test_atari_preprocessing_on_real_frames():
    cfg = AtariConfig()
    env = AtariEnv("breakout", 0, cfg, frame_skip=4)
    obs = env.reset()
    assert obs.shape == (1, 64, 64) and obs.dtype == np.uint8 and env.act_dim == 4  # minimal action set
    assert env.ale.getFloat("repeat_action_probability") == 0.0
    starts = set()
    for seed in range(6):  # random no-ops: different start frames per seed
        e = AtariEnv("breakout", seed, cfg, 4)
        e.reset()
        starts.add(e.ale.getEpisodeFrameNumber())
    assert len(starts) > 1 and max(starts) <= 30
    frame0 = env.ale.getFrameNumber()
    obs, reward, terminal, last = env.step(1)  # FIRE
    assert env.ale.getFrameNumber() - frame0 == 4  # frame skip
    # the observation is the max over the last two raw frames, resized to 64x64
    import cv2

    pooled = np.maximum(env._frames[0], env._frames[1])[:, :, 0]
    assert np.array_equal(obs[0], cv2.resize(pooled, (64, 64), interpolation=cv2.INTER_AREA))


def test_atari_frame_skip_one_pools_the_frame_with_itself():
    env = AtariEnv("breakout", 0, AtariConfig(), frame_skip=1)
    env.reset()
    for _ in range(5):
        obs, *_ = env.step(1)
    import cv2

    frame = env.ale.getScreenGrayscale()
    assert np.array_equal(obs[0], cv2.resize(frame, (64, 64), interpolation=cv2.INTER_AREA))


def test_atari_episode_cap_truncates_without_a_terminal():
    env = AtariEnv("pong", 0, AtariConfig(max_frames=400), 4)
    env.reset()
    steps, last = 0, False
    while not last and steps < 200:
        _, _, terminal, last = env.step(0)
        steps += 1
    assert last and not terminal and env.ale.getEpisodeFrameNumber() == 400 and steps < 100  # no-ops count too


def test_atari_snapshot_restores_bit_for_bit_with_sticky_actions():
    cfg = AtariConfig(sticky=0.25)
    env = AtariEnv("breakout", 1, cfg, 4)
    env.reset()
    rng = np.random.default_rng(0)
    _run(env, rng.integers(0, 4, 50))
    snap = env.snapshot()
    actions = rng.integers(0, 4, 200)
    ref = _run(env, actions)
    other = AtariEnv("breakout", 7, cfg, 4)
    other.reset()
    other.restore(snap)
    assert _same(_run(other, actions), ref)


def test_unknown_games_and_tasks_are_refused():
    from primacy.envs.dmc import split_task
    from primacy.errors import ConfigError

    with pytest.raises(ConfigError, match="ROMs"):
        AtariEnv("notagame", 0, AtariConfig(), 4)
    with pytest.raises(ConfigError, match="DOMAIN-TASK"):
        split_task("walker")


def test_both_envs_snapshot_through_the_backend_protocol_and_others_are_refused():
    from primacy.envs.snapshot import SnapshotError, restore_env, snapshot_env

    env = DMCEnv("cartpole-balance", 0, DMCConfig(), 2, pixels=False)
    env.reset()
    state = snapshot_env(env)
    assert state["backend"] == "dm_control"
    ref = _run(env, np.full((5, 1), 0.3))
    restore_env(env, state)
    assert _same(_run(env, np.full((5, 1), 0.3)), ref)
    atari = AtariEnv("pong", 0, AtariConfig(), 4)
    atari.reset()
    assert snapshot_env(atari)["backend"] == "ale"
    with pytest.raises(SnapshotError, match="the snapshot is of a dm_control env"):
        restore_env(atari, state)

    class Unknown:
        backend = "mystery"

    with pytest.raises(SnapshotError, match="no snapshot backend for Unknown"):
        snapshot_env(Unknown())
