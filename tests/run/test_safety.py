"""Safe loading, divergence detection, a full disk, declared metrics, env snapshots, the import graph."""

import ast
import errno
import os
import re
from pathlib import Path

import gymnasium
import numpy as np
import pytest
import torch

import primacy
from primacy.cli import main
from primacy.envs import make_env
from primacy.envs.snapshot import SnapshotError, backend_for, restore_env, snapshot_env
from primacy.run.checkpoint import CheckpointError, load_safe, save_safe
from primacy.run.metrics import UndeclaredMetric


def _run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    return exc.value.code, capsys.readouterr()


class _Payload:
    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def test_a_pickle_payload_is_refused_and_never_runs(tmp_path, capsys):
    marker = tmp_path / "payload-ran"
    evil = tmp_path / "evil.pt"
    torch.save({"format": "primacy-checkpoint-2", "x": _Payload(marker)}, evil)
    with pytest.raises(CheckpointError, match="unsafe"):
        load_safe(evil)
    run_dir = tmp_path / "run"
    main(["train", "sac", "overlay=tiny", "total_steps=300", f"run.dir={run_dir}", "run.tensorboard=false"])
    evil.replace(run_dir / "checkpoints" / "latest.pt")
    capsys.readouterr()
    code, out = _run(["resume", str(run_dir)], capsys)
    assert code == 2 and "unsafe" in out.err and len(out.err.strip().splitlines()) == 1
    assert not marker.exists(), "the payload ran"


def test_safe_files_round_trip_numpy_state(tmp_path):
    rng = np.random.RandomState(3)
    state = {"np": rng.get_state(), "empty": np.zeros((0, 3)), "u32": np.arange(5, dtype=np.uint32),
             "nested": [np.float64(1.5), (np.ones(2, dtype=np.float32), "x")], "t": torch.arange(3)}
    save_safe(tmp_path / "s.pt", state)
    back = load_safe(tmp_path / "s.pt")
    assert back["np"][0] == "MT19937" and np.array_equal(back["np"][1], state["np"][1])
    assert back["np"][1].dtype == np.uint32 and back["empty"].shape == (0, 3)
    assert back["nested"][0] == 1.5 and back["nested"][1][0].dtype == np.float32
    assert torch.equal(back["t"], state["t"])
    rng2 = np.random.RandomState()
    rng2.set_state(tuple(back["np"]))
    assert rng2.rand() == rng.rand()


def _checkpoint_step(run_dir: Path) -> int:
    return int(load_safe(run_dir / "checkpoints" / "latest.pt")["step"])


@pytest.mark.parametrize("algo, where", [("sac", "sac_critic_loss"), ("mbpo", "model_train_loss")])
def test_a_nan_stops_the_run_with_status_3_and_keeps_the_last_good_checkpoint(algo, where, tmp_path, capsys,
                                                                              monkeypatch):
    run_dir = tmp_path / "run"
    if algo == "sac":
        from primacy.agents.sac import SAC

        real = SAC.update

        def update(self, batch):
            out = real(self, batch)
            if self.critic_optim.state and next(iter(self.critic_optim.state.values()))["step"] > 150:
                out["critic_loss"] = torch.full_like(out["critic_loss"], float("nan"))  # [S]: every seed's
            return out

        monkeypatch.setattr(SAC, "update", update)
        argv = ["train", "sac", "overlay=tiny", "agent.utd=1"]  # updates from step 200: NaN at step 351
    else:
        import primacy.mbpo.model_learner as loop

        real = loop.train_ensemble
        calls = []

        def train_ensemble(*a, **kw):
            stats = real(*a, **kw)
            calls.append(1)
            return [{**st, "train_loss": float("nan")} for st in stats] if len(calls) == 3 else stats  # per seed

        monkeypatch.setattr(loop, "train_ensemble", train_ensemble)
        argv = ["train", "mbpo", "overlay=tiny"]  # trainings at 200, 300, 400: NaN at step 400
    code, out = _run([*argv, f"run.dir={run_dir}", "run.tensorboard=false"], capsys)
    assert code == 3
    line = [ln for ln in out.err.splitlines() if ln.startswith("primacy: error:")]
    assert len(line) == 1 and f"non-finite {where}" in line[0] and "at env step" in line[0], out.err
    step = int(line[0].split("at env step ")[1].split(";")[0])
    assert (algo, step) in (("sac", 400), ("mbpo", 400))
    assert not (run_dir / "done.json").exists()
    assert _checkpoint_step(run_dir) == (300 if algo == "sac" else 200)  # the last good one, untouched


