import math

import pytest
import torch
from torch import nn

from primacy.dreamer.behaviour import ActorCritic, lambda_return
from primacy.dreamer.config import BehaviourConfig, WorldModelConfig
from primacy.dreamer.networks import ConvDecoder, ConvEncoder, FirstDeconv, OneHotDist, TruncatedNormal
from primacy.dreamer.rssm import kl_balanced
from primacy.dreamer.world_model import WorldModel, preprocess
from primacy.nn.init import fresh_parameters
from primacy.nn.reset import ResetSpec, reset_

SMALL = WorldModelConfig(deter=16, hidden=16, stoch=4, classes=3, depth=4, mlp_layers=2, mlp_units=16)


def _batch(b=2, t=5, obs=(3, 64, 64), act=2, g=None):
    g = g or torch.Generator().manual_seed(0)
    data = {"obs": torch.randint(0, 256, (b, t, *obs), generator=g, dtype=torch.uint8).numpy(),
            "action": torch.rand(b, t, act, generator=g).numpy() * 2 - 1,
            "reward": torch.randn(b, t, generator=g).numpy(),
            "is_first": torch.zeros(b, t).numpy(), "is_terminal": torch.zeros(b, t).numpy()}
    data["is_first"][:, 0] = 1
    return preprocess(data, torch.device("cpu"), 0.99)


def test_conv_shapes_follow_dreamerv2():
    enc, dec = ConvEncoder(3, 4), ConvDecoder(20, 3, 4)
    x = torch.zeros(2, 7, 3, 64, 64)
    assert enc(x).shape == (2, 7, 32 * 4)
    assert dec(torch.zeros(2, 7, 20)).shape == (2, 7, 3, 64, 64)


def test_first_decoder_layer_is_exactly_the_transposed_convolution():
    first, conv = FirstDeconv(12, 5), nn.ConvTranspose2d(12, 5, 5, 2)
    with torch.no_grad():
        nn.init.normal_(first.weight)
        nn.init.normal_(first.bias)
        conv.weight.copy_(first.weight.view(5, 5, 5, 12).permute(3, 0, 1, 2))  # [in, out, k, k]
        conv.bias.copy_(first.bias)
    x = torch.randn(3, 12)
    torch.testing.assert_close(first(x), conv(x[:, :, None, None]), rtol=1e-5, atol=1e-5)


def test_straight_through_samples_are_one_hot_and_carry_the_probability_gradient():
    logits = torch.randn(6, 4, 5, requires_grad=True)
    dist = OneHotDist(logits)
    s = dist.sample(torch.Generator().manual_seed(1))
    hard = torch.nn.functional.one_hot(s.detach().argmax(-1), 5).float()
    torch.testing.assert_close(s.detach(), hard, atol=1e-6, rtol=0)  # one-hot up to rounding
    w = torch.randn(6, 4, 5)
    (s * w).sum().backward()
    expected = torch.autograd.grad((torch.softmax(logits, -1) * w).sum(), logits)[0]
    torch.testing.assert_close(logits.grad, expected)


def test_kl_balancing_matches_its_formula_on_a_hand_case():
    post = torch.log(torch.tensor([[[0.7, 0.3]]])).requires_grad_(True)
    prior = torch.log(torch.tensor([[[0.4, 0.6]]])).requires_grad_(True)
    kl = 0.7 * math.log(0.7 / 0.4) + 0.3 * math.log(0.3 / 0.6)
    loss, value = kl_balanced(post, prior, balance=0.8, free=0.0)
    assert value.item() == pytest.approx(kl, rel=1e-5) and loss.item() == pytest.approx(kl, rel=1e-5)
    loss.backward()  # the prior gets 0.8 of the gradient it would get from the plain KL, the posterior 0.2
    p2, q2 = post.detach().clone().requires_grad_(True), prior.detach().clone().requires_grad_(True)
    kl_balanced(p2, q2, balance=0.5, free=0.0)[0].backward()  # 0.5 / 0.5
    torch.testing.assert_close(prior.grad, q2.grad * 0.8 / 0.5)
    torch.testing.assert_close(post.grad, p2.grad * 0.2 / 0.5)
    loss, _ = kl_balanced(post, prior, 0.8, free=1.0)  # below the free nats: constant, no gradient
    grads = torch.autograd.grad(loss, [post, prior])
    assert loss.item() == pytest.approx(1.0) and all(torch.equal(g, torch.zeros_like(g)) for g in grads)


def test_lambda_return_against_a_hand_computation():
    r = torch.tensor([1.0, 2.0, 3.0])
    v = torch.tensor([0.5, 1.0, 1.5])
    d = torch.tensor([0.9, 0.9, 0.0])
    boot, lam = torch.tensor(4.0), 0.5
    r2 = 3.0 + 0.0 * (0.5 * 4.0 + 0.5 * 4.0)
    r1 = 2.0 + 0.9 * (0.5 * 1.5 + 0.5 * r2)
    r0 = 1.0 + 0.9 * (0.5 * 1.0 + 0.5 * r1)
    torch.testing.assert_close(lambda_return(r, v, d, boot, lam), torch.tensor([r0, r1, r2]))
    assert lambda_return(r, v, torch.ones(3), boot, 1.0)[0].item() == pytest.approx(1 + 2 + 3 + 4)  # λ=1: MC


