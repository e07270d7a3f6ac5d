"""Termination functions against the real gymnasium v5 envs: rollouts, perturbed states and bound values."""

from __future__ import annotations

from functools import cache

import gymnasium
import numpy as np
import pytest
import torch

from primacy.envs import has_termination_fn, make_env, termination_fn

TERMINATING = ["Hopper-v5", "Walker2d-v5", "Ant-v5", "Humanoid-v5", "InvertedPendulum-v5", "InvertedDoublePendulum-v5"]
NEVER = ["HalfCheetah-v5", "Swimmer-v5", "Reacher-v5", "Pusher-v5", "HumanoidStandup-v5"]
OBS_DIM = {
    "Hopper-v5": 11,
    "Walker2d-v5": 17,
    "Ant-v5": 27,
    "Humanoid-v5": 45,
    "InvertedPendulum-v5": 4,
    "InvertedDoublePendulum-v5": 9,
}

# Perturbation half-widths: (qpos scale, qvel scale, {qpos index: scale} for the checked coordinates), wide
# enough to cross every health range from the states that rollouts visit.
PERTURB = {
    "Hopper-v5": (0.3, 3.0, {1: 0.7, 2: 0.4}),
    "Walker2d-v5": (0.3, 3.0, {1: 0.9, 2: 1.5}),
    "Ant-v5": (0.3, 3.0, {2: 0.6}),
    "Humanoid-v5": (0.2, 2.0, {2: 0.7}),
    "InvertedPendulum-v5": (0.1, 1.0, {1: 0.4}),
    "InvertedDoublePendulum-v5": (0.3, 2.0, {1: 1.0, 2: 1.0}),
}
ROLLOUT_STEPS = 2000
PERTURBED = 1500


def _flags(env_id: str, obs: np.ndarray, act: np.ndarray, next_obs: np.ndarray) -> np.ndarray:
    obs_t, act_t, next_t = (torch.as_tensor(np.asarray(x), dtype=torch.float64) for x in (obs, act, next_obs))
    return termination_fn(env_id)(obs_t, act_t, next_t).numpy()


def _uniform(rng: np.random.Generator, space: gymnasium.spaces.Box) -> np.ndarray:
    return rng.uniform(space.low, space.high).astype(space.dtype)


def _rollouts(env_id: str, steps: int, seed: int) -> dict[str, np.ndarray]:
    """Random-action transitions through the full wrapped env, resetting at episode ends."""
    env = make_env(env_id, seed=seed)
    rng = np.random.default_rng(seed)
    data: dict[str, list] = {k: [] for k in ("obs", "act", "next_obs", "terminated", "qpos", "qvel")}
    obs, _ = env.reset()
    for _ in range(steps):
        act = _uniform(rng, env.action_space)
        next_obs, _, terminated, truncated, _ = env.step(act)
        for key, value in zip(
            data, (obs, act, next_obs, terminated, env.unwrapped.data.qpos, env.unwrapped.data.qvel), strict=True
        ):
            data[key].append(np.copy(value))
        obs = next_obs
        if terminated or truncated:
            obs, _ = env.reset()
    env.close()
    return {k: np.stack(v) for k, v in data.items()}


def _perturbed(env_id: str, bases: dict[str, np.ndarray], n: int, seed: int) -> dict[str, np.ndarray]:
    """One env step from ``n`` noisy copies of visited states (set with ``set_state``)."""
    env = make_env(env_id)
    env.reset(seed=seed)
    u = env.unwrapped
    rng = np.random.default_rng(seed)
    pos_scale, vel_scale, extra = PERTURB[env_id]
    scale = np.full(u.model.nq, pos_scale)
    for i, s in extra.items():
        scale[i] = s
    data: dict[str, list] = {k: [] for k in ("obs", "act", "next_obs", "terminated", "max_abs_qvel")}
    for _ in range(n):
        j = rng.integers(len(bases["qpos"]))
        qpos = bases["qpos"][j] + rng.uniform(-1, 1, u.model.nq) * scale
        qvel = bases["qvel"][j] + rng.uniform(-1, 1, u.model.nv) * vel_scale
        u.set_state(qpos, qvel)
        obs = u._get_obs()
        act = _uniform(rng, env.action_space)
        next_obs, _, terminated, _, _ = u.step(act)
        for key, value in zip(data, (obs, act, next_obs, terminated, np.abs(u.data.qvel).max()), strict=True):
            data[key].append(np.copy(value))
    env.close()
    return {k: np.stack(v) for k, v in data.items()}


def _assert_agrees(env_id: str, data: dict[str, np.ndarray], what: str) -> None:
    predicted = _flags(env_id, data["obs"], data["act"], data["next_obs"])
    real = data["terminated"].astype(bool)
    bad = np.flatnonzero(predicted != real)
    assert bad.size == 0, (
        f"{env_id} {what}: {bad.size}/{real.size} disagreements, e.g. next_obs={data['next_obs'][bad[0]].tolist()} "
        f"real={real[bad[0]]} predicted={predicted[bad[0]]}"
    )


