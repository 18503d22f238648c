"""benchmarks/test_count.py reads pytest's collection count and writes the README sentence."""

import importlib.util
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("test_count", REPO / "benchmarks" / "test_count.py")
test_count = importlib.util.module_from_spec(spec)
spec.loader.exec_module(test_count)


def test_collected_reads_both_forms_of_pytests_line():
    assert test_count.collected("a\nb\n\n598 tests collected in 9.1s\n") == 598
    assert test_count.collected("11/28 tests collected (17 deselected) in 2.0s") == 11
    assert test_count.collected("1 test collected in 0.1s") == 1
    with pytest.raises(ValueError, match="no test count"):
        test_count.collected("ERROR collecting tests/x.py")


def test_sentence_names_each_suite():
    text = test_count.sentence({"main": 600, "YOLO": 11, "habitat-lab": 23})
    assert text == "`make test` runs 600 tests in the main venv, 11 in the YOLO venv and 23 in the habitat-lab venv."


def test_the_count_of_a_real_collection():
    """This very file, collected by the main venv's pytest: its 3 tests."""
    assert test_count.count(".venv/bin/python", ["tests/eval/test_test_count.py"], {}) == 3
