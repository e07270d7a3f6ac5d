"""precision=auto: bf16 exactly where the device has fast bf16 matmuls, and it reaches the matmuls."""

import pytest
import torch

import primacy.nn.ensemble as ensemble
from primacy.agents.sac import SAC, SACConfig
from primacy.nn.ensemble import EnsembleMLP, Precision, autocast, precision_note, resolve_precision


@pytest.fixture
def cpu_bf16(monkeypatch):
    """Pretend the CPU has (True) or lacks (False) fast bf16."""
    def set_(has: bool):
        ensemble.fast_bf16.cache_clear()
        monkeypatch.setattr(torch.cpu, "_is_amx_tile_supported", lambda: has)
        monkeypatch.setattr(torch.cpu, "_is_avx512_bf16_supported", lambda: has)
    yield set_
    ensemble.fast_bf16.cache_clear()


@pytest.mark.parametrize("has", [True, False])
def test_auto_resolves_by_the_hardware_and_explicit_settings_win(cpu_bf16, has):
    cpu_bf16(has)
    cpu = torch.device("cpu")
    assert resolve_precision("auto", cpu) is (Precision.bf16 if has else Precision.fp32)
    assert resolve_precision("fp32", cpu) is Precision.fp32 and resolve_precision("bf16", cpu) is Precision.bf16
    net = EnsembleMLP(2, 4, [8], 3)
    with autocast(cpu, "auto"):
        out = net(torch.randn(5, 4))
    assert out.dtype == (torch.bfloat16 if has else torch.float32)
    assert precision_note({"agent": "auto", "model": "fp32"}, cpu) == (
        f"matmul precision: agent {'bf16' if has else 'fp32'} (auto), model fp32")


def test_auto_sac_updates_like_bf16_where_bf16_is_fast(cpu_bf16):
    """The same seed gives bit-equal updates with auto and with bf16 on a fast-bf16 CPU, and fp32's without."""
    def losses(precision: str) -> list[float]:
        torch.manual_seed(0)
        agent = SAC(3, 2, SACConfig(hidden=[16, 16], precision=precision), target_entropy=-2.0)
        batch = {"obs": torch.randn(1, 32, 3), "act": torch.rand(1, 32, 2) * 2 - 1, "rew": torch.randn(1, 32),
                 "next_obs": torch.randn(1, 32, 3), "done": torch.zeros(1, 32)}  # one seed: [S=1, B, ...]
        return [float(agent.update(batch)["critic_loss"]) for _ in range(3)]

    cpu_bf16(True)
    assert losses("auto") == losses("bf16") != losses("fp32")
    cpu_bf16(False)
    assert losses("auto") == losses("fp32")


def test_a_bf16_dynamics_model_keeps_its_output_layer_in_fp32():
    """The hidden layers' matmuls run in bf16, the head's in fp32 (all-bf16 fit Hopper 4-14% worse:
    benchmarks/bf16_model_parity.py)."""
    from primacy.mbpo.dynamics import DynamicsConfig, ProbabilisticEnsemble

    torch.manual_seed(0)
    model = ProbabilisticEnsemble(5, 2, DynamicsConfig(members=3, elites=2, hidden=[16, 16], precision="bf16"))
    x = torch.randn(3, 8, 7)
    cpu = torch.device("cpu")
    with autocast(cpu, "bf16"):
        h = model.net.features(x)
        all_bf16 = model.net.head(h).float()
    assert h.dtype == torch.bfloat16
    fp32_head = model.net.head(h.float())
    mean, _ = model.predict(x)
    assert torch.equal(mean, fp32_head[..., : model.target_dim])
    assert not torch.equal(mean, all_bf16[..., : model.target_dim])


def test_bf16_sac_keeps_the_output_layers_of_actor_and_critics_in_fp32():
    """Q-values and the policy's mean and log-std come from an fp32 output layer on bf16 features;
    in fp32, ``mixed`` is ``forward`` bit for bit."""
    from primacy.agents.sac import squashed_gaussian

    torch.manual_seed(0)
    agent = SAC(5, 2, SACConfig(hidden=[16, 16], precision="bf16"), target_entropy=-2.0)
    obs, act, cpu = torch.randn(8, 5) * 30, torch.rand(8, 2) * 2 - 1, torch.device("cpu")
    with autocast(cpu, "bf16"):
        h = agent.critic.features(torch.cat([obs, act], -1))
        q_all_bf16 = agent.critic.head(h).float().squeeze(-1)
        a_all_bf16 = torch.tanh(agent.actor(obs).float().squeeze(0)[..., :2])
    assert h.dtype == torch.bfloat16
    q = agent.q_value(obs, act, seed=0)  # [2, B]: the seed's twins
    assert q.dtype == torch.float32 and torch.equal(q, agent.critic.head(h.float()).squeeze(-1))
    assert not torch.equal(q, q_all_bf16)
    assert torch.equal(agent.q_value(obs.unsqueeze(0), act.unsqueeze(0)), q.unsqueeze(0))  # [S, 2, B], the same
    action, _ = squashed_gaussian(agent.actor.mixed(obs, "bf16"), deterministic=True)
    assert action.shape == (1, 8, 2)  # the member axis
    assert torch.equal(action, torch.tanh(agent.actor.mixed(obs, "bf16")[..., :2]))
    assert not torch.equal(action.squeeze(0), a_all_bf16)
    x = torch.randn(8, 7)
    assert torch.equal(agent.critic.mixed(x, "fp32"), agent.critic(x))


@pytest.mark.parametrize("capability, fast", [((7, 0), False), ((7, 5), False), ((8, 0), True), ((9, 0), True)])
def test_auto_picks_bf16_only_on_gpus_with_bf16_tensor_cores(monkeypatch, capability, fast):
    """A V100 or T4 emulates bf16 (slower than fp32): auto stays fp32 there."""
    ensemble.fast_bf16.cache_clear()
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    monkeypatch.setattr(torch.cuda, "get_device_capability", lambda device=None: capability)
    try:
        assert ensemble.fast_bf16("cuda") is fast
    finally:
        ensemble.fast_bf16.cache_clear()
