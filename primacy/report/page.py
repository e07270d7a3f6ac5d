"""A results page whose tables and figures are computed from kept run files.

A page (``docs/results.md``) marks each computed part with a block::

    <!-- primacy:report results/premise last=24 -->
    ... (what the report of that directory gives: its tables, paired comparisons, figure links) ...
    <!-- /primacy:report -->

The first line names a sweep or run directory kept in the repository (its small files: ``config.yaml``,
``metrics.csv``, ``reset_events.jsonl``, ``done.json``, ``meta.json``; no checkpoints or buffers) and the
report's options (``last=K``: rows averaged into a run's score; ``partial``: unfinished runs too).
:func:`redraw_page` recomputes every block from those files, rewrites its text and draws its figures into
``figures/<name>/`` beside the page; :func:`stale_blocks` says which blocks the page holds that differ from
what their files give (what ``primacy page --check`` and the test of the page fail on).
"""

from __future__ import annotations

import re
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from primacy.report.build import write_report

__all__ = ["Block", "blocks", "redraw_page", "render_block", "stale_blocks"]

_BLOCK = re.compile(r"<!-- primacy:report (?P<head>[^>]*?) -->\n(?P<body>.*?)<!-- /primacy:report -->", re.S)


@dataclass(frozen=True)
class Block:
    """One computed part of a page: the directory it is computed from and the report's options."""

    source: str  # relative to the repository root (the page's parent's parent)
    last: int | None
    partial: bool
    body: str
    span: tuple[int, int]

    @property
    def name(self) -> str:
        """The folder of its figures under the page's ``figures/``."""
        return Path(self.source).name


def blocks(text: str) -> list[Block]:
    """The blocks of a page's text, in order (``ValueError`` on an option it does not know)."""
    out = []
    for m in _BLOCK.finditer(text):
        source, *options = m.group("head").split()
        last, partial = None, False
        for opt in options:
            if opt.startswith("last="):
                last = int(opt.removeprefix("last="))
            elif opt == "partial":
                partial = True
            else:
                raise ValueError(f"primacy:report {source}: unknown option {opt!r} (last=K, partial)")
        out.append(Block(source, last, partial, m.group("body"), m.span()))
    return out


def _root(page: Path) -> Path:
    return page.resolve().parent.parent


def render_block(block: Block, page: Path, figures: bool = True) -> str:
    """The text of ``block`` computed from its directory (figures drawn into ``figures/<name>/`` beside
    ``page`` when ``figures``)."""
    source = _root(page) / block.source
    if not source.exists():
        raise FileNotFoundError(f"{page}: {block.source} does not exist (its kept run files are missing)")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        write_report([source], out, last=block.last, partial=block.partial)
        parts = [(out / "tables.md").read_text().strip(), (out / "aggregates.md").read_text().strip()]
        pngs = sorted((out / "curves").glob("*.png"))
        if pngs:
            folder = page.parent / "figures" / block.name
            if figures:
                folder.mkdir(parents=True, exist_ok=True)
                for png in pngs:
                    shutil.copyfile(png, folder / png.name)
            rel = folder.relative_to(page.parent)
            parts.append("\n".join(f"![{png.stem}]({rel.as_posix()}/{png.name})" for png in pngs))
    return "\n\n".join(p for p in parts if p) + "\n"


def redraw_page(page: str | Path) -> list[str]:
    """Recompute every block of ``page`` from its kept run files, rewrite the page and draw the figures;
    returns the blocks' sources."""
    page = Path(page)
    text = page.read_text()
    found = blocks(text)
    for block in reversed(found):  # from the end, so earlier spans stay valid
        a, b = block.span
        head = text[a: text.index("\n", a) + 1]
        text = text[:a] + head + render_block(block, page) + "<!-- /primacy:report -->" + text[b:]
    page.write_text(text)
    return [b.source for b in found]


def stale_blocks(page: str | Path) -> list[str]:
    """The sources of the blocks of ``page`` whose text differs from what their run files give now."""
    page = Path(page)
    return [b.source for b in blocks(page.read_text()) if render_block(b, page, figures=False) != b.body]
