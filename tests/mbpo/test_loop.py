"""Algorithm 1's ordering: resets, retraining before rollouts, agent resets, batch mixing."""

from pathlib import Path

import pytest
import torch

from primacy.api import open_run
from primacy.mbpo.loop import MBPO


def _run(tmp_path: Path, *extra: str) -> MBPO:
    return open_run("mbpo", ["overlay=tiny", f"run.dir={tmp_path}", "run.tensorboard=false",
                             "run.checkpoint_every=0", *extra])


@pytest.mark.parametrize("coupled", ["true", "false"])
def test_reset_model_is_retrained_before_any_rollout(tmp_path, monkeypatch, coupled):
    # reset interval 130 is not a multiple of the model interval (100) nor of rollouts (every 50)
    import primacy.mbpo.loop as loop

    log: list[str] = []
    for name in ("train_model", "reset"):
        original = getattr(MBPO, name)

        def wrapped(self, *a, _orig=original, _name=name, **kw):
            out = _orig(self, *a, **kw)
            log.append(_name)  # recorded when it has happened
            return out

        monkeypatch.setattr(MBPO, name, wrapped)
    real_rollout = loop.branched_rollout

    def rollout(*a, **kw):
        log.append("rollout")
        return real_rollout(*a, **kw)

    monkeypatch.setattr(loop, "branched_rollout", rollout)
    run = _run(tmp_path, "reset.target=model", "reset.interval=130", f"rollout.coupled={coupled}",
               "rollout.every=50")
    run.train()
    run.shells[0].close()
    assert log.count("reset") == 3  # steps 260, 390, 520 (the warm-up ends at 200)
    assert log.count("rollout") == (5 if coupled == "true" else 9)
    for i, name in enumerate(log):
        if name == "reset":
            later = log[i + 1:]
            if "rollout" in later:
                assert "train_model" in later[: later.index("rollout")], log


def test_model_reset_changes_only_the_last_two_hidden_layers(tmp_path):
    run = _run(tmp_path, "reset.target=model", "total_steps=250")
    run.train()
    before = {k: v.clone() for k, v in run.model.state_dict().items()}
    run.reset()
    after = run.model.state_dict()
    changed = {k for k in before if not torch.equal(before[k], after[k])}
    # the tiny model has 2 hidden layers, so last:2 is both; head, bounds and scaler stay
    assert changed == {"net.hidden.0.weight", "net.hidden.0.bias", "net.hidden.1.weight", "net.hidden.1.bias"}
    assert run.model_learner.counters[0].stale and run.learner.counters[0].resets == 1
    run.shells[0].close()


def test_agent_reset_reinitialises_the_agent_not_the_model(tmp_path):
    run = _run(tmp_path, "reset.target=agent", "total_steps=250")
    run.train()
    agent = run.learner.agent
    model_before = {k: v.clone() for k, v in run.model.state_dict().items()}
    actor_before = {k: v.clone() for k, v in agent.actor.state_dict().items()}
    run.reset()
    assert all(torch.equal(v, run.model.state_dict()[k]) for k, v in model_before.items())
    assert any(not torch.equal(v, agent.actor.state_dict()[k]) for k, v in actor_before.items())
    assert not run.model_learner.counters[0].stale
    run.shells[0].close()


def test_sac_batches_mix_real_and_model_data(tmp_path, monkeypatch):
    run = _run(tmp_path, "total_steps=250", "real_ratio=0.25", "agent.batch_size=64")
    run.train()
    # mark model-buffer transitions so they can be told apart from real ones
    for chunk in run.model_buffers[0].chunks:
        chunk["rew"].fill_(1234.0)
    seen = []
    monkeypatch.setattr(run.learner.agent, "update", lambda batch: seen.append(batch["rew"].clone()) or {})
    run.update_agent(3)
    assert len(seen) == 3
    for rew in seen:
        assert rew.shape == (1, 64)  # one seed
        assert int((rew == 1234.0).sum()) == 48  # 75% model data
    run.shells[0].close()


def test_rollout_length_counts_epochs_from_the_end_of_the_warm_up(tmp_path):
    from primacy.mbpo.rollout import rollout_length

    # tiny: warm-up 200, epochs of 100 steps, k grows 1 -> 3 over epochs 2-4 after the warm-up
    run = _run(tmp_path, "total_steps=900", "eval.every=100")
    run.train()
    run.shells[0].close()
    from primacy.run.logger import read_metrics

    ks = {int(r["env_step"]): int(r["rollout_length"]) for r in read_metrics(tmp_path / "metrics.csv")
          if r["rollout_length"]}
    assert ks == {200: 1, 300: 1, 400: 1, 500: 2, 600: 3, 700: 3, 800: 3, 900: 3}
    assert ks[400] != rollout_length(400, run.cfg.rollout)  # counted from step 0, k would grow 200 steps early


def test_the_utd_loop_never_waits_for_the_host(tmp_path, monkeypatch):
    """U_a SAC updates (batch sampling, mixing, updates, targets) read no tensor value on the host: on
    CUDA each would stall the launch queue. Every host read of a tensor raises here."""
    run = _run(tmp_path, "total_steps=250", "agent.utd=5")
    run.train()

    def refuse(*_):
        raise AssertionError("a host read of a tensor inside the UTD loop")

    for name in ("item", "tolist", "__bool__", "__float__", "__int__", "__index__", "numpy"):
        monkeypatch.setattr(torch.Tensor, name, refuse)
    out = run.update_agent(5)  # would raise on any host read
    monkeypatch.undo()
    assert out[0]["sac_updates"] == run.learner.counters[0].updates and float(out[0]["sac_critic_loss"]) >= 0
    run.shells[0].close()
