"""Running a sweep: each run in its own process, on a local pool or on a Ray cluster.

The sweep directory (:class:`~primacy.drivers.sweep.sweepdir.SweepDir`) holds the expanded runs,
each run's state (``done``, ``failed`` with its error, ``skipped``) and one run directory
per run, with the run's own output beside its files.

Restarting the same sweep skips runs that finished (their ``done.json``), resumes those
that have a checkpoint (``primacy resume``) and starts the rest, seed by seed (every setting's
first seed before any second seed). A run that fails is
reported with the last line of its log and does not stop the others. Runs of a group
with ``after:`` start once those groups are finished; if one of them failed, they are
marked failed without starting.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from primacy.algos import algorithm
from primacy.config import ConfigError, build_config, run_path_keys
from primacy.drivers.sweep.spec import RunSpec, SweepSpec
from primacy.drivers.sweep.sweepdir import SweepDir
from primacy.errors import RunError
from primacy.run.algorithm import Algorithm
from primacy.run.rundir import RunDir, result_key

__all__ = ["command_for", "job_command", "launch_order", "plan", "run_sweep", "seed_jobs", "validate_runs"]


def run_dir(sweep_dir: Path, run: RunSpec) -> Path:
    return SweepDir(sweep_dir).run_dir(run.name)


def state_of(sweep_dir: Path, run: RunSpec) -> str:
    """``done`` (finished), ``resume`` (has a checkpoint) or ``new``."""
    return RunDir(run_dir(sweep_dir, run)).state()


def command_for(sweep_dir: Path, run: RunSpec, threads: int, keep_threads: bool = True) -> list[str]:
    """The ``primacy`` arguments that start (or resume) ``run`` with ``threads`` torch threads.

    A resumed run keeps the thread count it started with (``keep_threads``), so its matmuls
    and therefore its metrics stay bit-identical to an uninterrupted run's; the interpreter
    is added where the command runs (:func:`_execute`), so Ray nodes use their own Python.
    """
    d = run_dir(sweep_dir, run)
    if state_of(sweep_dir, run) == "resume":
        return ["resume", str(d), "run.progress=false", *([] if keep_threads else [f"run.threads={threads}"])]
    return ["train", run.algo, *run.settings, f"run.dir={d}", f"run.threads={threads}", "run.progress=false"]


def _without_seed(settings: list[str]) -> list[str]:
    return [x for x in settings if not x.startswith("seed=")]


Lookup = Callable[[str], Algorithm]
"""Name → registry entry of what a run trains: ``algos.algorithm`` (the default), or the command line's
``drivers.program``, which also knows the drivers above the registry (programs that run other runs)."""


def seed_jobs(sweep_dir: Path, runs: list[tuple[RunSpec, str]], group_new: bool = True,
              lookup: Lookup = algorithm) -> list[list[RunSpec]]:
    """Runs to start (``new``) or continue (``resume``), as jobs (one process each). With ``group_new``,
    new runs that differ only in their seed, of an algorithm with a seed axis, share one job
    (``run/launch.py``); a run started as part of a seed group always continues with its group."""
    from primacy.run.launch import group_members

    jobs: dict[Any, list[RunSpec]] = {}
    for r, state in runs:
        key: Any = r.name
        if group_new and state == "new" and lookup(r.algo).seed_axis and r.name.endswith(f"-s{r.seed}"):
            key = ("new", r.algo, r.name[: -len(str(r.seed))], tuple(_without_seed(r.settings)))
        elif state == "resume":
            try:
                members = group_members(RunDir(run_dir(sweep_dir, r)))
            except ConfigError:
                members = None
            if members and len(members) > 1:
                key = ("resume", tuple(sorted(str(m.path.resolve()) for m in members)))
        jobs.setdefault(key, []).append(r)
    return list(jobs.values())


def job_command(sweep_dir: Path, job: list[RunSpec], threads: int, keep_threads: bool = True) -> list[str]:
    """The ``primacy`` arguments of a job: one run as :func:`command_for`, or a seed group's
    ``train ... seeds=a,b run.dir=<runs>/<name>-s{seed}`` (or the ``resume`` of one of its members)."""
    first = job[0]
    if len(job) == 1 or state_of(sweep_dir, first) == "resume":
        return command_for(sweep_dir, first, threads, keep_threads)
    pattern = str(run_dir(sweep_dir, first))[: -len(str(first.seed))] + "{seed}"
    return ["train", first.algo, *_without_seed(first.settings), f"seeds={','.join(str(r.seed) for r in job)}",
            f"run.dir={pattern}", f"run.threads={threads}", "run.progress=false"]


def validate_runs(spec: SweepSpec, lookup: Lookup = algorithm) -> None:
    """Resolve every run's config (as ``primacy train`` would) so a bad setting stops the sweep
    before anything starts. Settings naming files a dependency will write (fields declared with
    ``setting(..., run_path=True)``, :func:`~primacy.config.run_path_keys`) are checked later."""
    for run in spec.runs:
        try:
            entry = lookup(run.algo)
        except ConfigError as exc:
            raise ConfigError(f"run {run.name}: {exc}") from None
        dependent = run_path_keys((entry.config,))
        settings = [s for s in run.settings if not (run.after and s.split("=", 1)[0] in dependent)]
        try:  # without what a dependency writes, the env-dependent checks wait for the run's start
            build_config(entry, settings, check=len(settings) == len(run.settings))
        except ConfigError as exc:
            raise ConfigError(f"run {run.name}: {exc}") from None


def _key_of(run: RunSpec, lookup: Lookup = algorithm) -> str | None:
    """The result key (``run/rundir.result_key``) ``run`` would have, from its resolved config."""
    import yaml

    from primacy.config import to_yaml

    try:
        cfg = build_config(lookup(run.algo), run.settings, check=False)
    except ConfigError:
        return None
    return result_key(run.algo, yaml.safe_load(to_yaml(cfg)))


def finished_runs(sweep_dir: Path, lookup: Lookup = algorithm) -> dict[str, Path]:
    """Result key → directory of every finished run in this sweep or a sibling sweep directory
    (:meth:`SweepDir.sibling_run_dirs`), e.g. Table 9's 10x reset run that Tables 11-14 share. A run's
    ``config.yaml`` is resolved by this version's settings first, so a setting added since it ran counts
    at its default (a new setting's default keeps the old behaviour)."""
    index: dict[str, Path] = {}
    for d in SweepDir(sweep_dir).sibling_run_dirs():
        if not (d / RunDir.DONE).exists():
            continue
        d = d.resolve()
        key = _stored_key(RunDir(d), lookup)
        if key is not None:
            index.setdefault(key, d)
    return index


def _stored_key(run: RunDir, lookup: Lookup) -> str | None:
    """The result key of a finished run's kept config, resolved by this version (``None`` if unreadable)."""
    import yaml

    from primacy.config import to_yaml

    try:
        algo = run.read_meta()["algo"]
        cfg = build_config(lookup(algo), [], base=run.read_config(), check=False)
    except (ConfigError, KeyError, TypeError, ValueError):
        return run.result_key()
    return result_key(algo, yaml.safe_load(to_yaml(cfg)))


def _reuse(sweep_dir: Path, run: RunSpec, index: dict[str, Path], lookup: Lookup = algorithm) -> Path | None:
    """Link the run's directory to a finished run with the same result key, if there is one and the
    run has no directory of its own yet; returns the run linked to."""
    link = run_dir(sweep_dir, run)
    if link.exists() and (link.is_symlink() or any(link.iterdir())):
        return None
    other = index.get(_key_of(run, lookup) or "")
    if other is None or other == link.resolve():
        return None
    if link.exists():
        link.rmdir()
    link.parent.mkdir(parents=True, exist_ok=True)
    link.symlink_to(os.path.relpath(other, link.parent))
    return other


def plan(spec: SweepSpec, sweep_dir: Path) -> list[tuple[RunSpec, str]]:
    """Each run with what a start of the sweep would do to it: ``done``, ``resume`` or ``new``."""
    return [(r, state_of(sweep_dir, r)) for r in spec.runs]


def launch_order(runs: list[tuple[RunSpec, str]]) -> list[tuple[RunSpec, str]]:
    """Interrupted runs first, then seed by seed (stable within a seed): a sweep stopped part-way has
    every setting's first seeds rather than every seed of its first settings."""
    return sorted(runs, key=lambda rs: (rs[1] != "resume", rs[0].seed))


def _stages(runs: list[RunSpec]) -> list[list[RunSpec]]:
    """Runs in order of their groups' ``after`` dependencies (each stage needs only earlier ones)."""
    done: set[str] = set()
    left = list(runs)
    stages: list[list[RunSpec]] = []
    while left:
        stage = [r for r in left if set(r.after) <= done]
        if not stage:
            raise ConfigError(f"circular `after` between groups {sorted({r.group for r in left})}")
        stages.append(stage)
        done |= {r.group for r in stage}
        left = [r for r in left if r not in stage]
    return stages


_RUNNING: set[subprocess.Popen] = set()  # local runs in flight, stopped if the sweep is interrupted
_LOCK = threading.Lock()


def _child_setup() -> None:
    """In the child, before exec: SIGKILL when the sweep's thread that started it dies (Linux
    ``PR_SET_PDEATHSIG``), so a SIGKILLed sweep leaves no run writing behind it; and SIGINT back to its
    default, so a sweep started in the background (``&`` ignores SIGINT, and children inherit that) can
    still stop its runs the way Ctrl-C does."""
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.signal(signal.SIGINT, 0)  # SIG_DFL (in C: this is not the main thread, so Python's signal refuses)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):  # not Linux: the run outlives a SIGKILLed sweep
        pass


def _execute(args: list[str], threads: int, log_path: str) -> tuple[int, str]:
    """Run ``primacy ARGS`` (with this machine's interpreter), its output appended to ``log_path``;
    returns (exit status, last line *this* process printed), so lines another process adds to
    the same log (an earlier sweep's orphaned run) are never taken for this run's error."""
    cmd = [sys.executable, "-m", "primacy.cli", *args]
    env = {**os.environ, "OMP_NUM_THREADS": str(threads), "MKL_NUM_THREADS": str(threads)}
    Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    last = ""
    with open(log_path, "ab") as log:
        log.write(f"\n$ {' '.join(cmd)}\n".encode())
        log.flush()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                                preexec_fn=_child_setup)
        with _LOCK:
            _RUNNING.add(proc)
        try:
            for line in proc.stdout:
                log.write(line)
                log.flush()
                if line.strip():
                    last = line.decode(errors="replace").strip()
            code = proc.wait()
        finally:
            with _LOCK:
                _RUNNING.discard(proc)
    return code, last


