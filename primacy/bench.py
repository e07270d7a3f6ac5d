"""``primacy bench``: throughput of the parts of MBPO and of the full loop.

Measures (Hopper sizes: obs 11, act 3, batch 256), each for about ``seconds``:
- ``sac``: SAC updates/s (3×256 actor, fused twin 3×256 critics);
- ``model``: ensemble training steps/s, 7×(4×400) ReLU (paper) and 7×(4×200) swish (official);
- beside both, the floor: the step's matrix multiplies alone at the same shapes and precision,
  and the ops it dispatches per step (``bench_floor.py``);
- ``rollout``: model rollout states/s (100,000 states, one elite each, 7×(4×400));
- ``loop``: the Hopper preset's real loop over its first two model intervals after warm-up
  (two model trainings, two rollout events, 20 SAC updates per step), each precision in a
  process of its own: env steps/s, the SAC update and the model iteration as they cost in
  the loop (first training apart), a rollout event per 100k states, peak RSS and where the
  time goes, as one table;
- ``eager``: the same SAC update and ensemble step written as plain PyTorch
  (``bench_eager.py``), so the speed-up over eager is read on the same machine;
- ``dreamer``: DreamerV2 world-model updates/s and actor-critic updates/s at the DMC and
  Atari presets' sizes (and DMC with ``overlay=official_dmc``), and env agent steps/s with
  rendering (DMC walker-walk from pixels, fast and default render settings; Atari Pong);
- ``seeds``: aggregate env steps/s of SAC alone with 1, 2 and 5 seeds in one process (the seed
  axis) against as many single-seed processes side by side (``bench_seeds.py``);
- ``memory``: peak RSS of the Hopper and Humanoid presets once their buffers are filled to
  capacity, and of Hopper at 10× model UTD with D_model taken through the last epochs of
  the k schedule (each k increase resizes a full buffer) and checkpointed.

fp32 and bf16 of one benchmark, and an eager baseline and the tuned step, are measured
alternately in rounds (``_rates``): one after the other, the first measurement of a process
ran up to 1.7x slower than the same step measured later.

Throughput is measured here, never asserted by tests (DESIGN.md). Numbers depend on the
machine and on what else runs on it: bench on an otherwise idle machine.
"""

from __future__ import annotations

import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from typing import Any

import torch

from primacy.agents.sac import SAC, SACConfig
from primacy.bench_floor import floor_replay, profile_step, rate, sync
from primacy.config import build_config
from primacy.mbpo.dynamics import DynamicsConfig, ProbabilisticEnsemble, _train_epoch, make_optimizer, minibatch_step
from primacy.nn.step_graph import StepGraph
from primacy.run.rundir import RunDir

__all__ = ["BENCHMARKS", "run_benchmarks"]

BENCHMARKS = ("sac", "model", "rollout", "loop", "eager", "memory", "dreamer", "seeds")

OBS, ACT, BATCH = 11, 3, 256


def _rates(fns: dict[str, Callable[[], int]], seconds: float, device: torch.device, rounds: int = 3
           ) -> dict[str, float]:
    """Items per second of each of ``fns``, measured alternately: each is warmed up, then in each of
    ``rounds`` rounds every one runs about ``seconds / rounds``; each gets its median round.

    Measured one after the other, the first of two equal steps ran 1.7x slower on this VM (a
    cold start, the VM's drifting speed); alternating keeps that out of every ratio printed.
    """
    for fn in fns.values():
        rate(fn, min(0.5, seconds / 4), device)
    per: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(rounds):
        for k, fn in fns.items():
            per[k].append(rate(fn, seconds / rounds, device))
    return {k: statistics.median(v) for k, v in per.items()}


def _sac_step(device: torch.device, precision: str, graphs: bool = False,
              hidden: tuple[int, ...] = (256, 256, 256)) -> Callable[[], int]:
    """Ten SAC updates (Hopper sizes) on a pool of four batches; with ``graphs`` (CUDA), the ten
    as one :meth:`SAC.updates` replay of a CUDA graph, as the loop runs them."""
    agent = SAC(OBS, ACT, SACConfig(hidden=list(hidden), precision=precision), target_entropy=-1.0, device=device,
                graphs=graphs)
    pool = [{"obs": torch.randn(BATCH, OBS, device=device), "act": torch.rand(BATCH, ACT, device=device) * 2 - 1,
             "rew": torch.randn(BATCH, device=device), "next_obs": torch.randn(BATCH, OBS, device=device),
             "done": torch.zeros(BATCH, device=device)} for _ in range(4)]
    stacked = {k: torch.stack([pool[i % 4][k] for i in range(10)]) for k in pool[0]}

    def ten() -> int:
        if graphs:
            agent.updates(stacked)
            return 10
        for i in range(10):
            agent.update(pool[i % 4])
        return 10

    return ten


