"""What the evaluation of a step with a reset measures (``eval.before_reset``) and how an old run resumes."""

import pytest

from primacy import api
from primacy.config import build_config, with_before
from primacy.run.logger import read_metrics

SETTINGS = ["env=InvertedPendulum-v5", "overlay=tiny", "total_steps=600", "eval.every=200", "reset.interval=400",
            "run.tensorboard=false"]


def _returns(run_dir) -> dict[int, float]:
    return {int(r["env_step"]): float(r["eval_return"]) for r in read_metrics(run_dir / "metrics.csv")}


@pytest.mark.parametrize("algo", ["sac", "mbpo"])
def test_the_evaluation_of_a_reset_step_measures_the_agent_before_the_reset(algo, tmp_path):
    """By default (the paper's code) the step-400 evaluation of a run whose agent is reset at 400 is that of the
    same run without the reset; with ``eval.before_reset=false`` it is the fresh agent's. The order changes
    nothing else: both reset runs agree at every other row."""
    [plain] = api.train(algo, [*SETTINGS, f"run.dir={tmp_path}/plain"])
    [first] = api.train(algo, [*SETTINGS, "reset.target=agent", f"run.dir={tmp_path}/first"])
    [after] = api.train(algo, [*SETTINGS, "reset.target=agent", "eval.before_reset=false", f"run.dir={tmp_path}/after"])
    plain, first, after = _returns(plain), _returns(first), _returns(after)
    assert sorted(first) == [200, 400, 600]
    assert first[200] == plain[200] and first[400] == plain[400]  # the agent that trained up to step 400
    assert after[400] != plain[400]  # a freshly initialised actor
    assert first[600] == after[600] and first[200] == after[200]


def test_a_run_started_before_a_setting_existed_resumes_with_its_before_value():
    """A ``config.yaml`` without ``eval.before_reset`` (written before it existed) resumes evaluating after the
    reset, as it ran; a new run evaluates first; a value the file holds is kept."""
    old = {"env": "InvertedPendulum-v5", "eval": {"every": 200}}
    assert with_before(build_config("sac", check=False).__class__, old)["eval"] == {"every": 200, "before_reset": False}
    assert not build_config("sac", base=old, check=False).eval.before_reset
    assert build_config("sac", check=False).eval.before_reset
    kept = {"env": "InvertedPendulum-v5", "eval": {"every": 200, "before_reset": True}}
    assert build_config("sac", base=kept, check=False).eval.before_reset


def test_the_row_of_a_reset_step_counts_that_reset(tmp_path):
    """The evaluation comes first, but the row's counters are the step's own: ``reset_count`` at the reset
    step already counts it, as it did when the evaluation came after the reset."""
    [first] = api.train("sac", [*SETTINGS, "reset.target=agent", f"run.dir={tmp_path}/first"])
    [after] = api.train("sac", [*SETTINGS, "reset.target=agent", "eval.before_reset=false",
                                f"run.dir={tmp_path}/after"])
    counts = [[int(r["reset_count"]) for r in read_metrics(d / "metrics.csv")] for d in (first, after)]
    assert counts[0] == counts[1] == [0, 1, 1]