def test_a_nan_parameter_is_caught_before_it_is_checkpointed(tmp_path):
    from primacy.api import open_run
    from primacy.errors import DivergenceError

    run = open_run("mbpo", ["overlay=tiny", f"run.dir={tmp_path}", "run.tensorboard=false"])
    with torch.no_grad():
        run.model.net.head.weight[0, 0, 0] = float("inf")
    shell = run.shells[0]
    with pytest.raises(DivergenceError, match="parameters of model"):
        shell.save()
    assert not (tmp_path / "checkpoints" / "latest.pt").exists()
    with pytest.raises(UndeclaredMetric, match="not declared"):
        shell.record({"model_made_up": 1.0})
    shell.close()


def test_a_full_disk_during_a_checkpoint_is_one_line_and_keeps_the_previous_one(tmp_path, capsys, monkeypatch):
    run_dir = tmp_path / "run"
    real = os.fsync
    seen = []

    def fsync(fd):
        if os.readlink(f"/proc/self/fd/{fd}").endswith(".tmp") and "latest.pt" in os.readlink(f"/proc/self/fd/{fd}"):
            seen.append(1)
            if len(seen) == 2:  # the second checkpoint (step 400)
                raise OSError(errno.ENOSPC, "No space left on device")
        return real(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    code, out = _run(["train", "sac", "overlay=tiny", "run.checkpoint_every=200", f"run.dir={run_dir}",
                      "run.tensorboard=false"], capsys)
    assert code == 1
    line = [ln for ln in out.err.splitlines() if ln.startswith("primacy: error:")]
    assert len(line) == 1 and "the disk is full" in line[0] and "previous version is kept" in line[0]
    monkeypatch.undo()
    assert _checkpoint_step(run_dir) == 200 and not list((run_dir / "checkpoints").glob(".*.tmp"))
    assert not (run_dir / "done.json").exists()


def test_snapshot_backends_resume_exactly_and_unknown_envs_refuse():
    for env_id in ("Hopper-v5", "Pendulum-v1"):
        a, b = make_env(env_id, seed=0), make_env(env_id, seed=0)
        a.reset(seed=0)
        b.reset(seed=5)
        act = np.full(a.action_space.shape, 0.3)
        for _ in range(7):
            a.step(act)
        restore_env(b, snapshot_env(a))
        for _ in range(5):
            oa, ra, *_ = a.step(act)
            ob, rb, *_ = b.step(act)
            assert np.array_equal(oa, ob) and ra == rb, env_id
    assert backend_for(make_env("Hopper-v5")).name == "mujoco"
    assert backend_for(make_env("Blackjack-v1")).name == "plain"  # its state is lists of ints

    class Opaque(gymnasium.Env):  # holds a simulator handle that is not plain data
        def __init__(self):
            self.world = object()

    with pytest.raises(SnapshotError, match="no snapshot backend"):
        backend_for(Opaque())
    assert backend_for(Opaque(), exact=False).name == "restart"  # MBPO and SAC resume it by restarting the episode


_MODULE_STRING = re.compile(r"^(primacy(?:\.\w+)+):\w+$")  # a registry's "module:Name"


def _imports(path: Path) -> set[str]:
    """Every primacy module ``path`` imports: import statements anywhere (functions included), the
    submodules ``from primacy.x import y`` may name, ``"primacy.x:Name"`` strings and the modules named to
    ``importlib.import_module`` (what is resolved at run time)."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and (m := _MODULE_STRING.match(node.value)):
            names.add(m.group(1))
        elif (isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "import_module" and node.args
              and isinstance(node.args[0], ast.Constant)):  # a variable's value is a "module:Name" string above
            names.add(node.args[0].value)
    return {n for n in names if n.startswith("primacy")}


def test_the_run_shell_imports_no_algorithm_and_the_graph_has_no_cycle():
    root = Path(primacy.__file__).parent
    graph = {}
    for p in root.rglob("*.py"):
        mod = ".".join(("primacy", *p.relative_to(root).with_suffix("").parts)).removesuffix(".__init__")
        graph[mod] = _imports(p)
    algorithms = ("primacy.agents", "primacy.mbpo", "primacy.modelfree", "primacy.dreamer", "primacy.algos",
                  "primacy.config", "primacy.api", "primacy.cli")
    for mod, deps in graph.items():
        if mod.startswith("primacy.run"):
            assert not [d for d in deps if d.startswith(algorithms)], (mod, deps)
        if mod.startswith(("primacy.drivers.sweep", "primacy.report")):
            assert not [d for d in deps if d.startswith(("primacy.agents", "primacy.mbpo", "primacy.modelfree"))]
        if mod.startswith("primacy.mbpo"):  # AutoMBPO plugs into MBPO's schedule hook; MBPO does not know it
            assert not [d for d in deps if d.startswith("primacy.autombpo")], (mod, deps)

    def resolve(name: str) -> str | None:  # a module, or the package of a name imported from it
        while name and name not in graph:
            name = name.rpartition(".")[0]
        return name or None

    state: dict[str, int] = {}

    def visit(mod: str, path: list[str]) -> None:
        state[mod] = 1
        for dep in sorted(filter(None, (resolve(d) for d in graph[mod]))):
            if dep == mod:
                continue
            assert state.get(dep) != 1, f"import cycle: {' -> '.join([*path, mod, dep])}"
            if dep not in state:
                visit(dep, [*path, mod])
        state[mod] = 2

    for mod in sorted(graph):
        if mod not in state:
            visit(mod, [])


def _layers() -> list[list[str]]:
    """The README's code-layout picture, top to bottom: each line's modules and folders (``drivers``,
    ``cli.py``), as package-relative names (``drivers``, ``cli``)."""
    text = (Path(primacy.__file__).parents[1] / "README.md").read_text()
    block = text.split("## Code layout", 1)[1].split("```", 2)[1]
    layers = []
    for line in block.splitlines():
        names = line.split("#", 1)[0].split()
        if line.startswith("  ") and names:
            layers.append([n.removesuffix("/").removesuffix(".py") for n in names])
    return layers


def test_every_import_points_down_the_readmes_layout():
    """No module imports from a line of the README's layout above its own (a lower layer up to a higher one)."""
    root = Path(primacy.__file__).parent
    layers = _layers()
    rank = {name: i for i, names in enumerate(layers) for name in names}
    assert "drivers" in rank and "run" in rank and rank["drivers"] < rank["algos"] < rank["mbpo"] < rank["run"]

    def layer(module: str) -> int | None:
        parts = module.split(".")
        return rank.get(parts[1]) if len(parts) > 1 else None

    modules = {".".join(("primacy", *p.relative_to(root).with_suffix("").parts)).removesuffix(".__init__"): p
               for p in root.rglob("*.py")}
    unplaced = sorted(m for m in modules if m != "primacy" and layer(m) is None)
    assert not unplaced, f"modules the README's layout does not place: {unplaced}"
    upward = [f"{mod} -> {dep}" for mod, path in modules.items() if layer(mod) is not None
              for dep in sorted(_imports(path)) if (d := layer(dep)) is not None and d < layer(mod)]
    assert not upward, "imports from a higher layer:\n" + "\n".join(upward)


def test_looking_up_an_algorithm_imports_no_driver():
    """``program(...)`` finds the registry's entries and the drivers' without importing a driver's module (the
    controller training, sweeps): they are imported when a run is built."""
    import subprocess
    import sys

    code = ("import sys; from primacy.drivers import program; program('sac'); program('mbpo'); program('autombpo'); "
            "print(sorted(m for m in sys.modules if m.startswith('primacy.drivers.')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]", out
