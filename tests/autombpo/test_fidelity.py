"""AutoMBPO as the original code (apexrl/autombpo) runs it: per-task bounds and presets, the
critic-loss batch, PPO's minibatches, progress, and the rollout-length head where k can move."""

import json
from pathlib import Path

import pytest
import torch

from primacy.api import open_run, program
from primacy.autombpo.controller import Controller
from primacy.autombpo.controller_file import write_controller
from primacy.autombpo.knobs import KnobBounds, Knobs, apply_actions
from primacy.autombpo.schedule import DECISIONS_FILE, q_loss_batch
from primacy.autombpo.state import STATE_NAMES
from primacy.config import build_config
from primacy.data.replay import ReplayBuffer
from primacy.drivers.autombpo_episodes import Episode
from primacy.drivers.autombpo_training import minibatch, trained_heads
from primacy.run.logger import read_metrics

TINY = ["overlay=tiny", "run.tensorboard=false"]


def _forced(path: Path, env: str, up: tuple[str, ...]) -> Path:
    """A controller file whose heads in ``up`` always choose "+1" (the others stay near uniform)."""
    torch.manual_seed(0)
    net = Controller(8)
    with torch.no_grad():
        for head in up:
            net.heads[head][2].bias.copy_(torch.tensor([-50.0, -50.0, 50.0]))
    write_controller(path, net, horizon=600, env=env, stage=0)
    return path


def _driven(run_dir: Path, env: str, up: tuple[str, ...], *extra: str) -> tuple[list[dict], list[dict]]:
    ctl = _forced(run_dir.parent / f"{run_dir.name}-controller.pt", env, up)
    run = open_run("mbpo", [f"env={env}", *TINY, f"run.dir={run_dir}", f"autombpo.controller={ctl}", *extra])
    try:
        run.train()
    finally:
        run.shells[0].close()
    return json.loads((run_dir / DECISIONS_FILE).read_text())["decisions"], read_metrics(run_dir / "metrics.csv")


@pytest.mark.parametrize("env", ["Walker2d-v5", "HalfCheetah-v5"])
def test_on_walker_and_cheetah_k_is_fixed_at_one_as_in_the_original(env):
    cfg = build_config("mbpo", [f"env={env}"], check=False)
    bounds = KnobBounds(cfg.agent.batch_size, cfg.autombpo.max_utd, cfg.autombpo.max_length or cfg.rollout.max_length)
    assert bounds.max_length == 1 and "rollout_length" not in bounds.movable  # its config's schedule: [1, 1]
    episode = Episode(torch.zeros(1, 8), torch.ones(1, 3, dtype=torch.long), torch.zeros(1, 3), torch.zeros(1),
                      0.0, 0.0, {}, bounds.movable)
    assert [h for _, h in trained_heads([episode])] == ["real_ratio", "agent_utd"]  # PPO leaves the k head alone


def test_on_walker_the_rollout_head_moves_k_once_its_range_is_widened(tmp_path):
    decisions, rows = _driven(tmp_path / "run", "Walker2d-v5", ("rollout_length",), "autombpo.max_length=3",
                              "autombpo.interval=50")
    lengths = [d["before"]["rollout_length"] for d in decisions]
    assert lengths[0] == 1 and max(lengths) == 3  # +1 at each epoch's first decision, within [1, 3]
    ks = [float(r["rollout_length"]) for r in rows if r.get("rollout_length")]
    assert ks and max(ks) > 1  # D_model's k followed the head


def test_halfcheetah_driven_run_starts_at_utd_10_and_reaches_40(tmp_path):
    cfg = build_config("mbpo", ["env=HalfCheetah-v5"], check=False)
    assert (cfg.autombpo.max_utd, cfg.autombpo.start_utd, cfg.agent.utd) == (40, 10, 40)
    decisions, _ = _driven(tmp_path / "run", "HalfCheetah-v5", ("agent_utd",), "autombpo.interval=5",
                           "total_steps=360", "eval.every=80")
    utds = [d["before"]["agent_utd"] for d in decisions]
    assert utds[:31] == list(range(10, 41)) and set(utds[31:]) <= {40}  # +1 per decision, from 10 up to 40
    assert decisions[-1]["state"][STATE_NAMES.index("agent_utd")] == pytest.approx(1.0)  # 40 / its maximum


def test_every_other_task_caps_the_utd_at_20_and_starts_at_10():
    for env in ("Hopper-v5", "Walker2d-v5", "Humanoid-v5", "Ant-v5"):
        auto = build_config("mbpo", [f"env={env}"], check=False).autombpo
        assert (auto.max_utd, auto.start_utd) == (20, 10), env
    knobs = Knobs(0.05, 10, 1)
    for _ in range(30):
        knobs = apply_actions(knobs, {"real_ratio": 1, "agent_utd": 2, "rollout_length": 1}, KnobBounds(), False)
    assert knobs.agent_utd == 20


def test_humanoid_has_the_originals_scales_and_controller_budget():
    auto = build_config("mbpo", ["env=Humanoid-v5"], check=False).autombpo
    assert (auto.interval, auto.scales.model_loss, auto.scales.q_loss, auto.scales.policy_shift) == (500, 1, 100, 10)
    train = build_config(program("autombpo"), ["env=Humanoid-v5"], check=False)
    assert (train.stages, train.epochs, train.runs, train.ppo.updates) == (20, 100, 10, 300)
    assert train.ppo.explore * train.stages == 5  # epsilon 1 -> 0 over the first 5 stages, as on Hopper
    hopper = build_config(program("autombpo"), ["env=Hopper-v5"], check=False)
    assert (hopper.stages, hopper.epochs, hopper.ppo.explore * hopper.stages) == (10, 50, 5)
    ant = build_config("mbpo", ["env=Ant-v5"], check=False).autombpo.scales
    assert (ant.model_loss, ant.q_loss, ant.policy_shift) == (1, 20, 80)


def test_the_critic_loss_batch_is_drawn_as_the_original_draws_it():
    env, model = ReplayBuffer(2, 1, 1000), ReplayBuffer(2, 1, 1000)
    for _ in range(500):
        env.add(torch.zeros(2), torch.zeros(1), 1.0, torch.zeros(2), 0.0)
    gen = torch.Generator().manual_seed(0)
    early = q_loss_batch(env, model, 0.05, 100_000, 256, gen)
    assert early["rew"].shape == (256,) and bool((early["rew"] == 1).all())  # D_model empty: one real batch
    for _ in range(500):
        model.add(torch.zeros(2), torch.zeros(1), 0.0, torch.zeros(2), 0.0)
    batch = q_loss_batch(env, model, 0.05, 100_000, 256, gen)
    assert batch["rew"].shape == (100_000,) and int(batch["rew"].sum()) == 5_000  # int(N * ratio) real
    assert build_config("mbpo", [], check=False).autombpo.q_batch == 100_000


def test_ppo_minibatches_hold_distinct_decisions():
    gen = torch.Generator().manual_seed(0)
    for _ in range(50):
        idx = minibatch(70, 64, gen)
        assert len(idx) == 64 and len(set(idx.tolist())) == 64
    assert sorted(minibatch(10, 64, gen).tolist()) == list(range(10))


def test_progress_runs_from_zero_after_the_warm_up_to_one_at_the_end(tmp_path):
    decisions, _ = _driven(tmp_path / "run", "InvertedPendulum-v5", (), "autombpo.interval=100")
    progress = [d["raw"]["progress"] for d in decisions]
    assert progress == pytest.approx([0.0, 0.25, 0.5, 0.75, 1.0])  # decisions at 200..600 of a 600-step run
