"""make_env conventions, seeding, time limits and per-env settings."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

from primacy.envs import MBPO_ENV_KWARGS, known_env, make_env, obs_act_dims, target_entropy

DIMS = {
    "Ant-v5": (27, 8),
    "Humanoid-v5": (45, 17),
    "Hopper-v5": (11, 3),
    "Walker2d-v5": (17, 6),
    "HalfCheetah-v5": (17, 6),
    "InvertedPendulum-v5": (4, 1),
}


@pytest.mark.parametrize("env_id", list(DIMS))
def test_mbpo_observation_dims(env_id: str) -> None:
    env = make_env(env_id, seed=0)
    obs, _ = env.reset()
    assert obs.shape == (DIMS[env_id][0],) == env.observation_space.shape
    assert env.action_space.shape == (DIMS[env_id][1],)
    assert env.step(env.action_space.sample())[0].shape == obs.shape
    env.close()
    assert obs_act_dims(env_id) == DIMS[env_id]


def test_constructor_kwargs_override_mbpo_defaults() -> None:
    env = make_env("Ant-v5", include_cfrc_ext_in_observation=True)
    assert env.observation_space.shape == (105,)


def _trajectory(env: gymnasium.Env, steps: int = 5) -> list[np.ndarray]:
    obs, _ = env.reset()
    out = [obs]
    for _ in range(steps):
        out.append(env.action_space.sample())
        out.append(env.step(out[-1])[0])
    return out


@pytest.mark.parametrize("env_id", ["Hopper-v5", "Ant-v5"])
def test_seed_reproduces_reset_actions_and_steps(env_id: str) -> None:
    a, b = _trajectory(make_env(env_id, seed=3)), _trajectory(make_env(env_id, seed=3))
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    c = _trajectory(make_env(env_id, seed=4))
    assert not np.array_equal(a[0], c[0]) and not np.array_equal(a[1], c[1])
    # The seed is that of the first reset: the same as gymnasium's reset(seed=...).
    assert np.array_equal(a[0], gymnasium.make(env_id, **MBPO_ENV_KWARGS.get(env_id, {})).reset(seed=3)[0])


def test_seed_applies_to_first_reset_only_and_explicit_seed_wins() -> None:
    env = make_env("Hopper-v5", seed=3)
    first = env.reset()[0]
    assert not np.array_equal(env.reset()[0], first)  # later resets continue the seeded stream
    assert np.array_equal(env.reset(seed=3)[0], first)
    explicit = make_env("Hopper-v5", seed=3).reset(seed=5)[0]
    assert np.array_equal(explicit, gymnasium.make("Hopper-v5").reset(seed=5)[0])


def test_max_episode_steps_override() -> None:
    env = make_env("HalfCheetah-v5", seed=0, max_episode_steps=5)
    env.reset()
    truncated = [env.step(env.action_space.sample())[3] for _ in range(5)]
    assert truncated == [False] * 4 + [True]
    assert make_env("HalfCheetah-v5").spec.max_episode_steps == 1000


def test_unknown_id() -> None:
    assert known_env("Hopper-v5") and known_env("CartPole-v1")
    assert not known_env("Hopper-v99") and not known_env("NoSuchEnv-v0")
    with pytest.raises(ValueError, match="unknown environment id 'Hopper-v99'") as info:
        make_env("Hopper-v99")
    assert "\n" not in str(info.value)


def test_target_entropy() -> None:
    expected = {"Hopper-v5": -1.0, "Walker2d-v5": -3.0, "HalfCheetah-v5": -3.0, "Ant-v5": -4.0, "Humanoid-v5": -2.0}
    for env_id, value in expected.items():
        assert target_entropy(env_id, act_dim=99) == value
    assert target_entropy("Hopper-v4", 3) == -1.0
    assert target_entropy("HumanoidStandup-v5", 17) == -17.0
    assert target_entropy("InvertedPendulum-v5", 1) == -1.0
    assert target_entropy("Swimmer-v5", 2) == -2.0
