"""``rfsg encoder eval``: the ROC-AUC against hand counts, the pair geometry, the CLI on node-encoder files."""

import itertools
import json
import math

import numpy as np
import pytest
import torch

from rfsg.detect.encoder_eval import roc_auc, scene_pairs


def test_roc_auc_by_hand_and_against_all_pairs():
    # Positives 0.9 and 0.8 beat all three negatives (3 + 3); 0.4 beats 0.1, ties 0.4 (1 + 0.5): 7.5 / 9.
    assert roc_auc([0.9, 0.8, 0.4], [0.5, 0.4, 0.1]) == pytest.approx(7.5 / 9)
    rng = np.random.default_rng(0)
    pos, neg = rng.integers(0, 6, 40) / 5, rng.integers(0, 5, 30) / 5  # many ties
    brute = np.mean([1.0 if p > n else 0.5 if p == n else 0.0 for p, n in itertools.product(pos, neg)])
    assert roc_auc(pos, neg) == pytest.approx(brute)
    assert roc_auc([1.0], [0.0]) == 1.0 and roc_auc([0.0], [1.0]) == 0.0
    with pytest.raises(ValueError):
        roc_auc([], [0.5])


def test_pairs_are_nearby_same_room_views_or_views_of_different_rooms():
    from rfsg.envs.geodesic import FreeSpace
    from rfsg.envs.scenes import make_scene

    scene = next(s for s in (make_scene("test", i) for i in range(20)) if len(s.rooms) >= 3)
    space = FreeSpace(scene, 0.1, 0.1)
    pairs = scene_pairs(scene, space, 60, 40, np.random.default_rng(1))
    labels = [lab for *_, lab in pairs]
    assert labels.count(1) == 60 and labels.count(0) == 40
    for a, b, lab in pairs:
        assert space.is_free(a[0], a[1]) and space.is_free(b[0], b[1])
        ra, rb = scene.room_index(a[0], a[1]), scene.room_index(b[0], b[1])
        if lab:
            turn = abs((b[2] - a[2] + math.pi) % (2 * math.pi) - math.pi)
            assert math.hypot(b[0] - a[0], b[1] - a[1]) < 1.0 and turn < math.radians(45) and ra == rb
        else:
            assert ra != rb and ra >= 0 and rb >= 0


def _write_encoder(path, seed):
    from rfsg.models.scene_graph import NODE_ENCODER_FORMAT, random_node_encoder

    enc = random_node_encoder(seed)
    torch.save({"format": NODE_ENCODER_FORMAT, "state_dict": enc.resnet.state_dict(), "mean": enc.mean.view(-1),
                "var": enc.var.view(-1), "source": f"random seed {seed}"}, path)


def test_cli_reads_node_encoder_files_and_reports_the_random_baseline(tmp_path, capsys):
    from rfsg.cli import main

    _write_encoder(tmp_path / "same.pt", 0)
    _write_encoder(tmp_path / "other.pt", 1)
    out = tmp_path / "auc.json"
    rc = main(["encoder", "eval", str(tmp_path / "same.pt"), str(tmp_path / "other.pt"), "--pairs", "24",
               "--resolution", "64", "--json", str(out)])
    assert rc == 0
    report = json.loads(out.read_text())
    assert report["pairs"] == 24 and report["positives"] == 12
    rows = report["encoders"]
    random_row, same, other = rows["random (seed 0)"], rows[str(tmp_path / "same.pt")], rows[str(tmp_path / "other.pt")]
    assert same == pytest.approx(random_row)  # the file holds the seed-0 random encoder's weights
    assert other["cos_positive_mean"] != pytest.approx(random_row["cos_positive_mean"])
    assert all(0.0 <= r["auc"] <= 1.0 and r["cos_positive_mean"] <= 1.0 for r in rows.values())
    assert "ROC-AUC" in capsys.readouterr().out
