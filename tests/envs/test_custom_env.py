"""``env=module:ClassOrFactory``: a user's own gymnasium env for MBPO and SAC alone, snapshotted for
exact resume when its state is plain data, and resumed by restarting the interrupted episode when not."""

import json
import shutil
import sys
import textwrap

import pytest

from primacy import api
from primacy.agents.offpolicy import OffPolicyLearner
from primacy.cli import main
from primacy.run.launch import Interrupted
from primacy.run.logger import read_metrics

POINT_MASS = '''
import gymnasium as gym
import numpy as np


class PointMass(gym.Env):
    """A point on a line pushed towards 0; ten lines of a user's own task."""

    def __init__(self):
        self.observation_space = gym.spaces.Box(-10.0, 10.0, (2,), np.float64)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.x, self.v = 0.0, 0.0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x, self.v = self.np_random.uniform(-1, 1), 0.0
        return np.array([self.x, self.v]), {}

    def step(self, action):
        self.v = 0.9 * self.v + 0.1 * float(action[0]) + 0.01 * self.np_random.normal()
        self.x = float(np.clip(self.x + self.v, -10, 10))
        return np.array([self.x, self.v]), -abs(self.x), False, False, {}


class DictObs(PointMass):
    def __init__(self):
        super().__init__()
        self.observation_space = gym.spaces.Dict({"x": gym.spaces.Box(-10.0, 10.0, (2,), np.float64)})


def broken():
    raise RuntimeError("no licence for the simulator\\nsee the log")


class WrongShape(PointMass):
    def step(self, action):
        obs, *rest = super().step(action)
        return np.append(obs, 0.0), *rest


class NaNAt250(PointMass):
    """Returns a NaN observation at its 250th step (past the checks and the first checkpoints)."""

    def step(self, action):
        obs, *rest = super().step(action)
        self.steps = getattr(self, "steps", 0) + 1
        return (obs * np.nan if self.steps == 250 else obs), *rest


class Holds:
    def __init__(self, thing):
        self.thing = thing


class Opaque(PointMass):
    """An env holding an object that is not plain data: it cannot be snapshotted."""

    def __init__(self):
        super().__init__()
        self.world = Holds(3)
'''
SETTINGS = ["env=user_envs:PointMass", "termination=never", "overlay=tiny", "max_episode_steps=60",
            "run.tensorboard=false"]


@pytest.fixture
def user_envs(tmp_path, monkeypatch):
    (tmp_path / "user_envs.py").write_text(textwrap.dedent(POINT_MASS))
    monkeypatch.syspath_prepend(str(tmp_path))
    sys.modules.pop("user_envs", None)
    yield
    sys.modules.pop("user_envs", None)


def _rows(run_dir):
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(run_dir / "metrics.csv")]


def test_mbpo_and_sac_train_on_a_users_env_and_resume_exactly(user_envs, tmp_path, monkeypatch):
    main(["train", "sac", *[s for s in SETTINGS if not s.startswith("termination")], f"run.dir={tmp_path}/sac",
          "total_steps=300"])
    assert (tmp_path / "sac" / "done.json").exists()
    [ref] = api.train("mbpo", [*SETTINGS, f"run.dir={tmp_path}/ref"])
    original = OffPolicyLearner.update

    def crash(self, n, batches=None):
        if self.shells[0].step >= 430:  # after the checkpoint at 400, mid-episode (episodes of 60 steps)
            raise KeyboardInterrupt
        return original(self, n, batches)

    monkeypatch.setattr(OffPolicyLearner, "update", crash)
    with pytest.raises(Interrupted):
        api.train("mbpo", [*SETTINGS, f"run.dir={tmp_path}/crashed"])
    monkeypatch.undo()
    from primacy.run.rundir import RunDir

    checkpoint = RunDir(tmp_path / "crashed").load_checkpoint()
    assert checkpoint["step"] == 400 and checkpoint["parts"]["stepper"]["env"]["backend"] == "plain"
    api.resume(tmp_path / "crashed")
    assert _rows(tmp_path / "crashed") == _rows(ref)


