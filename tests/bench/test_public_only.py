"""`primacy/bench/` is built on public names only: no private import from primacy, no `._name` access."""

import ast
import re
from pathlib import Path

import pytest

import primacy

PACKAGE = Path(primacy.__file__).parent
BENCH = sorted((PACKAGE / "bench").glob("*.py"))
DOTTED_IN_TEXT = re.compile(r"(?<![\w.])primacy(?:\.\w+)+")
FROM_IN_TEXT = re.compile(r"from\s+(primacy[\w.]*)\s+import\s+([\w, ]+)")


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _imports(module: str, names: list[str], line: int) -> list[str]:
    """What is private in ``from module import names`` (or ``import module`` with no names)."""
    found = [f"line {line}: module {module}" for part in module.split(".") if _private(part)][:1]
    return found + [f"line {line}: {name} from {module}" for name in names if _private(name)]


def _texts(tree: ast.AST) -> list[tuple[int, str]]:
    """The text of each string constant and f-string (its literal parts joined), with its line."""
    joined = [n for n in ast.walk(tree) if isinstance(n, ast.JoinedStr)]
    parts = {id(v) for n in joined for v in n.values}
    out = [(n.lineno, "".join(v.value for v in n.values if isinstance(v, ast.Constant))) for n in joined]
    return out + [(n.lineno, n.value) for n in ast.walk(tree)
                  if isinstance(n, ast.Constant) and isinstance(n.value, str) and id(n) not in parts]


def violations(source: str) -> list[str]:
    """Every private name ``source`` imports from primacy (in code, or in code strings it runs in
    a subprocess) and every private attribute it touches (``x._name``, ``getattr(x, "_name")``)."""
    tree = ast.parse(source)
    out: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").split(".")[0] == "primacy"):
            out += _imports(node.module or ".", [a.name for a in node.names], node.lineno)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "primacy":
                    out += _imports(alias.name, [], node.lineno)
        elif isinstance(node, ast.Attribute) and _private(node.attr):
            out.append(f"line {node.lineno}: attribute .{node.attr}")
        elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
              and node.func.id in ("getattr", "setattr", "hasattr", "delattr") and len(node.args) > 1
              and isinstance(node.args[1], ast.Constant) and _private(str(node.args[1].value))):
            out.append(f"line {node.lineno}: {node.func.id}(..., {node.args[1].value!r})")
    for line, text in _texts(tree):
        for dotted in DOTTED_IN_TEXT.findall(text):
            out += _imports(dotted, [], line)
        for module, names in FROM_IN_TEXT.findall(text):
            out += _imports(module, [n.strip() for n in names.split(",") if n.strip()], line)
    return out


def test_the_checker_finds_each_kind_of_private_use():
    source = '''
from primacy.mbpo.dynamics import train_epoch, _split
from primacy.mbpo import _impl
from ._helpers import x
import primacy.mbpo._impl
y = run._shell.step
z = getattr(run, "_gen")
code = f"import json, primacy.bench.memory as b; from primacy.bench.loop import _hidden; print({1})"
ok = run.shell.__class__, torch.__version__
'''
    found = violations(source)
    assert len(found) == 7, found
    for needle in ("_split from", "_impl from", "module _helpers", "module primacy.mbpo._impl", "._shell",
                   "'_gen'", "_hidden from"):
        assert any(needle in f for f in found), (needle, found)


def test_the_benchmarks_live_in_the_bench_package_only():
    assert not list(PACKAGE.glob("bench*.py"))  # the old primacy/bench*.py modules are gone
    assert {p.stem for p in BENCH} >= {"__init__", "sac", "model", "loop", "eager", "memory", "dreamer", "seeds"}


@pytest.mark.parametrize("path", BENCH, ids=lambda p: p.name)
def test_bench_module_uses_public_names_only(path):
    assert violations(path.read_text()) == [], f"{path.name} uses private names"