@pytest.mark.parametrize("env_id", TERMINATING)
def test_matches_real_env(env_id: str) -> None:
    seed = TERMINATING.index(env_id)
    rollouts = _rollouts(env_id, ROLLOUT_STEPS, seed)
    _assert_agrees(env_id, rollouts, "rollouts")
    perturbed = _perturbed(env_id, rollouts, PERTURBED, seed)
    if env_id == "Hopper-v5":  # its ±100 check reads unclipped qvel, which obs clips to ±10 (module docstring)
        assert perturbed["max_abs_qvel"].max() < 100.0
    _assert_agrees(env_id, perturbed, "perturbed states")
    flags = np.concatenate([rollouts["terminated"], perturbed["terminated"]])
    assert flags.sum() >= 20 and (~flags).sum() >= 20, f"{env_id}: too few terminal or alive samples"


nextafter = np.nextafter
INF, NAN = float("inf"), float("nan")
# (env, {qpos index: value}, {qvel index: value}, terminated), applied to the env's initial state.
EDGES = [
    ("Hopper-v5", {1: 0.7}, {}, True),
    ("Hopper-v5", {1: nextafter(0.7, 1.0)}, {}, False),
    ("Hopper-v5", {1: 1e300}, {}, False),
    ("Hopper-v5", {1: INF}, {}, True),
    ("Hopper-v5", {2: 0.2}, {}, True),
    ("Hopper-v5", {2: nextafter(0.2, 0.0)}, {}, False),
    ("Hopper-v5", {2: -0.2}, {}, True),
    ("Hopper-v5", {2: nextafter(-0.2, 0.0)}, {}, False),
    ("Hopper-v5", {3: 100.0}, {}, True),
    ("Hopper-v5", {3: nextafter(100.0, 0.0)}, {}, False),
    ("Hopper-v5", {5: -100.0}, {}, True),
    ("Hopper-v5", {}, {4: 9.99}, False),
    ("Hopper-v5", {}, {4: NAN}, True),
    ("Walker2d-v5", {1: 0.8}, {}, True),
    ("Walker2d-v5", {1: nextafter(0.8, 1.0)}, {}, False),
    ("Walker2d-v5", {1: 2.0}, {}, True),
    ("Walker2d-v5", {1: nextafter(2.0, 0.0)}, {}, False),
    ("Walker2d-v5", {2: 1.0}, {}, True),
    ("Walker2d-v5", {2: nextafter(1.0, 0.0)}, {}, False),
    ("Walker2d-v5", {2: -1.0}, {}, True),
    ("Walker2d-v5", {2: nextafter(-1.0, 0.0)}, {}, False),
    ("Walker2d-v5", {3: 150.0}, {0: 150.0}, False),  # v5 Walker has no state range
    ("Ant-v5", {2: 0.2}, {}, False),  # Ant's z range is inclusive
    ("Ant-v5", {2: nextafter(0.2, 0.0)}, {}, True),
    ("Ant-v5", {2: 1.0}, {}, False),
    ("Ant-v5", {2: nextafter(1.0, 2.0)}, {}, True),
    ("Ant-v5", {7: 1e6}, {3: 1e6}, False),
    ("Ant-v5", {}, {3: INF}, True),
    ("Ant-v5", {}, {5: NAN}, True),
    ("Humanoid-v5", {2: 1.0}, {}, True),
    ("Humanoid-v5", {2: nextafter(1.0, 2.0)}, {}, False),
    ("Humanoid-v5", {2: 2.0}, {}, True),
    ("Humanoid-v5", {2: nextafter(2.0, 0.0)}, {}, False),
    ("Humanoid-v5", {2: 0.5}, {}, True),  # healthy for Ant, not for Humanoid
    ("Humanoid-v5", {}, {3: NAN}, False),  # Humanoid v5 checks z only
    ("InvertedPendulum-v5", {1: 0.2}, {}, False),
    ("InvertedPendulum-v5", {1: nextafter(0.2, 1.0)}, {}, True),
    ("InvertedPendulum-v5", {1: -0.2}, {}, False),
    ("InvertedPendulum-v5", {1: nextafter(-0.2, -1.0)}, {}, True),
    ("InvertedPendulum-v5", {}, {0: INF}, True),
    ("InvertedPendulum-v5", {0: NAN}, {}, True),
]


def _idp_angles(y: float, bend: float, sign: float) -> dict[int, float]:
    """Hinge angles putting the double pendulum's tip at height ``y`` (``0.6 (cos a + cos(a+b))``)."""
    a = sign * np.arccos(y / (1.2 * np.cos(bend / 2))) - bend / 2
    return {1: float(a), 2: bend}


for _bend in (0.0, 0.3, -0.7):
    for _sign in (1.0, -1.0):
        EDGES.append(("InvertedDoublePendulum-v5", _idp_angles(1.0 + 1e-9, _bend, _sign), {}, False))
        EDGES.append(("InvertedDoublePendulum-v5", _idp_angles(1.0 - 1e-9, _bend, _sign), {}, True))