def test_truncated_normal_stays_in_bounds_and_its_density_and_entropy_are_right():
    dist = TruncatedNormal(torch.tensor([[0.8]]), torch.tensor([[0.5]]))
    g = torch.Generator().manual_seed(0)
    many = TruncatedNormal(torch.full((20000, 1), 0.8), torch.full((20000, 1), 0.5)).sample(g)
    assert many.min() > -1 and many.max() < 1
    grid = torch.linspace(-1, 1, 4001)[:, None]
    density = dist.log_prob(grid).exp()
    assert torch.trapezoid(density, grid[:, 0]).item() == pytest.approx(1.0, abs=1e-3)
    mc_entropy = -dist.log_prob(many).mean()
    assert dist.entropy().item() == pytest.approx(mc_entropy.item(), abs=0.02)


def test_world_model_loss_runs_on_images_and_state_vectors():
    wm = WorldModel((3, 64, 64), 2, SMALL)
    loss, post, metrics = wm.loss(_batch())
    assert post.deter.shape == (2, 5, 16) and post.stoch.shape == (2, 5, 4, 3)
    assert {"image_loss", "reward_loss", "kl", "discount_loss", "prior_entropy"} <= metrics.keys()
    loss.backward()
    assert all(p.grad is not None for p in wm.rssm.transition_predictor.parameters())
    vec = WorldModel((5,), 2, SMALL)
    loss, _, _ = vec.loss(_batch(obs=(5,)) | {"obs": torch.randn(2, 5, 5)})
    assert torch.isfinite(loss)


@pytest.mark.parametrize("discrete", [False, True])
def test_imagination_does_not_backpropagate_into_the_world_model(discrete):
    torch.manual_seed(0)
    act = 3
    wm = WorldModel((5,), act, SMALL)
    ac = ActorCritic(SMALL.feat_dim, act, discrete, BehaviourConfig(horizon=4, layers=2, units=16))
    data = _batch(obs=(5,), act=act) | {"obs": torch.randn(2, 5, 5)}
    _, post, _ = wm.loss(data)
    before = {k: v.clone() for k, v in wm.state_dict().items()}
    actor_before = [p.clone() for p in ac.actor.parameters()]
    metrics = ac.update(wm, post, data["is_terminal"], torch.Generator().manual_seed(0))
    assert all(p.grad is None for p in wm.parameters())
    assert all(torch.equal(v, wm.state_dict()[k]) for k, v in before.items())
    assert any(not torch.equal(a, b) for a, b in zip(actor_before, ac.actor.parameters(), strict=True))
    assert ac.grad.value == ("reinforce" if discrete else "dynamics")
    assert torch.isfinite(metrics["actor_loss"]) and torch.isfinite(metrics["critic_loss"])


def test_ema_reset_of_the_transition_predictor_touches_only_its_hidden_layer():
    wm = WorldModel((5,), 2, SMALL)
    before = {k: v.clone() for k, v in wm.state_dict().items()}
    spec = ResetSpec(layers="rssm.transition_predictor.hidden", alpha=0.8)
    report = reset_(wm, spec, torch.Generator().manual_seed(0))
    assert report.layers == ("rssm.transition_predictor.hidden.0",)
    changed = {k for k, v in wm.state_dict().items() if not torch.equal(v, before[k])}
    assert changed == {"rssm.transition_predictor.hidden.0.weight"}  # the bias' fresh value is 0: 0.2·b
    hidden = wm.rssm.transition_predictor.hidden[0]
    fresh = fresh_parameters(hidden, torch.Generator().manual_seed(0))
    torch.testing.assert_close(hidden.weight, 0.2 * before["rssm.transition_predictor.hidden.0.weight"]
                               + 0.8 * fresh["weight"])
    noop = {k: v.clone() for k, v in wm.state_dict().items()}
    reset_(wm, ResetSpec(layers="rssm.transition_predictor.hidden", alpha=0.0), torch.Generator())
    assert all(torch.equal(v, wm.state_dict()[k]) for k, v in noop.items())


def test_channels_last_convolutions_compute_the_same_images():
    wm = WorldModel((3, 64, 64), 2, SMALL)
    data = _batch()
    ref, _, _ = wm.loss(data, torch.Generator().manual_seed(0))
    from primacy.dreamer.networks import use_channels_last

    use_channels_last(wm)
    assert wm.encoder.convs[0].weight.is_contiguous(memory_format=torch.channels_last)
    out, _, _ = wm.loss(data, torch.Generator().manual_seed(0))
    torch.testing.assert_close(out, ref, rtol=1e-4, atol=1e-3)