def kept_only(sweep_dir: Path, run: RunSpec) -> bool:
    """Whether ``run`` finished but its directory holds only its kept small files (a fresh clone of a
    repository that commits them: no checkpoint, no buffers)."""
    d = RunDir(run_dir(sweep_dir, run))
    return d.state() == "done" and not (d.path / RunDir.CHECKPOINTS).exists()


def _rows(path: Path) -> list[dict[str, str]]:
    from primacy.run.logger import read_metrics

    return [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(path)]


def rerecord(sweep_dir: Path, run: RunSpec, threads: int, echo: Callable[[str], None] = print) -> None:
    """Train a kept-only finished ``run`` again (its files beyond the kept ones, e.g. a recorded stream, are
    what later runs read) into a sibling directory, check that every ``metrics.csv`` row (``wall_s`` aside)
    equals the kept one, and move the new files into the run's directory. ``RunError`` when the rows differ:
    the same seed on another machine kind (or another version) gave another run, so the later runs would read
    another stream than the one the kept runs read."""
    kept = run_dir(sweep_dir, run)
    fresh = kept.with_name(kept.name + ".rerecord")
    if fresh.exists():
        shutil.rmtree(fresh)
    args = ["train", run.algo, *run.settings, f"run.dir={fresh}", f"run.threads={threads}", "run.progress=false"]
    echo(f"[sweep] record {run.name} again: later runs read its files, which are not kept")
    code, last = _execute(args, threads, str(kept / RunDir.LOG))
    if code != 0:
        raise RunError(f"re-recording {run.name} failed (exit {code}): {last}")
    mine, theirs = _rows(fresh / RunDir.METRICS), _rows(kept / RunDir.METRICS)
    if mine != theirs:
        row = next((i for i, (a, b) in enumerate(zip(mine, theirs, strict=False)) if a != b), min(len(mine),
                                                                                                len(theirs)))
        raise RunError(f"re-recording {run.name} gave other metrics than its kept ones (row {row + 1} of "
                       f"{len(theirs)}; kept in {fresh}): not the machine or version that ran it")
    for item in fresh.iterdir():
        target = kept / item.name
        if not target.exists():
            shutil.move(str(item), target)
    shutil.rmtree(fresh)
    echo(f"[sweep] recorded {run.name} again: its {len(theirs)} rows equal the kept ones")


