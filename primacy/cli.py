"""The ``primacy`` command: train (mbpo, sac), resume, sweep, report, config, bench.

Bad input (unknown key, wrong type, unknown env, impossible value) prints one line on
stderr and exits with status 2 before anything is written.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
from pathlib import Path

from primacy.config import build_config, describe, to_yaml
from primacy.drivers import program, programs
from primacy.errors import ConfigError, DivergenceError, RunError

__all__ = ["main"]


def _fail(msg: str, code: int = 2) -> None:
    print(f"primacy: error: {msg}", file=sys.stderr)
    raise SystemExit(code)


def _summary(run_dir: Path) -> None:
    from primacy.run.plot import plot_learning_curve
    from primacy.run.rundir import RunDir

    png = plot_learning_curve(run_dir, program(RunDir(run_dir).read_meta()["algo"]).score)
    print(f"metrics:     {run_dir / RunDir.METRICS}")
    print(f"tensorboard: tensorboard --logdir {run_dir / RunDir.TENSORBOARD}")
    print(f"curve:       {png}")
    print(f"resume:      primacy resume {run_dir}")


def _run(start) -> None:
    """Run ``start()`` (a train or resume) and turn its errors into one line and an exit status."""
    from primacy.run.launch import Interrupted
    from primacy.run.rundir import RunDir

    try:
        run_dir = start()
    except ConfigError as exc:
        _fail(str(exc))
    except DivergenceError as exc:
        _fail(f"{exc}; the run stopped: its last good checkpoint is kept, no done.json was written", code=3)
    except RunError as exc:
        _fail(str(exc), code=1)
    except Interrupted as exc:
        print(f"\ninterrupted at env step {exc.step}; continue from the last checkpoint with "
              f"`primacy resume {exc.path}`", file=sys.stderr)
        raise SystemExit(130) from None
    for d in run_dir if isinstance(run_dir, list) else [run_dir]:  # a seed axis: every seed's directory
        if (Path(d) / RunDir.DONE).exists():
            _summary(Path(d))


def cmd_train(args: argparse.Namespace) -> None:
    from primacy import api

    _run(lambda: api.train(args.algo, args.settings))


def cmd_resume(args: argparse.Namespace) -> None:
    from primacy import api

    _run(lambda: api.resume(args.run_dir, args.settings))


def cmd_config(args: argparse.Namespace) -> None:
    try:
        cfg = build_config(program(args.algo), args.settings)  # checked as a run's would be (env and input files too)
    except ConfigError as exc:
        _fail(str(exc))
    if args.yaml:
        print(to_yaml(cfg), end="")
        return
    rows = describe(cfg)
    width = max(len(k) + len(repr(v)) for k, v, _ in rows) + 3
    for key, value, help in rows:
        text = f"{key}={json.dumps(value)}"
        print(f"{text:<{width}} # {help}")


def _print_plan(spec, sweep_dir: Path, seed_axis: bool) -> None:
    """``sweep --dry-run``: each run's state and the command of each process (a seed group shares one)."""
    from primacy.drivers.sweep.runner import job_command, plan, seed_jobs, state_of

    print(f"sweep {spec.name}: {len(spec.runs)} runs under {sweep_dir}" + (f" - {spec.description}"
                                                                         if spec.description else ""))
    planned = plan(spec, sweep_dir)
    for job in seed_jobs(sweep_dir, [(r, s) for r, s in planned if s != "done"], group_new=seed_axis, lookup=program):
        for run in job:
            print(f"  [{state_of(sweep_dir, run):6s}] {run.name}")
        print(f"           primacy {' '.join(job_command(sweep_dir, job, 1))}")
    for run, state in planned:
        if state == "done":
            print(f"  [done  ] {run.name}")


def _echo(line: str) -> None:
    """One line of a sweep's progress, written whole: the pool's threads print at the same time."""
    sys.stdout.write(line + "\n")
    sys.stdout.flush()


