"""``termination=learned``: a class-balanced termination classifier trained with the dynamics model."""

import pytest
import torch

from primacy import api
from primacy.cli import main
from primacy.envs import termination_fn
from primacy.envs.user_termination import random_transitions
from primacy.mbpo.dynamics import DynamicsConfig
from primacy.mbpo.learned_termination import (
    TerminationConfig,
    TerminationHead,
    holdout_scores,
    make_term_optimizer,
    train_termination,
)
from primacy.run.launch import Interrupted
from primacy.run.logger import read_metrics
from primacy.run.rundir import RunDir

SETTINGS = ["env=Hopper-v5", "overlay=tiny", "termination=learned", "run.tensorboard=false"]


def _synthetic(n, gen):
    """Transitions whose episode ends where next_obs[0] > 2.33: about 1% terminal."""
    obs, act, nxt = (torch.randn(n, d, generator=gen) for d in (3, 1, 3))
    return {"obs": obs, "act": act, "next_obs": nxt, "rew": torch.zeros(n), "done": (nxt[:, 0] > 2.33).float()}


def test_the_class_balanced_head_finds_rare_terminations():
    """10 trainings of 200 updates on 1% terminal transitions; seen: precision/recall 0.84/0.89 (c = 0.5),
    0.67/0.95 (c = 0), 0.96/0.69 (c = 1) on 50k fresh transitions."""
    gen = torch.Generator().manual_seed(0)
    data, test = _synthetic(8000, gen), _synthetic(50_000, gen)
    torch.manual_seed(0)
    head = TerminationHead(3, 1, TerminationConfig())
    optim = make_term_optimizer(head)
    for _ in range(10):  # ten model trainings
        stats = train_termination(head, optim, [data], DynamicsConfig(), [gen])[0]
    scores = {}
    for c in (0.0, 0.5, 1.0):
        head.cfg = TerminationConfig(prior_correction=c)
        scores[c] = holdout_scores(head.fn(0)(test["obs"], test["act"], test["next_obs"]), test["done"] > 0.5)
    assert 0.005 < scores[0.5]["positive_rate"] < 0.015
    assert scores[0.5]["recall"] > 0.8 and scores[0.5]["precision"] > 0.75 and scores[0.5]["accuracy"] > 0.995, scores
    assert scores[0.0]["recall"] > scores[0.5]["recall"] > scores[1.0]["recall"], scores
    assert scores[0.0]["precision"] < scores[0.5]["precision"] < scores[1.0]["precision"], scores
    assert stats["term_recall"] > 0.75 and 0.0 < stats["term_positive_rate"] < 0.03, stats  # on its own holdout


def test_holdout_scores_without_positives_count_as_right():
    real, none = torch.tensor([False, False, True, True]), torch.zeros(4, dtype=torch.bool)
    assert holdout_scores(torch.tensor([False, True, True, False]), real) == {
        "accuracy": 0.5, "precision": 0.5, "recall": 0.5, "positive_rate": 0.5}
    assert holdout_scores(none, none) == {"accuracy": 1.0, "precision": 1.0, "recall": 1.0, "positive_rate": 0.0}


def test_the_head_reads_only_the_state_reached_unless_told():
    head = TerminationHead(3, 2, TerminationConfig())
    assert head.net.hidden[0].weight.shape[1] == 3
    assert TerminationHead(3, 2, TerminationConfig(inputs="all")).net.hidden[0].weight.shape[1] == 8


def _rows(run_dir):
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(run_dir / "metrics.csv")]


def test_hopper_trains_with_a_learned_termination_and_resumes_bit_identically(tmp_path, monkeypatch, crash_at,
                                                                               assert_same_state):
    main(["train", "mbpo", *SETTINGS, "seeds=0,1", f"run.dir={tmp_path}/ref"])
    rows = read_metrics(tmp_path / "ref" / "s0" / "metrics.csv")
    trained = [{k: float(r[k]) for k in r if k.startswith("model_term_")} for r in rows if r["model_term_accuracy"]]
    assert len(trained) == 5 and all(0.5 <= r["model_term_accuracy"] <= 1.0 for r in trained), trained
    assert all(0.0 < r["model_term_positive_rate"] < 0.2 for r in trained), trained  # random Hopper: ~1 in 25
    head = RunDir(tmp_path / "ref" / "s0").load_checkpoint()["parts"]["term_head"]
    exact, learned = termination_fn("Hopper-v5"), TerminationHead(11, 3, TerminationConfig())
    learned.load_seed_states([head])
    real = {k: torch.as_tensor(v) for k, v in random_transitions("Hopper-v5", 123, 2000).items()}  # never seen
    obs, act, next_obs = (real[k].float() for k in ("obs", "act", "next_obs"))
    assert torch.equal(exact(obs, act, next_obs), real["terminated"])
    scores = holdout_scores(learned.fn(0)(obs, act, next_obs), real["terminated"])
    # after 600 steps (seen: accuracy 0.970, recall 0.56 at 4.5% terminal): better than "never terminates"
    assert scores["accuracy"] > 1.0 - scores["positive_rate"] + 0.005 and scores["recall"] > 0.3, scores

    crash_at(450)  # after the checkpoint at 400
    with pytest.raises(Interrupted):
        api.train("mbpo", [*SETTINGS, "seeds=0,1", f"run.dir={tmp_path}/crashed"])
    monkeypatch.undo()
    api.resume(tmp_path / "crashed" / "s0")
    for seed in ("s0", "s1"):
        assert _rows(tmp_path / "crashed" / seed) == _rows(tmp_path / "ref" / seed)
        a, b = (RunDir(tmp_path / d / seed).load_checkpoint()["parts"] for d in ("crashed", "ref"))
        for part in ("term_head", "term_optim", "model", "agent"):
            assert_same_state(a[part], b[part], part)
    assert not (tmp_path / "crashed" / "s0" / "reset_events.jsonl").exists()  # Hopper resumes exactly: no note


@pytest.mark.parametrize("args, needle", [
    (["termination=never", "term.hidden=[8]"], "term.* configures termination=learned"),
    (["termination=learnt"], "termination must be auto, never, learned or module:function"),
    (["termination=learned", "term.threshold=1.5"], "term.threshold"),
])
def test_bad_termination_settings_are_one_line_exit_2(args, needle, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["train", "mbpo", "env=Hopper-v5", "overlay=tiny", *args, f"run.dir={tmp_path}/x"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and len(err.strip().splitlines()) == 1 and needle in err, err
    assert not (tmp_path / "x").exists()
