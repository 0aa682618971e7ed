"""The tables of docs/VALIDATION.md are exactly what docs/make_validation_tables.py
writes today (run ``python docs/make_validation_tables.py --write`` after a change
that moves them, and say so in the commit)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _script():
    # docs/ is not a package: load the script by path
    spec = importlib.util.spec_from_file_location("make_validation_tables", DOCS / "make_validation_tables.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def script():
    return _script()


@pytest.fixture(scope="module")
def generated(script):
    return script.tables()


@pytest.fixture(scope="module")
def doc():
    return (DOCS / "VALIDATION.md").read_text(encoding="utf-8")


def test_the_doc_holds_every_generated_table_as_written(script, generated, doc):
    lines = doc.split("\n")
    assert len(generated) == 2
    for table in generated:
        span = script.doc_table(doc, table)
        assert span is not None, f"table {table.splitlines()[0]!r} not in VALIDATION.md"
        assert "\n".join(lines[span[0]:span[1]]) == table
    assert script.stale(doc, generated) == []


def test_render_is_the_tables_separated_by_a_blank_line(script, generated):
    text = script.render(generated)
    assert text == generated[0] + "\n\n" + generated[1] + "\n"
    assert text.startswith("| variant | a_wz | a_wy | a_v |")


def test_a_changed_cell_is_found_and_write_restores_the_doc(script, generated, doc):
    """The check is not vacuous: one changed digit, a dropped row or a missing table
    is reported, and replacing the tables gives the committed doc back."""
    changed = doc.replace("| k_45_y | 103300 | 0.150, 0.056, 0.170 |", "| k_45_y | 103300 | 0.150, 0.057, 0.170 |")
    assert changed != doc
    assert script.stale(changed, generated) == [generated[1].splitlines()[0]]
    assert script.replace(changed, generated) == doc
    dropped = doc.replace(generated[0].splitlines()[-1] + "\n", "")
    assert script.stale(dropped, generated) == [generated[0].splitlines()[0]]
    assert script.replace(dropped, generated) == doc
    missing = doc.replace(generated[1].splitlines()[0], "| renamed header |")
    assert script.stale(missing, generated) == [generated[1].splitlines()[0]]
    with pytest.raises(ValueError, match="not found"):
        script.replace(missing, generated)