def cmd_sweep(args: argparse.Namespace) -> None:
    from primacy.drivers.sweep.runner import run_sweep, validate_runs
    from primacy.drivers.sweep.spec import expand, list_presets
    from primacy.drivers.sweep.sweepdir import SweepDir
    from primacy.run.lock import DirectoryBusy
    from primacy.run.rundir import check_writable_dir

    if args.list:
        for name in list_presets():
            print(name)
        return
    if not args.preset:
        _fail("sweep needs a PRESET (see `primacy sweep --list`)")
    sweep_dir = Path(args.dir or Path("sweeps") / Path(args.preset).stem).resolve()
    try:
        check_writable_dir(sweep_dir, "--dir")
        spec = expand(args.preset, args.settings, sweep_dir)
        validate_runs(spec, program)
    except ConfigError as exc:
        _fail(str(exc))
    if args.jobs < 0 or args.threads < 0:
        _fail("--jobs and --threads must be >= 1 (or 0 for the default)")
    if args.backend not in ("local", "ray"):
        _fail(f"unknown backend {args.backend!r}; choose local or ray")
    if args.dry_run:
        _print_plan(spec, sweep_dir, args.seed_axis)
        return
    try:
        status = run_sweep(spec, sweep_dir, args.settings, backend=args.backend, jobs=args.jobs, lookup=program,
                           address=args.address, threads=args.threads, echo=_echo,
                           reuse=not args.no_reuse, seed_axis=args.seed_axis)
    except (ConfigError, DirectoryBusy) as exc:
        _fail(str(exc))
    except RunError as exc:
        _fail(str(exc), code=1)
    except KeyboardInterrupt:
        print(f"\nsweep interrupted; run the same command again to continue (finished runs are skipped, "
              f"interrupted ones resume from their checkpoints): status in {SweepDir(sweep_dir).status}",
              file=sys.stderr)
        raise SystemExit(130) from None
    failed = {k: v for k, v in status.items() if v["state"] == "failed"}
    print(f"sweep {spec.name}: {len(status) - len(failed)} done, {len(failed)} failed; "
          f"status in {SweepDir(sweep_dir).status}; report with `primacy report {sweep_dir}`")
    for name, st in failed.items():
        print(f"  failed: {name}: {st.get('error', '')}", file=sys.stderr)
    if failed:
        raise SystemExit(1)


def cmd_report(args: argparse.Namespace) -> None:
    from primacy.report.build import write_report
    from primacy.run.rundir import check_writable_dir

    for p in args.paths:
        if not Path(p).exists():
            _fail(f"{p} does not exist")
    try:
        check_writable_dir(args.out, "-o")
        index = write_report(args.paths, args.out, last=args.last, resamples=args.resamples, partial=args.partial)
    except (FileNotFoundError, ValueError) as exc:  # ConfigError is a ValueError
        _fail(str(exc))
    print(f"report: {index}")
    for name in ("tables.md", "tables.tex", "aggregates.md", "summary.json", "curves/"):
        print(f"        {Path(args.out) / name}")


def cmd_page(args: argparse.Namespace) -> None:
    from primacy.report.page import redraw_page, stale_blocks

    if not Path(args.page).is_file():
        _fail(f"{args.page} does not exist")
    try:
        if args.check:
            stale = stale_blocks(args.page)
            if stale:
                _fail(f"{args.page}: the text of {', '.join(stale)} differs from what its run files give; "
                      f"run `primacy page {args.page}`", code=1)
            print(f"page: {args.page} matches its run files")
            return
        sources = redraw_page(args.page)
    except (FileNotFoundError, ValueError) as exc:
        _fail(str(exc))
    print(f"page: {args.page}: redrew {len(sources)} blocks ({', '.join(sources) or 'none'})")


def cmd_bench(args: argparse.Namespace) -> None:
    import math

    from primacy.bench import BENCHMARKS, run_benchmarks
    from primacy.run.shell import resolve_device

    if args.only:  # `--only loop k=v ...`: the list option takes the settings too
        args.settings = [*(n for n in args.only if "=" in n), *args.settings]
        args.only = [n for n in args.only if "=" not in n]
    unknown = [n for n in args.only or [] if n not in BENCHMARKS]
    if unknown:
        _fail(f"unknown benchmark {unknown[0]!r} for --only; choose from {', '.join(BENCHMARKS)}")
    if not (math.isfinite(args.seconds) and args.seconds > 0):
        _fail(f"--seconds must be a positive number, got {args.seconds}")
    if args.threads < 0:
        _fail(f"--threads must be >= 0 (0 = all cores), got {args.threads}")
    try:
        if args.device not in ("cpu", "cuda") and not args.device.startswith("cuda:"):
            raise ConfigError(f"--device must be cpu or cuda, got {args.device!r}")
        device = resolve_device(args.device if not args.device.startswith("cuda:") else "cuda")
        if args.settings:
            if args.only is not None and "loop" not in args.only:
                raise ConfigError("settings apply to the loop benchmark only: add loop to --only")
            build_config("mbpo", ["env=Hopper-v5", *args.settings], check=False)  # refused before any work
    except ConfigError as exc:
        _fail(str(exc))
    if args.precision and any(p not in ("fp32", "bf16") for p in args.precision):
        _fail(f"--precision takes fp32 and/or bf16, got {' '.join(args.precision)}")
    run_benchmarks(args.only, threads=args.threads, device=str(device) if args.device == "cpu" else args.device,
                   seconds=args.seconds, precisions=tuple(args.precision) if args.precision else None,
                   loop_settings=tuple(args.settings))


class _OneLineParser(argparse.ArgumentParser):
    """argparse that reports a usage error on one line (status 2)."""

    def error(self, message: str):  # noqa: D102
        _fail(f"{message} (see `{self.prog} --help`)")


