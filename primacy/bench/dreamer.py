"""``primacy bench --only dreamer``: DreamerV2 world-model and actor-critic updates/s at the DMC and
Atari presets' sizes (and DMC with ``overlay=official_dmc``), and env agent steps/s with rendering
(DMC walker-walk from pixels, fast and default render settings; Atari Pong)."""

from __future__ import annotations

import tempfile

import torch

from primacy.bench.common import rate
from primacy.config import build_config
from primacy.run.rundir import RunDir

__all__ = ["bench_dreamer", "bench_pixel_env", "print_dreamer"]


def bench_dreamer(env: str, device: torch.device, seconds: float, precision: str = "fp32",
                  overlays: tuple[str, ...] = ()) -> dict[str, float]:
    """World-model and actor-critic updates/s of a DreamerV2 preset on a replay of random steps."""
    from primacy.dreamer.loop import Dreamer
    from primacy.dreamer.world_model import preprocess

    with tempfile.TemporaryDirectory() as tmp:
        cfg = build_config("dreamer", [f"env={env}", f"device={device.type}", f"model.precision={precision}",
                                       f"behaviour.precision={precision}", *overlays, f"run.dir={tmp}",
                                       "run.progress=false", "run.tensorboard=false", "run.checkpoint_every=0"])
        run = Dreamer([cfg], [RunDir(tmp)])
        run.shell.start()
        while len(run.replay) < 2 * cfg.batch_length:
            run.env_step()  # uniform random actions (the prefill)

        def batch() -> dict[str, torch.Tensor]:
            raw = run.replay.sample(cfg.batch_size, cfg.batch_length, run.gen)
            return preprocess(raw, device, cfg.behaviour.discount, cfg.reward_transform.value)

        def model_update() -> int:
            data = batch()
            loss, _, _ = run.wm.loss(data, run.gen)
            run.wm_optim.zero_grad(set_to_none=True)
            loss.backward()
            run.wm_optim.step()
            return 1

        data = batch()
        with torch.no_grad():
            _, post, _ = run.wm.loss(data, run.gen)

        def behaviour_update() -> int:
            run.ac.update(run.wm, post, data["is_terminal"], run.gen)
            return 1

        def full_update() -> int:
            run.update()
            return 1

        out = {"model": rate(model_update, seconds, device), "behaviour": rate(behaviour_update, seconds, device),
               "full": rate(full_update, seconds, device),
               "params": float(sum(p.numel() for p in run.wm.parameters()))}
        run.shell.close()
        return out


def bench_pixel_env(env: str, seconds: float, fast_render: bool = True) -> float:
    """Agent steps/s of a DreamerV2 env with uniform random actions, rendering included."""
    from primacy.dreamer.loop import make_env

    cfg = build_config("dreamer", [f"env={env}", f"dmc.fast_render={str(fast_render).lower()}"])
    e = make_env(cfg, 0)
    rng = torch.Generator().manual_seed(0)
    e.reset()

    def step() -> int:
        for _ in range(10):
            if e.discrete:
                a = torch.nn.functional.one_hot(torch.randint(e.act_dim, (1,), generator=rng), e.act_dim)[0]
            else:
                a = torch.rand(e.act_dim, generator=rng) * 2 - 1
            if e.step(a.numpy())[3]:
                e.reset()
        return 10

    return rate(step, seconds, torch.device("cpu"))


def print_dreamer(dev: torch.device, seconds: float, precisions: tuple[str, ...]) -> None:
    """The DreamerV2 lines: update rates of each preset and precision, then env agent steps/s."""
    for env, overlays, what in (("dmc/walker-walk", (), "DMC preset: deter 600, batch 50x50, depth 48"),
                                ("dmc/walker-walk", ("overlay=official_dmc",), "DMC official: deter 200, 16x50"),
                                ("atari/pong", (), "Atari preset: deter 600, batch 50x50, grayscale")):
        for prec in precisions:
            r = bench_dreamer(env, dev, seconds, prec, overlays)
            print(f"dreamer [{prec}] {r['model']:8.3f} model updates/s, {r['behaviour']:8.3f} behaviour updates/s, "
                  f"{r['full']:8.3f} full updates/s ({what}; {r['params'] / 1e6:.1f}M model parameters)")
    for env, fast in (("dmc/walker-walk", True), ("dmc/walker-walk", False), ("atari/pong", True)):
        steps = bench_pixel_env(env, seconds, fast)
        how = "" if env.startswith("atari") else (" fast render" if fast else " default render")
        print(f"env     {steps:10.0f} agent steps/s ({env}, 64x64{how}, random actions)")
