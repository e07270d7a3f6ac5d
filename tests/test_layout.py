"""The generic layers (run/, drivers/sweep/, report/) name no algorithm and no algorithm's artifact."""

import re
from pathlib import Path

import pytest

import primacy
from primacy.algos import ALGORITHMS
from primacy.run.rundir import RunDir

ROOT = Path(primacy.__file__).parent
GENERIC = ("run", "drivers/sweep", "report")


def _artifacts() -> set[str]:
    """Every artifact a registry entry or a driver lists (``Algorithm.artifacts``)."""
    from primacy.api import programs

    return {name for entry in programs().values() for name in entry.artifact_names()}


def _patterns() -> list[re.Pattern]:
    names = {*ALGORITHMS, "mbpo", "sac", "dreamer", "autombpo"}
    out = [re.compile(rf"\b{re.escape(n)}\b" if len(n) <= 3 else re.escape(n), re.I) for n in sorted(names)]
    for name in sorted(_artifacts() | {"policy.pt", "replay.npz", "autombpo_decisions.json"}):
        # a file name anywhere, a folder name (a plain word) only as a string literal
        out.append(re.compile(re.escape(name) if "." in name else rf"[\"']{re.escape(name)}[\"']"))
    return out


@pytest.mark.parametrize("folder", GENERIC)
def test_generic_folders_name_no_algorithm_and_no_artifact(folder):
    patterns = _patterns()
    hits = []
    for path in sorted((ROOT / folder).rglob("*.py")):
        for i, line in enumerate(path.read_text().splitlines(), 1):
            hits += [f"{path.relative_to(ROOT)}:{i}: {p.pattern}" for p in patterns if p.search(line)]
    assert not hits, "\n".join(hits)


def test_each_artifact_file_name_is_spelled_once():
    """A declared artifact's file name appears as a string literal in exactly one file of the package
    (a folder's plain word, ``stages``, is also a config key's)."""
    sources = {p: p.read_text() for p in ROOT.rglob("*.py")}
    for name in sorted(n for n in _artifacts() if "." in n):
        where = [p.relative_to(ROOT) for p, text in sources.items()
                 if re.search(rf"[\"']{re.escape(name)}[\"']", text)]
        assert len(where) == 1, (name, where)


def test_the_declared_artifacts_are_those_a_new_run_dir_accepted_before():
    from primacy.api import program

    assert _artifacts() == {"policy.pt", "replay.npz", "autombpo_decisions.json", "controller.pt", "stages"}
    assert set(program("sac").artifact_names()) == {"policy.pt", "replay.npz"}
    assert program("probe").artifact_names() == [] and program("dreamer").artifact_names() == []
    assert RunDir.GENERIC == {"config.yaml", "meta.json", "metrics.csv", "reset_events.jsonl", "events",
                              "checkpoints", "learning_curve.png", "done.json", ".lock", "log.txt"}
