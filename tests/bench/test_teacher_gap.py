"""benchmarks/teacher_gap.py: the KL between a student and its teacher, split into STOP and moves."""

import importlib.util
import math
from pathlib import Path

import pytest
import torch

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("teacher_gap", REPO / "benchmarks" / "teacher_gap.py")
gap = importlib.util.module_from_spec(spec)
spec.loader.exec_module(gap)


def test_the_stop_and_move_parts_add_up_to_the_kl():
    g = torch.Generator().manual_seed(0)
    student = torch.log_softmax(torch.randn(50, 4, generator=g) * 2, -1)
    teacher = torch.log_softmax(torch.randn(50, 4, generator=g) * 2, -1)
    r = gap.split_kl(student, teacher)
    assert r["kl"] > 0.05
    assert r["stop_kl"] + r["moves_kl"] == pytest.approx(r["kl"], rel=1e-5)
    same = gap.split_kl(teacher, teacher)
    assert same["kl"] == pytest.approx(0.0, abs=1e-6) and same["same_move"] == 1.0


def test_a_gap_in_the_moves_alone_is_counted_there_by_hand():
    teacher = torch.log(torch.tensor([[0.5, 0.25, 0.125, 0.125]]))
    student = torch.log(torch.tensor([[0.5, 0.125, 0.25, 0.125]]))  # same P(STOP), two moves swapped
    r = gap.split_kl(student, teacher)
    moves = 0.5 * math.log(2) + 0.25 * math.log(0.5)  # over the renormalised moves (0.5, 0.25, 0.25)
    assert r["stop_kl"] == pytest.approx(0.0, abs=1e-7)
    assert r["moves_kl"] == pytest.approx(0.5 * moves, rel=1e-5)
    assert r["same_move"] == 0.0