def _parser() -> argparse.ArgumentParser:
    p = _OneLineParser(prog="primacy", description="Model-based RL with world model resetting.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_OneLineParser)
    trainable = programs()
    t = sub.add_parser("train", help="train an algorithm: primacy train mbpo env=Hopper-v5 reset.target=model; "
                       + "; ".join(f"{a.name}: {a.summary}" for a in trainable.values()))
    t.add_argument("algo", choices=sorted(trainable))
    t.add_argument("settings", nargs="*", help="key=value overrides (see `primacy config ALGO`); seeds=0,1,2 "
                                               "trains several seeds in one process (mbpo, sac), one run dir each")
    t.set_defaults(func=cmd_train)
    r = sub.add_parser("resume", help="continue a run from its last checkpoint")
    r.add_argument("run_dir")
    r.add_argument("settings", nargs="*", help="allowed: total_steps, device, run.threads, run.progress, "
                                               "run.checkpoint_every")
    r.set_defaults(func=cmd_resume)
    c = sub.add_parser("config", help="print the fully resolved config with each key's meaning")
    c.add_argument("algo", choices=sorted(trainable))
    c.add_argument("settings", nargs="*")
    c.add_argument("--yaml", action="store_true", help="print plain YAML")
    c.set_defaults(func=cmd_config)
    s = sub.add_parser("sweep", help="run a preset grid of runs: primacy sweep fig3 [--backend ray]")
    s.add_argument("preset", nargs="?", help="a name from `primacy sweep --list` (NAME-smoke: tiny budgets) or a YAML")
    s.add_argument("settings", nargs="*", help="key=value overrides for every run")
    s.add_argument("--backend", default="local", help="local (process pool) or ray")
    s.add_argument("--address", default=None, help="Ray cluster address (default: start a local Ray)")
    s.add_argument("--jobs", type=int, default=0, help="runs at once on the local pool (default: cores)")
    s.add_argument("--threads", type=int, default=0, help="torch threads per run (default: cores / jobs; 1 on Ray)")
    s.add_argument("--dir", default="", help="sweep directory (default: sweeps/PRESET)")
    s.add_argument("--dry-run", action="store_true", help="print the expanded runs and exit")
    s.add_argument("--no-reuse", action="store_true",
                   help="train every run even when a finished run with an identical config and seed exists")
    s.add_argument("--seed-axis", action="store_true",
                   help="train runs that differ only in seed in one process each (algorithms with a seed axis: "
                        "mbpo, sac); not bit-identical to single runs")
    s.add_argument("--list", action="store_true", help="list the presets")
    s.set_defaults(func=cmd_sweep)
    rp = sub.add_parser("report", help="curves, paper-style tables and aggregates of sweeps or runs")
    rp.add_argument("paths", nargs="+", help="sweep directories and/or run directories")
    rp.add_argument("-o", "--out", default="report", help="output directory (default: report)")
    rp.add_argument("--last", type=int, default=None,
                    help="evaluations averaged into a run's final performance (default: the rule its sweep preset "
                         "declares, else 5)")
    rp.add_argument("--resamples", type=int, default=10_000, help="bootstrap resamples of the CIs")
    rp.add_argument("--partial", action="store_true", help="include unfinished runs (no done.json) as they stand")
    rp.set_defaults(func=cmd_report)
    pg = sub.add_parser("page", help="recompute the tables and figures of a results page from its kept run files")
    pg.add_argument("page", nargs="?", default="docs/results.md", help="the page (default: docs/results.md)")
    pg.add_argument("--check", action="store_true", help="only check that the page matches its run files (exit 1 "
                                                         "if not)")
    pg.set_defaults(func=cmd_page)
    b = sub.add_parser("bench", help="throughput benchmarks (SAC, model training, rollouts, full loop)")
    b.add_argument("--only", nargs="*", default=None, help="subset: sac model rollout loop eager memory dreamer seeds")
    b.add_argument("--threads", type=int, default=0, help="torch threads (0 = all cores)")
    b.add_argument("--device", default="cpu")
    b.add_argument("--seconds", type=float, default=5.0, help="time per benchmark")
    b.add_argument("--precision", nargs="+", default=None, metavar="P",
                   help="fp32 and/or bf16 (default: fp32, and bf16 where the device has fast bf16 matmuls)")
    b.add_argument("settings", nargs="*", help="key=value MBPO settings the loop benchmark adds to the Hopper "
                   "preset, e.g. overlay=paper_code 'agent.hidden=[256,256]' (the paper code's config); "
                   "the precision is each column's")
    b.set_defaults(func=cmd_bench)
    return p


def main(argv: list[str] | None = None) -> None:
    if hasattr(signal, "SIGPIPE"):
        signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `primacy ... | head` ends quietly
    parser = _parser()
    args = parser.parse_args(argv)
    args.func(args)


if __name__ == "__main__":
    main()
