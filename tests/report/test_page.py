"""A results page computed from kept run files: `primacy page` redraws it, `--check` fails when it drifts, and
docs/results.md matches its committed run files."""

from pathlib import Path

import pytest
from test_report import _sweep  # the synthetic sweep of tests/report/test_report.py

from primacy.cli import main
from primacy.report.page import blocks, redraw_page, stale_blocks

ROOT = Path(__file__).parents[2]


def _page(tmp_path: Path) -> Path:
    _sweep(tmp_path / "results" / "toy")
    page = tmp_path / "docs" / "results.md"
    page.parent.mkdir()
    page.write_text("# Results\n\nProse stays.\n\n<!-- primacy:report results/toy last=3 -->\nold numbers\n"
                    "<!-- /primacy:report -->\n\nMore prose.\n")
    return page


def test_the_page_is_redrawn_from_its_run_files_and_check_fails_when_a_number_drifts(tmp_path, capsys):
    page = _page(tmp_path)
    assert stale_blocks(page) == ["results/toy"]
    assert redraw_page(page) == ["results/toy"]
    text = page.read_text()
    assert text.startswith("# Results\n\nProse stays.\n") and text.endswith("\n\nMore prose.\n")
    assert "610 [600–620] n=3: 600 / 610 / 620" in text and "old numbers" not in text
    assert "![Hopper-v5-return](figures/toy/Hopper-v5-return.png)" in text
    assert (page.parent / "figures" / "toy" / "Hopper-v5-return.png").stat().st_size > 1000
    assert stale_blocks(page) == []
    main(["page", str(page), "--check"])
    assert "matches its run files" in capsys.readouterr().out
    page.write_text(text.replace("610 [600–620]", "611 [600–620]", 1))  # a number edited by hand
    with pytest.raises(SystemExit) as exc:
        main(["page", str(page), "--check"])
    assert exc.value.code == 1 and "results/toy" in capsys.readouterr().err


def test_a_block_names_only_known_options_and_existing_run_files(tmp_path, capsys):
    page = _page(tmp_path)
    page.write_text(page.read_text().replace("last=3", "lats=3"))
    with pytest.raises(SystemExit) as exc:
        main(["page", str(page)])
    assert exc.value.code == 2 and "unknown option 'lats=3'" in capsys.readouterr().err
    page.write_text(page.read_text().replace("results/toy lats=3", "results/gone"))
    with pytest.raises(SystemExit) as exc:
        main(["page", str(page), "--check"])
    assert exc.value.code == 2 and "results/gone does not exist" in capsys.readouterr().err


def test_docs_results_md_matches_its_committed_run_files():
    """Every computed block of docs/results.md is what its kept run files under results/ give now."""
    page = ROOT / "docs" / "results.md"
    assert blocks(page.read_text()), "docs/results.md has no block computed from kept run files"
    assert stale_blocks(page) == []
