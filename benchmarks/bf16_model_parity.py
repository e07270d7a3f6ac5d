"""bf16 against fp32 for a preset's dynamics model on a run's real data (issue 12's bf16 check).

Loads D_env from the checkpoints of the given runs. On each, it trains the preset's ensemble
(Hopper: 7 × 4×400, the paper's) from scratch once per seed and precision. A seed draws the
same initial weights, holdout split, bootstrap and minibatch order in both precisions, so the
two trainings of a seed differ only in the matmuls' precision. A third training, fp32 from
other initial weights (same split, bootstrap and order), measures how far two fp32 trainings
fall apart anyway: the noise the bf16 difference is judged against. It prints each training's
holdout MSE of the elites, its train NLL, epochs and seconds, and the paired ratios of the
holdout MSE to fp32's: bf16's and the other fp32's.

    python benchmarks/bf16_model_parity.py RUN_DIR [RUN_DIR ...] [--seeds 2] [--threads 2]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import torch
import yaml

from primacy.config import build_config
from primacy.data.replay import ReplayBuffer
from primacy.mbpo.dynamics import ProbabilisticEnsemble
from primacy.mbpo.trainer import make_optimizer, train_ensemble
from primacy.run.checkpoint import load_safe


def env_data(run_dir: Path) -> tuple[str, dict[str, torch.Tensor]]:
    """The env id and D_env of a run, from its config and latest checkpoint."""
    env = yaml.safe_load((run_dir / "config.yaml").read_text())["env"]
    state = load_safe(run_dir / "checkpoints" / "latest.pt")["parts"]["env_buffer"]
    first = state["pieces"][0]
    buf = ReplayBuffer(first["obs"].shape[1], first["act"].shape[1], int(state["capacity"]))
    buf.load_state_dict(state)
    return env, buf.all()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.set_flush_denormal(True)
    ratios: dict[str, list[float]] = {"bf16": [], "fp32, other init": []}
    for run_dir in args.runs:
        env, data = env_data(run_dir)
        base = build_config("mbpo", [f"env={env}"]).model
        print(f"{run_dir.name}: {env}, {data['obs'].shape[0]} transitions, model {base.members} x {base.hidden}")
        for seed in range(args.seeds):
            mse = {}
            for name, precision, init in (("fp32", "fp32", seed), ("bf16", "bf16", seed),
                                          ("fp32, other init", "fp32", seed + 10_000)):
                cfg = build_config("mbpo", [f"env={env}", f"model.precision={precision}"]).model
                torch.manual_seed(init)
                model = ProbabilisticEnsemble(data["obs"].shape[1], data["act"].shape[1], cfg)
                t0 = time.perf_counter()
                stats = train_ensemble(model, make_optimizer(model, cfg), [data], cfg,
                                       [torch.Generator().manual_seed(seed)])[0]
                mse[name] = stats["holdout_mse"]
                print(f"  seed {seed} {name}: holdout MSE (elites) {stats['holdout_mse']:.5f}, "
                      f"train NLL {stats['train_nll']:.3f}, {stats['epochs']:.0f} epochs, "
                      f"{time.perf_counter() - t0:.0f} s", flush=True)
            for name in ratios:
                ratios[name].append(mse[name] / mse["fp32"])
    for name, rs in ratios.items():
        print(f"holdout MSE {name} / fp32, paired by run and seed: {', '.join(f'{r:.3f}' for r in rs)}; "
              f"median {statistics.median(rs):.3f}")


if __name__ == "__main__":
    main()