def test_an_env_that_cannot_be_snapshotted_resumes_by_restarting_its_episode(user_envs, tmp_path, monkeypatch,
                                                                              crash_at, capsys):
    settings = [*SETTINGS, "env=user_envs:Opaque"]
    [ref] = api.train("mbpo", [*settings, f"run.dir={tmp_path}/ref"])
    assert "no snapshot backend (world is not plain data)" in capsys.readouterr().err
    crash_at(430)  # after the checkpoint at 400, 40 steps into an episode of 60
    with pytest.raises(Interrupted):
        api.train("mbpo", [*settings, f"run.dir={tmp_path}/crashed"])
    monkeypatch.undo()
    shutil.copytree(tmp_path / "crashed", tmp_path / "again")
    capsys.readouterr()
    api.resume(tmp_path / "crashed")
    err = capsys.readouterr().err
    note = "env Opaque cannot be snapshotted: the episode interrupted after 40 steps"
    assert err.count(note) == 1, err
    events = [json.loads(line) for line in (tmp_path / "crashed" / "reset_events.jsonl").read_text().splitlines()]
    assert [(e["env_step"], e["kind"], e["target"]) for e in events] == [(400, "resume", "stepper")]
    assert note in events[0]["what"]
    resumed, uninterrupted = _rows(tmp_path / "crashed"), _rows(ref)
    assert len(resumed) == len(uninterrupted)
    assert resumed[:4] == uninterrupted[:4]  # rows up to the checkpoint at step 400 are the ones written before it
    assert resumed[4:] != uninterrupted[4:]  # the restarted episode changes what follows
    api.resume(tmp_path / "again")  # the rest is exact: a second resume of the same checkpoint agrees row for row
    assert _rows(tmp_path / "again") == resumed


def test_bad_user_envs_are_one_line_exit_2(user_envs, tmp_path, capsys):
    for env, needle in [("user_envs:Missing", "user_envs has no class or factory Missing"),
                        ("no_such_module_xyz:Env", "cannot import no_such_module_xyz"),
                        ("user_envs:DictObs", "has Dict observations; SAC and MBPO need a flat Box"),
                        ("user_envs:broken", "env=user_envs:broken: building it raised RuntimeError: no licence for "
                                             "the simulator see the log"),
                        ("user_envs:WrongShape", "user_envs:WrongShape: step() returned an observation of shape (3,), "
                                                 "but its observation_space is (2,)")]:
        with pytest.raises(SystemExit) as exc:
            main(["train", "mbpo", f"env={env}", "termination=never", "overlay=tiny", f"run.dir={tmp_path}/x"])
        err = capsys.readouterr().err
        assert exc.value.code == 2 and len(err.strip().splitlines()) == 1 and needle in err, err
        assert not (tmp_path / "x").exists()


def test_a_nan_observation_stops_the_run_at_its_step_naming_the_env(user_envs, tmp_path, capsys):
    """Exit 3 at the step the env returned it, before it enters D_env; the last good checkpoint (step 200)
    is kept and no done.json is written. (Evaluations at step 1000 only: the eval env is a copy that
    would reach its own 250th step first.)"""
    with pytest.raises(SystemExit) as exc:
        main(["train", "sac", "env=user_envs:NaNAt250", "overlay=tiny", "max_episode_steps=60", "total_steps=1000",
              "eval.every=1000", "run.checkpoint_every=100", "run.tensorboard=false", f"run.dir={tmp_path}/run"])
    err = capsys.readouterr().err.strip().splitlines()
    assert exc.value.code == 3
    assert "non-finite observation from NaNAt250's step() at env step 250" in err[-1], err
    from primacy.run.rundir import RunDir

    run = RunDir(tmp_path / "run")
    assert run.load_checkpoint()["step"] == 200 and not (tmp_path / "run" / "done.json").exists()
