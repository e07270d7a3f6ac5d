"""Model-free SAC runs: agent resets, resume bit for bit, and the pre-initialised buffer."""

import dataclasses
from pathlib import Path

import pytest
import torch

from primacy.agents.offpolicy import OffPolicyLearner
from primacy.agents.sac import SAC
from primacy.api import open_run
from primacy.config import build_config
from primacy.modelfree.loop import SACAlone
from primacy.run.logger import read_metrics
from primacy.run.rundir import RunDir

SETTINGS = ["overlay=tiny", "reset.target=agent", "run.tensorboard=false"]


def _run(run_dir: Path, *extra: str, resume: bool = False) -> SACAlone:
    return open_run("sac", [*SETTINGS, f"run.dir={run_dir}", *extra], resume=resume)


def _train(run_dir: Path, *extra: str) -> SACAlone:
    run = _run(run_dir, *extra)
    try:
        run.train()
    finally:
        _close(run)
    return run


def _close(run: SACAlone) -> None:
    for shell in run.shells:
        shell.close()


def _metrics(run_dir: Path) -> list[dict[str, str]]:
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(run_dir / "metrics.csv")]


def _weights(run: SACAlone) -> dict[str, torch.Tensor]:
    agent = run.learner.agent
    nets = {"actor": agent.actor, "critic": agent.critic, "target": agent.critic_target}
    out = {f"{n}.{k}": v.clone() for n, net in nets.items() for k, v in net.state_dict().items()}
    out["log_alpha"] = agent.log_alpha.detach().clone()
    return out


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("sac-reference")
    run = _train(run_dir)
    return run_dir, _weights(run)


def test_agent_reset_changes_the_agent_and_nothing_else(tmp_path):
    run = _run(tmp_path, "agent.init_alpha=0.5")
    learner = run.learner
    for _ in range(250):  # past the warm-up (200): the agent has learned for 50 steps
        learner.env_step()
        if run.step >= run.learning_starts:
            learner.update(run.cfg.agent.utd)
    before = _weights(run)
    buffer = {k: v.clone() for k, v in learner.env_buffers[0].all().items()}
    obs, step = learner.steppers[0].obs.copy(), run.step
    assert learner.reset_agent() == [{"reset_count": 1}]  # one metrics dict per seed
    after = _weights(run)
    for k in before:
        if k != "log_alpha":
            assert not torch.equal(before[k], after[k]), f"{k} was not re-drawn"
    for k in [k for k in after if k.startswith("critic.")]:
        assert torch.equal(after[k], after[k.replace("critic.", "target.", 1)]), "targets copy the fresh critics"
    assert after["log_alpha"].exp().item() == pytest.approx(0.5)
    assert before["log_alpha"].exp().item() != pytest.approx(0.5)
    agent = learner.agent
    for opt in (agent.actor_optim, agent.critic_optim, agent.alpha_optim):
        assert not opt.state, "optimizer state was kept"
    assert all(torch.equal(buffer[k], v) for k, v in learner.env_buffers[0].all().items()), "D_env must survive"
    assert run.step == step and (learner.steppers[0].obs == obs).all() and learner.counters[0].resets == 1
    _close(run)
    assert '"target": "agent"' in (tmp_path / "reset_events.jsonl").read_text()


def test_resets_happen_on_schedule_and_are_logged(reference):
    ref_dir, _ = reference
    rows = read_metrics(ref_dir / "metrics.csv")
    assert [int(r["env_step"]) for r in rows] == [200, 400, 600]
    assert [int(r["reset_count"]) for r in rows] == [0, 1, 1]  # tiny: a reset every 300 steps, none at the last (600)
    assert rows[0]["critic_srank"] and rows[0]["actor_dormant"]  # plasticity at every evaluation


def test_crash_between_checkpoints_then_resume(reference, tmp_path, monkeypatch):
    ref_dir, ref_weights = reference
    original = OffPolicyLearner.update

    def crash(self, n, *args):
        if self.shells[0].step == 450:
            raise KeyboardInterrupt("simulated crash")
        return original(self, n, *args)

    monkeypatch.setattr(OffPolicyLearner, "update", crash)
    with pytest.raises(KeyboardInterrupt):
        _train(tmp_path)
    monkeypatch.setattr(OffPolicyLearner, "update", original)
    assert int(read_metrics(tmp_path / "metrics.csv")[-1]["env_step"]) == 400
    run = _run(tmp_path, resume=True)
    assert run.step == 300  # tiny checkpoints every 300 steps
    run.train()
    _close(run)
    assert _metrics(tmp_path) == _metrics(ref_dir)
    after = _weights(run)
    for k, v in ref_weights.items():
        assert torch.equal(after[k], v), k


