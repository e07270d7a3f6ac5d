"""``termination=learned`` against the exact termination functions, on real transitions it never saw.

The head is trained as the MBPO loop trains it (``mbpo/learned_termination.py``): on the growing
D_env of a recorded run (its ``replay.npz``, in the order it was collected), once every
``--every`` env steps from the end of the warm-up, each time on every transition so far. At each
step of ``--at`` it is scored on the next ``--window`` transitions of the stream (held out: never
trained on) and on ``--random`` transitions of uniform random actions from a fresh env, beside the
exact function (``termination=auto``) and "never terminates" on the same data.

Usage: ``python benchmarks/learned_termination.py --replay RUN_DIR --env Hopper-v5 [--at 5000 20000]``
(a few minutes on one CPU core; ``docs/results.md`` has the numbers and the runs that made the replays).
"""

from __future__ import annotations

import argparse
import json

import torch
import yaml

from primacy.data.replay_file import load_replay
from primacy.envs import obs_act_dims, termination_fn
from primacy.envs.user_termination import random_transitions
from primacy.mbpo.dynamics import DynamicsConfig
from primacy.mbpo.learned_termination import (
    TerminationConfig,
    TerminationHead,
    holdout_scores,
    make_term_optimizer,
    train_termination,
)


def _scores(pred: torch.Tensor, real: torch.Tensor) -> dict[str, float]:
    return {k: round(v, 4) for k, v in holdout_scores(pred, real).items()}


def args_of(term: TerminationConfig) -> str:
    """The settings that differ from the defaults, ``key=value`` (``"defaults"`` when none)."""
    diff = [f"{k}={v}" for k, v in vars(term).items() if v != getattr(TerminationConfig(), k)]
    return " ".join(diff) or "defaults"


def run(replay: str, env: str, at: list[int], every: int, warmup: int, window: int, random: int, seed: int,
        term: TerminationConfig) -> list[dict]:
    o, a = obs_act_dims(env)
    data, meta = load_replay(replay, env, (o, a))
    need = max(at) + window
    if meta["size"] < need:
        raise SystemExit(f"{replay}: {meta['size']} transitions, need {need}")
    exact = termination_fn(env)
    rnd = {k: torch.as_tensor(v) if k == "terminated" else torch.as_tensor(v).float()
           for k, v in random_transitions(env, seed + 1, random).items()}
    torch.manual_seed(seed)
    head = TerminationHead(o, a, term)
    optim, gen = make_term_optimizer(head), torch.Generator().manual_seed(seed)
    out = []
    for step in range(warmup, max(at) + 1, every):
        prefix = {k: v[:step] for k, v in data.items()}
        train_termination(head, optim, [prefix], DynamicsConfig(), [gen])
        if step not in at:
            continue
        new = {k: v[step: step + window] for k, v in data.items()}
        for name, batch, real in (("next window", new, new["done"] > 0.5), ("random actions", rnd, rnd["terminated"])):
            args = (batch["obs"], batch["act"], batch["next_obs"])
            row = {"env": env, "step": step, "data": name, "n": int(real.numel()), "term": args_of(term),
                   "learned": _scores(head.fn(0)(*args), real), "exact": _scores(exact(*args), real),
                   "never": _scores(torch.zeros_like(real), real)}
            out.append(row)
            print(json.dumps(row), flush=True)
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--replay", required=True, help="replay.npz or a run directory holding one")
    p.add_argument("--env", required=True)
    p.add_argument("--at", type=int, nargs="+", default=[5000, 20000], help="env steps to score at")
    p.add_argument("--every", type=int, default=250, help="env steps between trainings (model.train_every)")
    p.add_argument("--warmup", type=int, default=5000, help="the first training (warmup_steps)")
    p.add_argument("--window", type=int, default=1000, help="held-out transitions after each scored step")
    p.add_argument("--random", type=int, default=5000, help="random-action transitions to score on")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--set", nargs="*", default=[], help="term.* settings, e.g. prior_correction=1 updates=400")
    p.add_argument("--out", help="write the rows as JSON here")
    args = p.parse_args()
    torch.set_num_threads(1)
    term = TerminationConfig(**{k: yaml.safe_load(v) for k, v in (kv.split("=", 1) for kv in args.set)})
    rows = run(args.replay, args.env, args.at, args.every, args.warmup, args.window, args.random, args.seed, term)
    if args.out:
        with open(args.out, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