def gemm_floor(ten: Callable[[], int], device: torch.device) -> tuple[Callable[[], int], dict[str, float]]:
    """The floor of ``ten`` (ten updates or steps; ``bench_floor.py``): a replay of its matrix
    multiplies alone that counts ten items, to be timed beside the step itself, and per item its
    GFLOP and the ops it dispatches (CPU: outermost aten ops; CUDA: kernels)."""
    ten()
    prof = profile_step(ten, device)
    return floor_replay(prof, device, items=10), {"ops": prof.ops / 10, "kernels": prof.kernels / 10,
                                                  "gflop": prof.flops / 10 / 1e9}


def _model_step(device: torch.device, width: int, act: str, precision: str, graphs: bool = False
                ) -> Callable[[], int]:
    """Ten minibatch steps of the real ensemble training epoch (7 members, batch 256 each); with
    ``graphs`` (CUDA), each replayed from a CUDA graph as a training with ``cuda_graphs=true`` runs it."""
    cfg = DynamicsConfig(hidden=[width] * 4, act=act, precision=precision)
    model = ProbabilisticEnsemble(OBS, ACT, cfg).to(device)
    opt = make_optimizer(model, cfg)
    graph = StepGraph(minibatch_step(model, opt, cfg), [model], [opt]) if graphs else None
    x = torch.randn(20_000, OBS + ACT, device=device)
    y = torch.randn(20_000, 1 + OBS, device=device)
    gen = torch.Generator(device=device).manual_seed(0)

    def ten() -> int:
        order = torch.randint(x.shape[0], (cfg.members, 10 * cfg.batch_size), generator=gen, device=device)
        return _train_epoch(model, opt, x, y, order, cfg, budget=10, graph=graph)[2]

    return ten


def _rollout_step(device: torch.device, width: int, act: str, precision: str = "fp32", states: int = 100_000
                  ) -> Callable[[], int]:
    """One model step of ``states`` start states through the elites (a rollout event at k = 1)."""
    model = ProbabilisticEnsemble(OBS, ACT, DynamicsConfig(hidden=[width] * 4, act=act, precision=precision))
    model.to(device)
    obs, act = torch.randn(states, OBS, device=device), torch.rand(states, ACT, device=device) * 2 - 1
    gen = torch.Generator(device=device).manual_seed(0)

    def one() -> int:
        model.step(obs, act, generator=gen)
        return states

    return one


def _mbpo(cfg_settings: list[str], tmp: str):
    from primacy.mbpo.loop import MBPO

    cfg = build_config("mbpo", [*cfg_settings, f"run.dir={tmp}", "run.progress=false", "run.tensorboard=false",
                                "run.checkpoint_every=0"])
    run = MBPO(cfg, RunDir(tmp))
    run.shell.start()
    return cfg, run