def test_pre_initialised_buffer_uses_the_saved_policy(reference, tmp_path):
    ref_dir, _ = reference
    run = _run(tmp_path, f"init.policy={ref_dir}", "init.steps=120", "init.deterministic=true")
    for _ in range(150):
        run.learner.env_step()
    data = run.learner.env_buffers[0].all()
    policy = run.learner.behaviours[0].init_policy
    expected = policy.act(data["obs"][:120], deterministic=True).double()
    assert torch.allclose(data["act"][:120].double(), expected, atol=1e-6)
    random_part = policy.act(data["obs"][120:150], deterministic=True)
    assert (data["act"][120:150] - random_part).abs().max() > 0.1, "after init.steps the warm-up is random again"
    _close(run)


def test_init_steps_default_to_the_warm_up(reference, tmp_path):
    ref_dir, _ = reference
    run = _run(tmp_path, f"init.policy={ref_dir}")
    assert run.learner.behaviours[0].init_steps == run.cfg.warmup_steps == 200
    _close(run)


def test_sac_alone_targets_minus_the_action_size_and_mbpo_keeps_its_per_env_targets(tmp_path):
    sac = _run(tmp_path / "sac", "env=Hopper-v5")
    mbpo = open_run("mbpo", ["env=Hopper-v5", "overlay=tiny", f"run.dir={tmp_path / 'mbpo'}", "run.tensorboard=false"])
    assert sac.learner.agent.target_entropy == -3.0  # -|A| (standard SAC, the resets paper)
    assert mbpo.learner.agent.target_entropy == -1.0  # official MBPO's Hopper value
    explicit = _run(tmp_path / "explicit", "env=Hopper-v5", "agent.target_entropy=-2.5")
    assert explicit.learner.agent.target_entropy == -2.5
    for run in (sac, mbpo, explicit):
        _close(run)


def test_agent_reset_of_a_run_of_two_seeds_draws_each_seed_with_its_own_generator(tmp_path):
    cfg = build_config("sac", [*SETTINGS, f"run.dir={tmp_path}"])
    cfgs = [dataclasses.replace(cfg, seed=s, run=dataclasses.replace(cfg.run, dir=str(tmp_path / f"s{s}")))
            for s in (0, 1)]
    run = SACAlone(cfgs, [RunDir(c.run.dir) for c in cfgs])
    run.start()
    learner = run.learner
    for _ in range(220):  # past the warm-up: both seeds learn
        learner.env_step()
        if run.step >= run.learning_starts:
            learner.update(run.cfg.agent.utd)
    assert [sh.step for sh in run.shells] == [220, 220]
    buffers = [{k: v.clone() for k, v in b.all().items()} for b in learner.env_buffers]
    assert not torch.equal(buffers[0]["obs"], buffers[1]["obs"])  # two seeds, two envs
    gens = []
    for g in learner.gens:  # each seed's generator as the reset will find it
        gens.append(torch.Generator(g.device))
        gens[-1].set_state(g.get_state())
    agent = learner.agent
    assert learner.reset_agent() == [{"reset_count": 1}, {"reset_count": 1}]
    for s, g in enumerate(gens):  # seed s's fresh weights: a one-seed agent reset with its generator
        one = SAC(learner.obs_dim, learner.act_dim, cfg.agent, agent.target_entropy)
        one.reset_agent([g])
        mine = agent.seed_state(s)
        for net in ("actor", "critic", "critic_target"):
            for k, v in one.seed_state(0)[net].items():
                assert torch.equal(mine[net][k], v), (s, net, k)
        assert all(torch.equal(buffers[s][k], v) for k, v in learner.env_buffers[s].all().items()), "D_env survives"
        assert learner.counters[s].resets == 1
    assert not torch.equal(agent.actor.head.weight[0], agent.actor.head.weight[1])
    _close(run)
    for s in (0, 1):
        assert '"target": "agent"' in (tmp_path / f"s{s}" / "reset_events.jsonl").read_text()
