"""The report's single self-contained HTML page (figures inlined as base64 PNG)."""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

from primacy.report.load import RunData

__all__ = ["write_html"]

STYLE = """body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:14px}td,th{border:1px solid #ccc;padding:4px 8px}
th{background:#f3f3f3}.figs{display:flex;flex-wrap:wrap;gap:12px}.figs figure{margin:0;width:48%}
.figs img{width:100%}figcaption{font-size:13px;color:#555}code{background:#f3f3f3;padding:1px 4px}"""


def _md_table_to_html(md: str) -> str:
    """The Markdown produced by :mod:`primacy.report.tables` / aggregates, as HTML tables."""
    out, rows = [], []

    def flush() -> None:
        if rows:
            head, body = rows[0], rows[2:]
            out.append("<table><tr>" + "".join(f"<th>{c}</th>" for c in head) + "</tr>"
                       + "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>" for r in body) + "</table>")
            rows.clear()

    for line in md.splitlines():
        if line.startswith("|"):
            cells = [html.escape(c.strip()) for c in line.strip("|").split("|")]
            rows.append([re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", c) for c in cells])
        else:
            flush()
            if line.strip():
                out.append("<p>" + re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", html.escape(line)) + "</p>")
    flush()
    return "\n".join(out)


def write_html(path: Path, runs: list[RunData], figures: list[tuple[str, Path]], tables_md: str, agg_md: str,
               rule: str, resamples: int, measure: str = "eval return") -> Path:
    tasks = sorted({r.task for r in runs})
    settings = sorted({r.setting for r in runs})
    figs = "".join(
        f'<figure><img alt="{html.escape(t)}" src="data:image/png;base64,'
        f'{base64.b64encode(p.read_bytes()).decode()}"><figcaption>{html.escape(t)}</figcaption></figure>'
        for t, p in figures)
    body = f"""<h1>primacy report</h1>
<p>{len(runs)} runs, {len(settings)} settings, tasks: {html.escape(", ".join(tasks))}.</p>
<p><b>Final performance</b> = {html.escape(measure)}: {html.escape(rule)}. Each cell is the mean over
seeds with a 95% percentile bootstrap CI over seeds ({resamples} resamples). Curves: mean over seeds, shaded 95%
bootstrap band, at env steps every seed logged.</p>
<h2>Final performance</h2>{_md_table_to_html(tables_md)}
<h2>Aggregates</h2>{_md_table_to_html(agg_md) or "<p>(needs every setting on every task)</p>"}
<h2>Curves</h2><div class="figs">{figs}</div>"""
    path.write_text(f"<!doctype html><html><head><meta charset='utf-8'><title>primacy report</title>"
                    f"<style>{STYLE}</style></head><body>{body}</body></html>")
    return path
