"""DreamerV2 learns: real training of the whole loop (replay, world model, imagination, actor-critic)
on two one-state tasks whose best action is known, small enough for CI.

- continuous (the DMC path, dynamics-backprop actor): reward (a + 1) / 2 per step, 20-step episodes.
  The untrained actor's mode (a = 0) and uniform random actions both score 10; the best is 20.
- discrete (the Atari path, REINFORCE actor): reward 1 for action 2 of 4, else 0. Random actions
  score 5; argmax of the untrained actor is one fixed action (0 or 20).

Seen with seeds 0-3 at these settings: continuous 19.7-19.9 after 600 agent steps, discrete 20.

And one task where the state matters (the RSSM must carry it and the actor must use it): a point on
a line, x += 0.2·a, reward 1 − |x| per step, 20-step episodes from x ~ U(−1, 1). Uniform random
actions score 8.6, zero actions 10.1, the best policy 19.4; seen 17.0-17.7 after 1,500 agent
steps with seeds 0, 1 and 3.
"""

import numpy as np
import pytest

import primacy.dreamer.loop as loop
import primacy.envs.snapshot as snapshot
from primacy.api import open_run
from primacy.run.logger import read_metrics


class OneStateTask:
    """A constant observation; the reward depends on the action only."""

    backend = "test"

    def __init__(self, discrete: bool):
        self.discrete, self.act_dim = discrete, 4 if discrete else 1
        self.obs_shape, self.obs_dtype, self.t = (3,), np.dtype(np.float32), 0

    def reset(self):
        self.t = 0
        return np.ones(3, np.float32)

    def step(self, action):
        self.t += 1
        reward = float(np.argmax(action) == 2) if self.discrete else (float(action[0]) + 1) / 2
        return np.ones(3, np.float32), reward, False, self.t >= 20

    def snapshot(self):
        return {"t": self.t}

    def restore(self, state):
        self.t = state["t"]


class Point:
    """x in [-1.5, 1.5], x += 0.2·a, reward 1 - |x|; 20-step episodes from a random start."""

    backend, discrete, act_dim = "test", False, 1
    obs_shape, obs_dtype = (1,), np.dtype(np.float32)

    def __init__(self, seed: int):
        self.rng, self.t, self.x = np.random.default_rng(seed), 0, 0.0

    def reset(self):
        self.t, self.x = 0, float(self.rng.uniform(-1, 1))
        return np.array([self.x], np.float32)

    def step(self, action):
        self.t += 1
        self.x = float(np.clip(self.x + 0.2 * float(action[0]), -1.5, 1.5))
        return np.array([self.x], np.float32), 1.0 - abs(self.x), False, self.t >= 20

    def snapshot(self):
        return {"t": self.t, "x": self.x, "rng": self.rng.bit_generator.state}

    def restore(self, state):
        self.t, self.x, self.rng.bit_generator.state = state["t"], state["x"], state["rng"]


SLOW = pytest.mark.slow  # the second seeds: make test-slow


@pytest.mark.parametrize("seed", [0, pytest.param(1, marks=SLOW)])
def test_dreamer_learns_to_steer_a_point_to_the_origin(tmp_path, monkeypatch, seed):
    monkeypatch.setattr(loop, "make_env", lambda cfg, s: Point(s))
    monkeypatch.setattr(snapshot, "BACKENDS", [*snapshot.BACKENDS, snapshot.OwnSnapshotBackend("test")])
    run = open_run("dreamer", ["env=dmc/cartpole-balance", "obs=state", "overlay=tiny", "total_steps=1500",
                               "prefill=200", "train_every=2", "model.lr=1e-3", "behaviour.actor_lr=1e-4",
                               "behaviour.critic_lr=3e-4", "eval.every=250", "eval.episodes=5", f"seed={seed}",
                               f"run.dir={tmp_path}", "run.tensorboard=false"])
    run.train()
    run.shell.close()
    final = float(read_metrics(tmp_path / "metrics.csv")[-1]["eval_return"])
    assert final >= 14.0, final  # random 8.6, zero actions 10.1, best 19.4


@pytest.mark.parametrize("discrete, actor_lr, seed", [(False, 1e-4, 0), pytest.param(False, 1e-4, 1, marks=SLOW),
                                                      (True, 1e-3, 0), pytest.param(True, 1e-3, 1, marks=SLOW)])
def test_dreamer_learns_the_best_action(tmp_path, monkeypatch, discrete, actor_lr, seed):
    monkeypatch.setattr(loop, "make_env", lambda cfg, s: OneStateTask(discrete))
    monkeypatch.setattr(snapshot, "BACKENDS", [*snapshot.BACKENDS, snapshot.OwnSnapshotBackend("test")])
    env = ["env=atari/pong"] if discrete else ["env=dmc/cartpole-balance", "obs=state"]
    run = open_run("dreamer", [*env, "overlay=tiny", "total_steps=600", "prefill=100", "train_every=2",
                               "model.lr=1e-3", f"behaviour.actor_lr={actor_lr}", "behaviour.critic_lr=3e-4" if not
                               discrete else "behaviour.critic_lr=1e-3", "eval.every=200", "eval.episodes=2",
                               f"seed={seed}", f"run.dir={tmp_path}", "run.tensorboard=false"])
    run.train()
    run.shell.close()
    final = float(read_metrics(tmp_path / "metrics.csv")[-1]["eval_return"])
    assert final >= 17.0, final  # random: 10 (continuous) / 5 (discrete); best 20
