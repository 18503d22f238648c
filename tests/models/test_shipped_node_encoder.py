"""The shipped node encoder (rfsg/data/encoders/node_encoder_v1_64.pt): it loads by its package path
from any directory, and on rendered v1 test views its centred cosines separate nearby views from other
rooms with a spread an adjacency can use (raw cosines of a trained encoder all round to 1)."""

import numpy as np
import torch

from rfsg.detect.encoder_eval import pair_cosines, render_pairs, roc_auc
from rfsg.models.scene_graph import load_node_encoder

SHIPPED = "rfsg/data/encoders/node_encoder_v1_64.pt"


def test_shipped_node_encoder_separates_nearby_views_with_centred_cosines(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the relative package path resolves beside the package
    torch.set_num_threads(1)
    encoder = load_node_encoder(SHIPPED)
    assert encoder.center and encoder.feature_mean.abs().sum() > 0
    images, labels, _ = render_pairs("test", 80, 64, seed=3, version="v1")
    cos = pair_cosines(encoder, images)
    pos, neg = cos[labels == 1], cos[labels == 0]
    assert roc_auc(pos, neg) > 0.75  # 0.871 on 2,000 pairs (docs/model.md)
    assert pos.mean() - neg.mean() > 0.3 and cos.std() > 0.2
    encoder.center = False
    raw = pair_cosines(encoder, images)
    assert raw.min() > 0.99 and np.std(raw) < 0.01  # why the centring: raw cosines are all about 1