def bench_loop(device: torch.device, env: str = "Hopper-v5", precision: str = "fp32", intervals: int = 2,
               settings: tuple[str, ...] = ()) -> dict[str, float]:
    """The real loop (``mbpo.loop.train``) over ``intervals`` model intervals right after warm-up, by phase.

    The window starts at the first model training (from scratch, on the warm-up transitions)
    and covers ``intervals`` model trainings and rollout events and ``interval × utd`` SAC
    updates each: the loop's cycle in the paper's preset. Each step of the run is wrapped in a
    timer; the loop itself is the one training runs. Besides env steps/s and the share of each
    phase, it gives the SAC update and the model iteration as they cost inside the loop (the
    first training, on the warm-up data, apart from the later ones), one rollout event per
    100,000 start states, and the process's peak RSS. ``settings`` go on top of the preset (tests).
    """
    from primacy.mbpo.loop import train

    with tempfile.TemporaryDirectory() as tmp:
        base = build_config("mbpo", [f"env={env}", *settings], check=False)
        steps = intervals * base.model.interval
        cfg, run = _mbpo([f"env={env}", *settings, f"device={device.type}", f"agent.precision={precision}",
                          f"model.precision={precision}", f"total_steps={base.warmup_steps - 1 + steps}",
                          f"eval.every={10 * base.total_steps}"], tmp)
        calls: dict[str, list[tuple[float, float]]] = {k: [] for k in ("env", "model", "rollout", "agent")}
        start, end = [0.0], [0.0]

        def timed(name: str, fn: Callable, count: Callable[[tuple, Any], float]) -> Callable:
            """``fn`` recording, from the warm-up's end, its seconds and what it did (``count``) per call."""
            def wrapped(*a, **kw):
                t0 = time.perf_counter()
                out = fn(*a, **kw)
                sync(device)
                if run.shell.step >= cfg.warmup_steps:
                    end[0] = time.perf_counter()
                    calls[name].append((end[0] - t0, count(a, out)))
                    start[0] = start[0] or t0
                return out
            return wrapped

        def once(a: tuple, out: Any) -> float:
            return 1.0

        run.learner.env_step = timed("env", run.learner.env_step, once)
        run.train_model = timed("model", run.train_model, lambda a, out: out["model_updates"])  # iterations
        run.rollout = timed("rollout", run.rollout, once)
        run.update_agent = timed("agent", run.update_agent, lambda a, out: a[0])  # SAC updates
        train(run)
        total = end[0] - start[0]
        run.shell.close()
    spent = {k: sum(sec for sec, _ in c) for k, c in calls.items()}
    done = {k: sum(n for _, n in c) for k, c in calls.items()}
    first, later = calls["model"][0], calls["model"][1:] or calls["model"]
    out = {"steps_per_s": steps / total, "steps": steps, "seconds": total,
           "sac_ms": 1e3 * spent["agent"] / done["agent"],
           "model_first_ms": 1e3 * first[0] / first[1],
           "model_later_ms": 1e3 * sum(sec for sec, _ in later) / sum(n for _, n in later),
           "first_training_s": first[0], "model_iterations": done["model"], "trainings": len(calls["model"]),
           "sac_updates": done["agent"], "rollout_events": len(calls["rollout"]),
           "rollout_s_per_100k": spent["rollout"] / len(calls["rollout"]) * 1e5 / cfg.rollout.batch,
           "peak_rss_mb": peak_rss_mb()}
    out.update({f"share_{k}": v / total for k, v in spent.items()})
    return out