def _waited_for(spec: SweepSpec, sweep_dir: Path) -> set[str]:
    """The groups that a run still to do waits for (``after``)."""
    return {g for r in spec.runs if state_of(sweep_dir, r) != "done" for g in r.after}


def _rerecord_needed(spec: SweepSpec, sweep_dir: Path, threads: int, echo: Callable[[str], None]) -> None:
    """:func:`rerecord` every kept-only finished run of a group that a run still to do waits for."""
    waiting = _waited_for(spec, sweep_dir)
    for r in spec.runs:
        if r.group in waiting and kept_only(sweep_dir, r):
            rerecord(sweep_dir, r, threads, echo)


def _stop_running() -> None:
    """Interrupt every local run in flight (each exits as after Ctrl-C; its last checkpoint stays)."""
    with _LOCK:
        procs = list(_RUNNING)
    for proc in procs:
        proc.send_signal(signal.SIGINT)
    for proc in procs:
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()


class _Status:
    """The sweep's status, rewritten atomically after every change (thread-safe)."""

    def __init__(self, sweep: SweepDir):
        self.sweep, self.lock = sweep, threading.Lock()
        self.data: dict[str, dict[str, Any]] = sweep.read_status()

    def set(self, name: str, **fields: Any) -> None:
        with self.lock:
            self.data[name] = {**fields, "time": time.strftime("%Y-%m-%dT%H:%M:%S")}
            self.sweep.write_status(self.data)


