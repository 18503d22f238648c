"""rfsg.bench.docs.write_block: the one writer of generated blocks in the docs."""

import pytest

from rfsg.bench.docs import write_block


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
