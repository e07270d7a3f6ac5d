"""DreamerV2 on gymnasium tasks (``env=gym/ID``): rendered frames, image observations, discrete and
continuous actions, exact resume, and one-line refusals."""

import sys
import textwrap

import numpy as np
import pytest

from primacy.api import open_run
from primacy.cli import main
from primacy.dreamer.loop import Dreamer
from primacy.run.logger import read_metrics

RENDER = ["env=gym/InvertedPendulum-v5", "obs=render", "overlay=tiny", "total_steps=120", "prefill=40",
          "eval.every=60", "run.checkpoint_every=40", "run.tensorboard=false", "run.progress=false"]

GRID = '''
import gymnasium as gym
import numpy as np


class Dots(gym.Env):
    """A dot on an 8x8 image walks left or right (Discrete(2)); the episode ends at an edge."""

    def __init__(self):
        self.observation_space = gym.spaces.Box(0, 255, (8, 8, 1), np.uint8)
        self.action_space = gym.spaces.Discrete(2)
        self.x, self.t = 4, 0

    def _image(self):
        img = np.zeros((8, 8, 1), np.uint8)
        img[:, self.x] = 255
        return img

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x, self.t = int(self.np_random.integers(2, 6)), 0
        return self._image(), {}

    def step(self, action):
        self.x += 1 if action == 1 else -1
        self.t += 1
        edge = self.x in (0, 7)
        return self._image(), float(edge and self.x == 7), edge, self.t >= 30, {}
'''


def _metrics(run_dir):
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(run_dir / "metrics.csv")]


def _train(run_dir, settings):
    run = open_run("dreamer", [*settings, f"run.dir={run_dir}"])
    try:
        run.train()
    finally:
        run.shell.close()
    return run


def test_a_mujoco_task_from_its_rendered_frames_resumes_exactly(tmp_path, monkeypatch):
    main(["train", "dreamer", *RENDER, f"run.dir={tmp_path}/ref"])
    obs = np.load(sorted((tmp_path / "ref" / "replay").glob("*.obs.npy"))[0])
    assert obs.shape[1:] == (3, 64, 64) and obs.dtype == np.uint8 and obs.std() > 1  # 64x64 RGB renders
    rows = read_metrics(tmp_path / "ref" / "metrics.csv")
    assert [int(r["env_step"]) for r in rows] == [60, 120] and np.isfinite(float(rows[-1]["model_loss"]))
    real = Dreamer.update

    def crash(self):
        if self.shell.step == 90:  # after the checkpoint at 80
            raise KeyboardInterrupt
        return real(self)

    monkeypatch.setattr(Dreamer, "update", crash)
    with pytest.raises(KeyboardInterrupt):
        _train(tmp_path / "crashed", RENDER)
    monkeypatch.setattr(Dreamer, "update", real)
    run = open_run("dreamer", [*RENDER, f"run.dir={tmp_path}/crashed"], resume=True)
    assert run.shell.step == 80
    run.train()
    run.shell.close()
    assert _metrics(tmp_path / "crashed") == _metrics(tmp_path / "ref")


@pytest.fixture
def dots(tmp_path, monkeypatch):
    (tmp_path / "user_dots.py").write_text(textwrap.dedent(GRID))
    monkeypatch.syspath_prepend(str(tmp_path))
    sys.modules.pop("user_dots", None)
    yield
    sys.modules.pop("user_dots", None)


def test_a_users_image_task_with_discrete_actions_trains(dots, tmp_path):
    run = _train(tmp_path / "dots", ["env=gym/user_dots:Dots", "obs=pixels", "overlay=tiny", "total_steps=100",
                                     "prefill=40", "eval.every=50", "run.tensorboard=false", "run.progress=false"])
    assert run.discrete and run.act_dim == 2
    obs = np.load(sorted((tmp_path / "dots" / "replay").glob("*.obs.npy"))[0])
    assert obs.shape[1:] == (1, 64, 64) and set(np.unique(obs)) <= {0, 255} and (obs == 255).any()
    terminal = np.load(sorted((tmp_path / "dots" / "replay").glob("*.is_terminal.npy"))[0])
    assert terminal.any()  # the edge ends episodes: the discount head sees real terminals


@pytest.mark.parametrize("env, obs, needle", [
    ("gym/CartPole-v1", "pixels", "obs=pixels needs uint8 image observations"),
    ("gym/FrozenLake-v1", "state", "obs=state needs a flat Box observation"),
    ("gym/NoSuchEnv-v0", "state", "unknown environment id 'NoSuchEnv-v0'"),
    ("dmc/cartpole-swingup", "render", "obs=render exists only for gym/ envs"),
])
def test_gym_tasks_that_do_not_fit_are_one_line_exit_2(env, obs, needle, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["train", "dreamer", f"env={env}", f"obs={obs}", "overlay=tiny", f"run.dir={tmp_path}/x"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and len(err.strip().splitlines()) == 1 and needle in err, err
    assert not (tmp_path / "x").exists()