def _write_manifest(spec: SweepSpec, sweep_dir: Path, overrides: list[str]) -> None:
    sweep = SweepDir(sweep_dir)
    runs = [r.to_json() for r in spec.runs]
    if sweep.manifest.exists():
        old = sweep.read_manifest()
        if [r["name"] for r in old["runs"]] != [r["name"] for r in runs] or old.get("overrides") != overrides:
            other = " ".join([old.get("preset", "?"), *old.get("overrides", [])])
            raise ConfigError(f"{sweep_dir} holds another sweep ({other}); pass --dir for a new one")
    sweep.write_manifest(spec.name, spec.description, overrides, runs, spec.score_last,
                         spec.plan.to_json() if spec.plan else None)


_REUSED = "[reused]"  # what a job linked at launch to a run finished meanwhile reports as its last line
Job = list[RunSpec]  # one process: a run, or the seeds of a seed group (its output in the first one's log)
Submit = Callable[[list[tuple[Job, list[str]]]], Iterable[tuple[Job, int, str]]]


def _names(job: Job) -> str:
    return job[0].name if len(job) == 1 else f"{job[0].name} (+{len(job) - 1} seeds in one process)"


def _local_pool(jobs: int, threads: int, sweep_dir: Path, echo: Callable[[str], None],
                reused_now: Callable[[Job], Path | None] = lambda job: None) -> Submit:
    """The local process pool; ``reused_now`` is asked once more as each job's slot frees, so a run that a
    sweep beside this one has finished meanwhile is linked instead of trained twice."""
    def start(job: Job, cmd: list[str]) -> tuple[int, str]:
        other = reused_now(job)
        if other is not None:
            return 0, f"{_REUSED} {other}"
        echo(f"[sweep] {'resume' if cmd[0] == 'resume' else 'start '} {_names(job)}")
        return _execute(cmd, threads, str(SweepDir(sweep_dir).log(job[0].name)))

    def submit(batch: list[tuple[Job, list[str]]]) -> Iterable[tuple[Job, int, str]]:
        pool = ThreadPoolExecutor(max_workers=jobs)
        try:
            futures = {pool.submit(start, r, cmd): r for r, cmd in batch}
            for fut in as_completed(futures):
                code, last = fut.result()
                yield futures[fut], code, last
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            _stop_running()
            raise
        pool.shutdown()

    return submit


