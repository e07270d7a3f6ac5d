"""MBPO with several seeds (seeds=0,1): one config in one process, each seed in its own run directory."""

import json

import pytest

from primacy import api
from primacy.agents.offpolicy import OffPolicyLearner
from primacy.run.launch import Interrupted
from primacy.run.logger import read_metrics
from primacy.run.rundir import RunDir

# Hopper, tiny sizes: model trainings every 100 steps, a model reset every 200, checkpoints every 200
SETTINGS = ["env=Hopper-v5", "overlay=tiny", "reset.target=model", "reset.interval=200", "run.tensorboard=false"]


def _rows(run_dir):
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(run_dir / "metrics.csv")]


def _parts(run_dir):
    return RunDir(run_dir).load_checkpoint()["parts"]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    return api.train("mbpo", [*SETTINGS, "seeds=0,1", f"run.dir={tmp_path_factory.mktemp('ref')}"])


def test_mbpo_seed_axis_resumes_bit_identically_after_a_crash(reference, tmp_path, monkeypatch, assert_same_state):
    original = OffPolicyLearner.update

    def crash(self, n, batches=None):
        if self.shells[0].step >= 450:
            raise KeyboardInterrupt
        return original(self, n, batches)

    monkeypatch.setattr(OffPolicyLearner, "update", crash)
    with pytest.raises(Interrupted):
        api.train("mbpo", [*SETTINGS, "seeds=0,1", f"run.dir={tmp_path}"])
    monkeypatch.undo()
    assert RunDir(tmp_path / "s0").load_checkpoint()["step"] == 400
    api.resume(tmp_path / "s0")
    for seed in ("s0", "s1"):
        mine, ref = tmp_path / seed, reference[int(seed[1])]
        assert _rows(mine) == _rows(ref)
        assert (mine / "reset_events.jsonl").read_text() == (ref / "reset_events.jsonl").read_text()
        a, b = _parts(mine), _parts(ref)
        for part in ("agent", "model", "model_optim", "model_buffer"):
            assert_same_state(a[part], b[part], part)
    assert _rows(reference[0]) != _rows(reference[1])
    events = [json.loads(ln) for ln in (reference[1] / "reset_events.jsonl").read_text().splitlines()]
    assert [(e["env_step"], e["target"]) for e in events] == [(200, "model"), (400, "model")]  # none at 600, the last


def test_the_first_model_training_of_a_seed_is_its_single_run_s(tmp_path):
    """Up to its first model training a seed has its single run's D_env and generator: the training (split,
    bootstrap, epochs, early stopping, elites) and its diagnostics give the single run's numbers."""
    settings = [*SETTINGS, "total_steps=200"]
    group = api.train("mbpo", [*settings, "seeds=0,1", f"run.dir={tmp_path}/group"])
    [single] = api.train("mbpo", [*settings, "seed=1", f"run.dir={tmp_path}/single"])
    mine, theirs = _rows(group[1])[-1], _rows(single)[-1]
    assert mine["env_step"] == theirs["env_step"] == "200"
    keys = [k for k in theirs if k.startswith("model_") and theirs[k] != ""]
    assert "model_holdout_mse" in keys and "model_vme_uniform" in keys
    for k in keys:
        assert float(mine[k]) == pytest.approx(float(theirs[k]), rel=1e-4, abs=1e-6), k