def bench_loop_process(device: torch.device, precision: str, threads: int, graphs: bool = False,
                       settings: tuple[str, ...] = ()) -> dict[str, float]:
    """:func:`bench_loop` in a process of its own, so its peak RSS is the loop's alone; ``graphs``:
    with ``cuda_graphs=true``; ``settings``: MBPO ``key=value`` settings on top of the Hopper preset."""
    settings = (*settings, "cuda_graphs=true") if graphs else tuple(settings)
    code = (f"import json, torch; from primacy.bench import bench_loop; torch.set_num_threads({threads}); "
            f"torch.set_flush_denormal(True); print(json.dumps(bench_loop(torch.device({str(device)!r}), "
            f"precision={precision!r}, settings={settings!r})))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    if out.returncode:
        raise RuntimeError(f"the loop benchmark ({precision}) failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.splitlines()[-1])


LOOP_ROWS = (("steps_per_s", "full loop, env steps/s after warm-up", "{:.2f}"),
             ("sac_ms", "SAC update in the loop (ms)", "{:.2f}"),
             ("model_first_ms", "model iteration, first training (ms)", "{:.2f}"),
             ("model_later_ms", "model iteration, later trainings (ms)", "{:.2f}"),
             ("first_training_s", "first model training (s)", "{:.1f}"),
             ("rollout_s_per_100k", "rollout of 100k states, k = 1 (s)", "{:.3f}"),
             ("peak_rss_mb", "peak RSS (MB)", "{:.0f}"),
             ("share_env", "share: env steps", "{:.1%}"),
             ("share_model", "share: model training", "{:.1%}"),
             ("share_rollout", "share: rollouts", "{:.1%}"),
             ("share_agent", "share: SAC updates", "{:.1%}"))


def loop_table(results: dict[str, dict[str, float]]) -> str:
    """The loop's quantities (rows) for each precision (columns)."""
    precs = list(results)
    lines = [f"{'loop (Hopper preset, 2 model intervals after warm-up)':48s}" + "".join(f"{p:>12s}" for p in precs)]
    for key, what, fmt in LOOP_ROWS:
        lines.append(f"  {what:46s}" + "".join(f"{fmt.format(results[p][key]):>12s}" for p in precs))
    return "\n".join(lines)


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _fill(buf, rows: int) -> None:
    """Add ``rows`` transitions to ``buf`` in blocks (the way rollouts fill it), touching every page."""
    block = min(rows, 100_000)
    batch = {k: torch.ones((block, w) if w else (block,)) for k, w in buf.widths.items()}
    for start in range(0, rows, block):
        buf.add_batch({k: v[: min(block, rows - start)] for k, v in batch.items()})


class _Discard:
    """A file that drops what is written (a checkpoint's serialisation without the disk)."""

    def write(self, data) -> int:
        return len(memoryview(data))

    def flush(self) -> None:
        pass


def bench_memory(env: str) -> float:
    """Peak RSS (MB) of a preset's run with its buffers filled to physical capacity."""
    with tempfile.TemporaryDirectory() as tmp:
        _, run = _mbpo([f"env={env}", "device=cpu"], tmp)
        for buf in (run.model_buffer, run.learner.env_buffer):
            _fill(buf, buf.max_capacity)
        run.shell.close()
        return peak_rss_mb()


def bench_memory_schedule(env: str = "Hopper-v5", utd_mult: float = 10.0, lengths: tuple[int, ...] = (13, 14, 15)
                          ) -> dict[str, float]:
    """Peak RSS (MB) of D_model driven through the last epochs of the k schedule at ``utd_mult``× model UTD.

    The run's own buffer and resize rule: each epoch sets D_model's capacity for its k and
    fills it with that epoch's rollout events (k steps of the event's start states each;
    constant transitions instead of model predictions, no branch terminates), so every k
    increase moves a full buffer. Then D_model is serialised as a checkpoint (to nowhere).
    """
    from primacy.mbpo.rollout import events_per_epoch, model_buffer_capacity, rollout_batch

    with tempfile.TemporaryDirectory() as tmp:
        cfg, run = _mbpo([f"env={env}", "device=cpu", f"model.utd_mult={utd_mult}"], tmp)
        buf, every = run.model_buffer, run.cadence.rollout.every
        base = peak_rss_mb()
        start = time.perf_counter()
        for k in lengths:
            buf.set_capacity(model_buffer_capacity(k, cfg.rollout, every))
            _fill(buf, events_per_epoch(cfg.rollout, every) * k * rollout_batch(cfg.rollout, every))
        filled = peak_rss_mb()
        torch.save(buf.state_dict(), _Discard())
        seconds = time.perf_counter() - start
        out = {"d_model_mb": buf.capacity * 4 * sum(max(w, 1) for w in buf.widths.values()) / 2**20,
               "rows": float(buf.capacity), "before_mb": base, "filled_mb": filled, "peak_mb": peak_rss_mb(),
               "seconds": seconds}
        run.shell.close()
        return out


def bench_dreamer(env: str, device: torch.device, seconds: float, precision: str = "fp32",
                  overlays: tuple[str, ...] = ()) -> dict[str, float]:
    """World-model and actor-critic updates/s of a DreamerV2 preset on a replay of random steps."""
    from primacy.dreamer.loop import Dreamer
    from primacy.dreamer.world_model import preprocess

    with tempfile.TemporaryDirectory() as tmp:
        cfg = build_config("dreamer", [f"env={env}", f"device={device.type}", f"model.precision={precision}",
                                       f"behaviour.precision={precision}", *overlays, f"run.dir={tmp}",
                                       "run.progress=false", "run.tensorboard=false", "run.checkpoint_every=0"])
        run = Dreamer(cfg, RunDir(tmp))
        run.shell.start()
        while len(run.replay) < 2 * cfg.batch_length:
            run.env_step()  # uniform random actions (the prefill)

        def batch():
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


def _ten(fn: Callable[[], None]) -> Callable[[], int]:
    """``fn`` called ten times per call, returning 10 (the items :func:`rate` counts)."""

    def ten() -> int:
        for _ in range(10):
            fn()
        return 10

    return ten


def _eager_baselines(dev: torch.device, seconds: float) -> None:
    """Plain-PyTorch SAC and ensemble steps against the tuned fp32 code, measured alternately."""
    from primacy.bench_eager import eager_model_step, eager_sac_update

    def plain(step: Callable[[], None]) -> Callable[[], int]:
        ten = _ten(step)

        def run() -> int:  # plain PyTorch: without the flush of denormals the tuned code sets
            torch.set_flush_denormal(False)
            try:
                return ten()
            finally:
                torch.set_flush_denormal(True)

        return run

    r = _rates({"eager": plain(eager_sac_update(OBS, ACT, BATCH, dev)), "tuned": _sac_step(dev, "fp32")}, seconds, dev)
    print(f"sac     [eager] {r['eager']:9.1f} updates/s   (plain PyTorch; tuned fp32 alongside: {r['tuned']:.1f}, "
          f"x{r['tuned'] / r['eager']:.2f})")
    for width, act in ((400, "relu"), (200, "swish")):
        r = _rates({"eager": plain(eager_model_step(OBS, ACT, width, act, 7, BATCH, dev)),
                    "tuned": _model_step(dev, width, act, "fp32")}, seconds, dev)
        print(f"model   [eager] {r['eager']:9.1f} steps/s     (plain bmm ensemble 7 x 4x{width} {act}; tuned fp32 "
              f"alongside: {r['tuned']:.1f}, x{r['tuned'] / r['eager']:.2f})")


def _print_dreamer(dev: torch.device, seconds: float, precisions: tuple[str, ...]) -> None:
    for env, overlays, what in (("dmc/walker-walk", (), "DMC preset: deter 600, batch 50x50, depth 48"),
                                ("dmc/walker-walk", ("overlay=official_dmc",), "DMC official: deter 200, 16x50"),
                                ("atari/pong", (), "Atari preset: deter 600, batch 50x50, grayscale")):
        for prec in precisions:
            r = bench_dreamer(env, dev, seconds, prec, overlays)
            print(f"dreamer [{prec}] {r['model']:8.3f} model updates/s, {r['behaviour']:8.3f} behaviour updates/s, "
                  f"{r['full']:8.3f} full updates/s ({what}; {r['params'] / 1e6:.1f}M model parameters)")
    for env, fast in (("dmc/walker-walk", True), ("dmc/walker-walk", False), ("atari/pong", True)):
        rate = bench_pixel_env(env, seconds, fast)
        how = "" if env.startswith("atari") else (" fast render" if fast else " default render")
        print(f"env     {rate:10.0f} agent steps/s ({env}, 64x64{how}, random actions)")


def _floor_text(rate: float, floor: dict[str, float]) -> str:
    """``| 7.3 ms, GEMM floor 4.1 ms (1.8x), 129 ops`` for a rate in items/s."""
    ms = 1e3 / rate
    kernels = f", {floor['kernels']:.0f} kernels" if floor["kernels"] else ""
    return (f"\n        {'':7s}{ms:10.2f} ms each; its matrix multiplies alone {floor['floor_ms']:.2f} ms "
            f"({ms / floor['floor_ms']:.2f}x the floor, {floor['gflop']:.2f} GFLOP); {floor['ops']:.0f} ops{kernels}")


def _print_steps(benches: list[tuple[str, Callable[..., Callable[[], int]], str]], dev: torch.device,
                 seconds: float, precisions: tuple[str, ...]) -> None:
    """One line per bench and precision (with its GEMM floor); on CUDA also its CUDA-graph rate."""
    for kind, make, what in benches:  # the precisions measured alternately, so their ratio is fair
        steps = {p: make(p) for p in precisions}
        graphed = {p: make(p, graphs=True) for p in precisions} if dev.type == "cuda" and kind != "rollout" else {}
        floors = {p: gemm_floor(steps[p], dev) for p in precisions} if kind != "rollout" else {}
        rates = _rates({**steps, **{f"{p}+graph": fn for p, fn in graphed.items()},
                        **{f"{p} floor": replay for p, (replay, _) in floors.items()}}, seconds, dev)
        for p in precisions:
            line = f"{kind:8s}{f'[{p}]':7s}{rates[p]:10.{0 if kind == 'rollout' else 1}f} {what}"
            if p in floors:  # the floor timed in the same rounds as the step, so the VM's drift leaves the ratio
                line += _floor_text(rates[p], {"floor_ms": 1e3 / rates[f"{p} floor"], **floors[p][1]})
            print(line)
            if p in graphed:
                g = rates[f"{p}+graph"]
                print(f"{kind:8s}{f'[{p}]':7s}{g:10.1f} {what.split('(')[0]}from a CUDA graph (cuda_graphs=true): "
                      f"{1e3 / g:.2f} ms each, {g / rates[p]:.2f}x the line above")


def run_benchmarks(only: list[str] | None, threads: int = 0, device: str = "cpu", seconds: float = 5.0,
                   precisions: tuple[str, ...] = ("fp32", "bf16"), loop_settings: tuple[str, ...] = ()) -> None:
    """Print the benchmarks named in ``only`` (default: all but memory), in each precision;
    ``loop_settings``: MBPO settings the loop benchmark runs with on top of the Hopper preset."""
    if threads > 0:
        torch.set_num_threads(threads)
    torch.set_flush_denormal(True)
    dev = torch.device(device)
    names = only or ["sac", "model", "rollout", "loop"]
    print(f"torch {torch.__version__} | device {dev} | threads {torch.get_num_threads()}")
    benches: list[tuple[str, Callable[..., Callable[[], int]], str]] = []
    if "sac" in names:
        benches.append(("sac", lambda p, graphs=False: _sac_step(dev, p, graphs),
                        "updates/s   (3x256 actor, fused twin 3x256 critics, batch 256)"))
        benches.append(("sac", lambda p, graphs=False: _sac_step(dev, p, graphs, (256, 256)),
                        "updates/s   (2x256 actor and twin critics, batch 256: the paper code's SAC)"))
    for width, act in ((400, "relu"), (200, "swish")):
        if "model" in names:
            benches.append(("model", lambda p, graphs=False, w=width, a=act: _model_step(dev, w, a, p, graphs),
                            f"steps/s     (7 x 4x{width} {act}, batch 256 per member)"))
        if "rollout" in names:
            benches.append(("rollout", lambda p, w=width, a=act: _rollout_step(dev, w, a, p),
                            f"states/s    (100k states, 5 elites of 7 x 4x{width} {act})"))
    _print_steps(benches, dev, seconds, precisions)
    if "eager" in names:
        _eager_baselines(dev, seconds)
    if "loop" in names:
        runs = {p: (p, False) for p in precisions}
        if dev.type == "cuda":
            runs.update({f"{p}+graph": (p, True) for p in precisions})
        if loop_settings:
            print(f"loop settings (on top of the Hopper preset): {' '.join(loop_settings)}")
        print(loop_table({k: bench_loop_process(dev, p, torch.get_num_threads(), g, loop_settings)
                          for k, (p, g) in runs.items()}))
    if "dreamer" in names:
        _print_dreamer(dev, seconds, precisions)
    if "seeds" in names:
        from primacy.bench_seeds import bench_seeds, seeds_table

        print(seeds_table(bench_seeds(torch.get_num_threads(), str(dev), seconds), torch.get_num_threads()))
    if "memory" in names:
        for env in ("Hopper-v5", "Humanoid-v5"):  # one process each, so each peak is its own
            code = f"from primacy.bench import bench_memory; print(bench_memory({env!r}))"
            mb = float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                      check=True).stdout.split()[-1])
            print(f"memory   {mb:10.0f} MB peak RSS ({env} preset, buffers filled)")
        code = "import json, primacy.bench as b; print(json.dumps(b.bench_memory_schedule()))"
        r = json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                      check=True).stdout.splitlines()[-1])
        print(f"memory   {r['peak_mb']:10.0f} MB peak RSS (Hopper-v5 at 10x model UTD, D_model through k = 13, 14, 15 "
              f"and checkpointed: {r['d_model_mb']:.0f} MB of {r['rows']:,.0f} transitions at k = 15; "
              f"{r['before_mb']:.0f} MB before, {r['filled_mb']:.0f} MB filled; {r['seconds']:.0f} s)")