def _ray_pool(address: str | None, threads: int, sweep_dir: Path,
              echo: Callable[[str], None]) -> tuple[Submit, Callable[[], None]]:
    try:
        import ray
    except ImportError:
        raise ConfigError("--backend ray needs Ray: pip install 'primacy[ray]'") from None
    started = False
    if not ray.is_initialized():
        ray.init(address=address or None, include_dashboard=False, log_to_driver=False)
        started = True
    remote = ray.remote(num_cpus=threads)(_execute)

    def submit(batch: list[tuple[Job, list[str]]]) -> Iterable[tuple[Job, int, str]]:
        for job, cmd in batch:
            echo(f"[sweep] submit {_names(job)} ({'resume' if cmd[0] == 'resume' else 'new'})")
        sweep = SweepDir(sweep_dir)
        refs = {remote.remote(cmd, threads, str(sweep.log(job[0].name))): job for job, cmd in batch}
        pending = list(refs)
        try:
            while pending:
                ready, pending = ray.wait(pending, num_returns=1)
                code, last = ray.get(ready[0])
                yield refs[ready[0]], code, last
        except BaseException:
            for ref in pending:  # an interrupted sweep leaves no run writing behind it
                ray.cancel(ref, force=True)
            raise

    return submit, (ray.shutdown if started else (lambda: None))


def _reuse_at_launch(spec: SweepSpec, sweep_dir: Path, lookup: Lookup) -> Callable[[Job], Path | None]:
    """The check a job's launch makes: a one-run job, new, that no group waits for, is linked to an
    identical run a sweep beside this one finished after this sweep's start (the start's index missed it)."""
    waited_on = {g for r in spec.runs for g in r.after}

    def reused_now(job: Job) -> Path | None:
        r = job[0]
        if len(job) > 1 or r.group in waited_on or state_of(sweep_dir, r) != "new":
            return None
        return _reuse(sweep_dir, r, finished_runs(sweep_dir, lookup), lookup)

    return reused_now