@cache
def _frozen_env(env_id: str) -> gymnasium.Env:
    """The unwrapped env with a no-op simulator: ``step`` judges exactly the state set with ``set_state``."""
    env = make_env(env_id).unwrapped
    env.reset(seed=0)
    env.do_simulation = lambda ctrl, n_frames: None
    return env


@pytest.mark.parametrize(("env_id", "qpos_set", "qvel_set", "expected"), EDGES)
def test_bounds(env_id: str, qpos_set: dict, qvel_set: dict, expected: bool) -> None:
    env = _frozen_env(env_id)
    qpos, qvel = env.init_qpos.copy(), env.init_qvel.copy()
    for i, v in qpos_set.items():
        qpos[i] = v
    for i, v in qvel_set.items():
        qvel[i] = v
    env.set_state(qpos, qvel)
    obs = env._get_obs()
    with np.errstate(all="ignore"):
        next_obs, _, terminated, _, _ = env.step(np.zeros(env.action_space.shape))
    assert terminated == expected, "the env's own rule changed"
    assert _flags(env_id, obs[None], np.zeros((1, *env.action_space.shape)), next_obs[None]).tolist() == [expected]


def test_hopper_velocity_clipping_caveat() -> None:
    """Hopper's ±100 check reads unclipped qvel; obs clips it to ±10, so only an unclipped prediction shows it."""
    env = _frozen_env("Hopper-v5")
    qvel = env.init_qvel.copy()
    qvel[3] = 150.0
    env.set_state(env.init_qpos.copy(), qvel)
    next_obs, _, terminated, _, _ = env.step(np.zeros(3))
    assert terminated and next_obs[5 + 3] == 10.0
    fn = termination_fn("Hopper-v5")
    clipped = torch.as_tensor(next_obs[None])
    unclipped = clipped.clone()
    unclipped[0, 5 + 3] = 150.0
    assert fn(clipped, torch.zeros(1, 3), clipped).tolist() == [False]
    assert fn(unclipped, torch.zeros(1, 3), unclipped).tolist() == [True]


@pytest.mark.parametrize("env_id", TERMINATING)
def test_nan_in_checked_coordinate_is_terminal(env_id: str) -> None:
    index = {"InvertedPendulum-v5": 1, "InvertedDoublePendulum-v5": 3}.get(env_id, 0)
    next_obs = torch.zeros(2, OBS_DIM[env_id], dtype=torch.float64)
    next_obs[:, 0] = {"Hopper-v5": 1.25, "Walker2d-v5": 1.25, "Ant-v5": 0.75, "Humanoid-v5": 1.4}.get(env_id, 0.0)
    if env_id == "InvertedDoublePendulum-v5":
        next_obs[:, 3:5] = 1.0  # upright: cos θ1 = cos θ2 = 1
    next_obs[1, index] = float("nan")
    assert termination_fn(env_id)(next_obs, torch.zeros(2, 1), next_obs).tolist() == [False, True]


@pytest.mark.parametrize("env_id", NEVER)
def test_never_terminating_envs(env_id: str) -> None:
    data = _rollouts(env_id, 150, seed=7)
    assert not data["terminated"].any()
    assert not _flags(env_id, data["obs"], data["act"], data["next_obs"]).any()
    garbage = torch.randn(64, data["obs"].shape[1]) * 1e3
    garbage[0, 0] = float("nan")
    out = termination_fn(env_id)(garbage, torch.zeros(64, data["act"].shape[1]), garbage)
    assert out.dtype == torch.bool and out.shape == (64,) and not out.any()


@pytest.mark.parametrize("env_id", [*TERMINATING, "never"])
def test_shape_and_dtype_contract(env_id: str) -> None:
    fn = termination_fn(env_id)
    dim = OBS_DIM.get(env_id, 5)
    obs = torch.randn(32, dim)  # float32, as a model predicts
    out = fn(obs, torch.zeros(32, 2), obs)
    assert out.dtype == torch.bool and out.shape == (32,) and out.device == obs.device
    assert fn(obs.view(4, 8, dim), torch.zeros(4, 8, 2), obs.view(4, 8, dim)).shape == (4, 8)
    assert torch.equal(fn(obs.double(), torch.zeros(32, 2), obs.double()), out)
    if env_id != "never":
        with pytest.raises(ValueError, match="expects next_obs"):
            fn(torch.zeros(3, dim + 1), torch.zeros(3, 2), torch.zeros(3, dim + 1))


def test_registry() -> None:
    for env_id in [*TERMINATING, *NEVER, "never"]:
        assert has_termination_fn(env_id)
    assert termination_fn("never") is termination_fn("HalfCheetah-v5")
    assert termination_fn("Humanoid-v5") is not termination_fn("Ant-v5")
    assert not has_termination_fn("Hopper-v4")
    with pytest.raises(ValueError, match="no termination function for CartPole-v1; pass termination=never"):
        termination_fn("CartPole-v1")
