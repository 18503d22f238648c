"""rfsg.bench.docs: write_block, the one writer of generated blocks in the docs, and labelled, the one
reader of the benchmarks' LABEL=VALUE rows."""

import pytest

from rfsg.bench.docs import labelled, write_block


def test_replaces_only_between_the_markers_and_is_idempotent(tmp_path):
    doc = tmp_path / "page.md"
    doc.write_text("intro\n<!-- a:x -->\nold\n<!-- /a -->\nmiddle <!-- b -->old<!-- /b --> end\n<!-- /a -->\n")
    write_block(doc, "<!-- a:x -->\n", "<!-- /a -->", "NEW \\1 $1\n")  # replacement text is taken literally
    write_block(doc, "<!-- b -->", "<!-- /b -->", "n")
    want = "intro\n<!-- a:x -->\nNEW \\1 $1\n<!-- /a -->\nmiddle <!-- b -->n<!-- /b --> end\n<!-- /a -->\n"
    assert doc.read_text() == want
    write_block(doc, "<!-- b -->", "<!-- /b -->", "n")
    assert doc.read_text() == want


def test_a_page_without_the_markers_names_them(tmp_path):
    doc = tmp_path / "page.md"
    doc.write_text("no markers here\n")
    with pytest.raises(SystemExit, match=r"page.md has no <!-- c:y --> \.\.\. <!-- /c --> block"):
        write_block(doc, "<!-- c:y -->\n", "<!-- /c -->", "x")
    assert doc.read_text() == "no markers here\n"


def test_labelled_splits_at_the_last_equals_sign_and_names_a_bad_row():
    assert labelled("FiLM, test=0.5=runs/a.json", "JSON") == ("FiLM, test=0.5", "runs/a.json")
    assert labelled("A=x,y", "JSON[,JSON...]") == ("A", "x,y")
    for bad in ("runs/a.json", "=runs/a.json", "A="):
        with pytest.raises(SystemExit, match=r"expected LABEL=JSON\[,JSON\.\.\.\]"):
            labelled(bad, "JSON[,JSON...]")
