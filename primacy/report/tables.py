"""Final-performance tables as ``mean (lo, hi) n=N`` (the paper's ``mean(lo,hi)``, spaced, with n), best
bolded, with the paper's cell beside.

Every cell states its number of seeds. With fewer than :data:`~primacy.report.stats.FEW_SEEDS` it shows each
seed's value and their range instead of an interval (``report/stats.py``: why)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from primacy.report.stats import FEW_SEEDS

__all__ = ["Cell", "Table", "to_latex", "to_markdown"]


@dataclass
class Cell:
    mean: float
    lo: float
    hi: float
    seeds: int
    paper: dict | None = None  # the paper's cell for the same setting and task, if it has one
    best: bool = False
    fmt: str = ".0f"  # returns as integers; model errors as ".3g"
    values: tuple[float, ...] = ()  # each seed's value (shown below FEW_SEEDS seeds)

    def text(self) -> str:
        if math.isnan(self.mean):
            return "–"
        f = self.fmt
        if self.seeds == 1 and len(self.values) == 1:
            return f"{self.mean:{f}} n=1"  # one seed: no spread to show
        if self.seeds < FEW_SEEDS and self.values:
            each = " / ".join(f"{v:{f}}" for v in self.values)
            return f"{self.mean:{f}} [{min(self.values):{f}}–{max(self.values):{f}}] n={self.seeds}: {each}"
        return f"{self.mean:{f}} ({self.lo:{f}}, {self.hi:{f}}) n={self.seeds}"

    def paper_text(self) -> str:
        p = self.paper
        return f"{p['mean']:.0f}({p['lo']:.0f},{p['hi']:.0f})" if p else ""


@dataclass
class Table:
    """Rows = settings, columns = tasks."""

    title: str
    tasks: list[str]
    rows: dict[str, dict[str, Cell]]

    def mark_best(self, lowest: bool = False) -> None:
        """Bold the highest (with ``lowest``: the lowest, e.g. an error) mean of each task column."""
        for task in self.tasks:
            cells = [r[task] for r in self.rows.values() if task in r and not math.isnan(r[task].mean)]
            if cells:
                (min if lowest else max)(cells, key=lambda c: c.mean).best = True

    @property
    def has_paper(self) -> bool:
        return any(c.paper for r in self.rows.values() for c in r.values())


def to_markdown(t: Table) -> str:
    cols = [x for task in t.tasks for x in ([task, f"{task} (paper)"] if t.has_paper else [task])]
    lines = [f"**{t.title}**", "", "| setting | " + " | ".join(cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for label, row in t.rows.items():
        cells = []
        for task in t.tasks:
            c = row.get(task)
            cells.append("–" if c is None else (f"**{c.text()}**" if c.best else c.text()))
            if t.has_paper:
                cells.append(c.paper_text() if c else "")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _tex(s: str) -> str:
    return s.replace("_", r"\_").replace("%", r"\%").replace("&", r"\&").replace("×", r"$\times$")


def to_latex(t: Table) -> str:
    ncol = len(t.tasks) * (2 if t.has_paper else 1)
    head = " & ".join(_tex(x) for task in t.tasks for x in ([task, "paper"] if t.has_paper else [task]))
    lines = [r"\begin{table}", r"\centering", rf"\caption{{{_tex(t.title)}}}",
             r"\begin{tabular}{l " + "c " * ncol + "}", r"\toprule", f"Setting & {head} \\\\", r"\midrule"]
    for label, row in t.rows.items():
        cells = []
        for task in t.tasks:
            c = row.get(task)
            text = "--" if c is None else c.text()
            cells.append(rf"\textbf{{{text}}}" if c is not None and c.best else text)
            if t.has_paper:
                cells.append(c.paper_text() if c else "")
        lines.append(f"{_tex(label)} & " + " & ".join(cells) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}", r"\end{table}"]
    return "\n".join(lines) + "\n"