def run_sweep(
    spec: SweepSpec,
    sweep_dir: str | Path,
    overrides: list[str] | None = None,
    backend: str = "local",
    jobs: int = 0,
    address: str | None = None,
    threads: int = 0,
    echo: Callable[[str], None] = print,
    reuse: bool = True,
    seed_axis: bool = False,
    lookup: Lookup = algorithm,
) -> dict[str, dict[str, Any]]:
    """Run (or continue) every run of ``spec`` under ``sweep_dir``; returns the sweep's status.

    A run that would start anew is instead linked to a finished run with an identical
    resolved config and seed (in this sweep or a sibling sweep directory) when ``reuse``.

    Args:
        jobs: runs at once on the local pool (0 = number of cores).
        threads: torch threads per run (0 = cores / jobs locally, 1 on Ray).
        address: Ray cluster address (``None`` starts a local Ray instance unless one is running).
        seed_axis: runs that differ only in seed share one process (:func:`seed_jobs`), where the
            algorithm has a seed axis; runs started that way always continue together.
        lookup: finds the entry of each run's algorithm (:data:`Lookup`).
    """
    sweep_dir = Path(sweep_dir)
    cores = os.cpu_count() or 1
    jobs = jobs or cores
    if jobs < 1:
        raise ConfigError(f"--jobs must be >= 1, got {jobs}")
    keep_threads = threads == 0
    threads = threads or (max(1, cores // jobs) if backend == "local" else 1)
    lock = SweepDir(sweep_dir).lock()
    try:
        _write_manifest(spec, sweep_dir, list(overrides or []))
    except ConfigError:
        lock.close()
        raise
    previous = _raise_on_sigterm()
    status = _Status(SweepDir(sweep_dir))
    if backend == "ray":
        submit, close = _ray_pool(address, threads, sweep_dir, echo)
    elif backend == "local":
        later = _reuse_at_launch(spec, sweep_dir, lookup) if reuse else (lambda job: None)
        submit, close = _local_pool(jobs, threads, sweep_dir, echo, later), (lambda: None)
    else:
        raise ConfigError(f"unknown backend {backend!r}; choose local or ray")
    failed_groups: set[str] = set()
    total, finished, trained, started = len(spec.runs), 0, 0, time.monotonic()
    index = finished_runs(sweep_dir, lookup) if reuse else {}
    try:
        _rerecord_needed(spec, sweep_dir, threads, echo)
        waiting = _waited_for(spec, sweep_dir)
        for stage in _stages(spec.runs):
            batch = []
            for r in stage:
                state = state_of(sweep_dir, r)
                if state == "done":
                    finished += 1
                    status.set(r.name, state="done", note="finished earlier; skipped")
                    echo(f"[sweep] skip   {r.name} (finished earlier)")
                    continue
                if set(r.after) & failed_groups:
                    failed_groups.add(r.group)  # and so on down the chain
                    status.set(r.name, state="failed", error=f"needs group(s) {r.after}, which had failures")
                    echo(f"[sweep] {r.name}: not started, a run it depends on failed")
                    continue
                other = _reuse(sweep_dir, r, index, lookup) if reuse and state == "new" else None
                if other is not None:
                    finished += 1
                    _mark_reused(status, r, other, "", echo)
                    if r.group in waiting and kept_only(sweep_dir, r):  # a committed sibling's small files only:
                        rerecord(sweep_dir, r, threads, echo)           # its stream (etc.) is recorded again there
                    continue
                batch.append((r, state))
            jobs_ = seed_jobs(sweep_dir, launch_order(batch), group_new=seed_axis, lookup=lookup)
            for job, code, last in submit([(job, job_command(sweep_dir, job, threads, keep_threads))
                                           for job in jobs_]):
                finished, trained = finished + len(job), trained + len(job) * (not last.startswith(_REUSED))
                progress = f"{finished}/{total}{_eta(time.monotonic() - started, trained, total - finished)}"
                for r in job:
                    if not _settle(sweep_dir, status, r, code, last, progress, echo):
                        failed_groups.add(r.group)
    finally:
        close()
        lock.close()
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    return status.data


def _clock(seconds: float) -> str:
    minutes, sec = divmod(int(seconds), 60)
    return f"{minutes // 60}:{minutes % 60:02d}:{sec:02d}"


def _eta(elapsed: float, trained: int, left: int) -> str:
    """``, H:MM:SS elapsed, about H:MM:SS left``: the runs left at the rate this invocation has run them so
    far (runs at once included; it assumes the runs left take as long as those done)."""
    if not left:
        return f", {_clock(elapsed)} elapsed"
    return f", {_clock(elapsed)} elapsed, about {_clock(elapsed / trained * left)} left"


def _mark_reused(status: _Status, r: RunSpec, other: Path | str, more: str, echo: Callable[[str], None],
                 progress: str = "") -> None:
    """Record run ``r`` as done by a link to the finished run ``other`` (``more``: what its note adds)."""
    why = f"identical config and seed{more}"
    status.set(r.name, state="done", note=f"reused {other} ({why})")
    echo(f"[sweep] reuse  {r.name} <- {other} ({why}{progress})")


def _settle(sweep_dir: Path, status: _Status, r: RunSpec, code: int, last: str, progress: str,
            echo: Callable[[str], None]) -> bool:
    """Record how run ``r`` ended (its process exited with ``code``, ``last`` its last line); True if done."""
    if code == 0 and last.startswith(_REUSED) and state_of(sweep_dir, r) == "done":
        _mark_reused(status, r, last[len(_REUSED) + 1:], ", finished meanwhile", echo, f"; {progress}")
        return True
    if code == 0 and state_of(sweep_dir, r) == "done":
        status.set(r.name, state="done")
        echo(f"[sweep] done   {r.name} ({progress})")
        return True
    if "in use by another run" in last:
        status.set(r.name, state="failed", exit=code, error=f"refused: {last}")
        echo(f"[sweep] REFUSED {r.name}: its run directory is locked by another process ({last})")
    else:
        status.set(r.name, state="failed", exit=code, error=last)
        echo(f"[sweep] FAILED {r.name} (exit {code}): {last}")
    return False


def _raise_on_sigterm():
    """Treat SIGTERM like Ctrl-C (the runs are stopped, not orphaned); returns the old handler."""
    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum, frame):
        raise KeyboardInterrupt

    return signal.signal(signal.SIGTERM, handler)
