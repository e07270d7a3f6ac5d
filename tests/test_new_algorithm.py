"""docs/new-algorithm.md is true: a new algorithm plugs into the shell with one registry entry."""

import dataclasses
import re
from pathlib import Path

import pytest

import primacy
from primacy import algos
from primacy.run.logger import read_metrics

DOC = Path(__file__).parents[1] / "docs" / "new-algorithm.md"


@pytest.fixture
def randomwalk(monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), re.S)
    ns: dict = {}
    exec(compile(blocks[0] + "\n" + blocks[1], str(DOC), "exec"), ns)  # config.py + loop.py of the doc
    entry_src = re.sub(r"^from primacy\.randomwalk.*$", "", blocks[2], flags=re.M)  # the package is the doc's
    exec(compile(entry_src, str(DOC), "exec"), ns)
    entry = ns["RANDOM_ENTRY"]
    import sys
    import types

    module = types.ModuleType("primacy_doc_randomwalk")
    module.RandomRun = ns["RandomRun"]
    monkeypatch.setitem(sys.modules, "primacy_doc_randomwalk", module)
    entry = dataclasses.replace(entry, runner="primacy_doc_randomwalk:RandomRun")
    monkeypatch.setitem(algos.ALGORITHMS, entry.name, entry)
    return ns


def test_the_documented_algorithm_trains_and_resumes_exactly(randomwalk, tmp_path, monkeypatch):
    settings = ["env=Hopper-v5", "total_steps=600", "eval.every=100", "eval.episodes=1", "max_episode_steps=50",
                "run.checkpoint_every=200", "run.progress=false", "run.tensorboard=false"]
    [ref] = primacy.train("randomwalk", [*settings, f"run.dir={tmp_path / 'ref'}"])
    rows = read_metrics(ref / "metrics.csv")
    assert [int(r["env_step"]) for r in rows] == [100, 200, 300, 400, 500, 600] and int(rows[-1]["episodes"]) > 5

    real = randomwalk["RandomRun"].env_step

    def crash(self):
        if self.shell.step == 450:
            raise KeyboardInterrupt
        return real(self)

    monkeypatch.setattr(randomwalk["RandomRun"], "env_step", crash)
    with pytest.raises(KeyboardInterrupt):
        primacy.train("randomwalk", [*settings, f"run.dir={tmp_path / 'cut'}"])
    monkeypatch.setattr(randomwalk["RandomRun"], "env_step", real)
    primacy.resume(tmp_path / "cut")

    def strip(run_dir):
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(run_dir / "metrics.csv")]

    assert strip(tmp_path / "cut") == strip(ref)
    assert (tmp_path / "cut" / "done.json").exists()
