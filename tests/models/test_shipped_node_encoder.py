"""The shipped node encoder (rfsg/data/encoders/node_encoder_v1_64.pt) against the random encoder on the
same rendered v1 test pairs (rfsg.detect.encoder_eval: positives in one room < 1 m and 45 degrees
apart, negatives in different rooms): it loads by its package path from any directory, and it beats
the random encoder where it is better, the gap between the centred cosines of nearby views and of other
rooms, which is what the adjacency uses, while ranking the pairs no worse than it.

The reference is the random encoder (seed 0) standardised the way ``rfsg encoder export`` standardises
the shipped one (mean feature and RMS of train-split views), so that the gap it must beat is not just
the centring's. Measured at 64 px, seed 3: on this test's 400 pairs ROC-AUC shipped 0.874, random
standardised 0.872, random raw 0.866, and the gap of the mean cosines (positives minus negatives)
shipped 0.682, random standardised 0.356, random raw 0.019. On 1,000 pairs ROC-AUC shipped 0.853 and
random raw 0.858, paired bootstrap 95% interval of the difference [-0.028, 0.019]: **on ranking the
shipped encoder ties with the random one**, so a margin over the random AUC cannot be asserted.
"""

import numpy as np
import torch

from rfsg.detect.encoder_eval import pair_cosines, render_pairs, roc_auc
from rfsg.models.scene_graph import load_node_encoder, random_node_encoder

SHIPPED = "rfsg/data/encoders/node_encoder_v1_64.pt"
PAIRS = 400
GAP_MARGIN = 0.15
"""Least excess of the shipped gap over the reference's; the gaps' standard error at 400 pairs is ~0.02."""
AUC_MARGIN = 0.05
"""How far below the reference's AUC the shipped one may lie (a tie measured; SE of the difference ~0.02)."""


def standardised_random_encoder(seed: int = 0):
    """The random encoder with the feature mean and scale of 200 train-split views, as export computes them."""
    enc = random_node_encoder(seed)
    images, _, _ = render_pairs("train", 100, 64, seed=1, version="v1")
    with torch.no_grad():
        feats = enc.raw_features(torch.from_numpy(images.reshape(-1, 64, 64, 3))).float()
    enc.feature_mean.copy_(feats.mean(0))
    enc.feature_scale.fill_(float((feats - feats.mean(0)).pow(2).mean().sqrt()))
    enc.center = True
    return enc


def stats(encoder, images, labels) -> dict:
    cos = pair_cosines(encoder, images)
    pos, neg = cos[labels == 1], cos[labels == 0]
    return {"auc": roc_auc(pos, neg), "gap": float(pos.mean() - neg.mean()), "std": float(cos.std()), "cos": cos}


def beats(candidate: dict, reference: dict) -> bool:
    return candidate["gap"] > reference["gap"] + GAP_MARGIN and candidate["auc"] >= reference["auc"] - AUC_MARGIN


def test_shipped_node_encoder_beats_the_random_encoder_on_the_same_pairs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the relative package path resolves beside the package
    torch.set_num_threads(1)
    encoder = load_node_encoder(SHIPPED)
    assert encoder.center and encoder.feature_mean.abs().sum() > 0
    images, labels, _ = render_pairs("test", PAIRS, 64, seed=3, version="v1")
    assert labels.sum() == PAIRS // 2
    shipped = stats(encoder, images, labels)
    reference = stats(standardised_random_encoder(), images, labels)
    raw_random = stats(random_node_encoder(0), images, labels)
    assert beats(shipped, reference), (shipped["auc"], shipped["gap"], reference["auc"], reference["gap"])
    assert shipped["auc"] > 0.75 and shipped["std"] > 0.2
    # negative controls: the random node encoder, raw (as model.node_encoder: null builds it) or standardised
    assert not beats(raw_random, reference)
    assert not beats(reference, reference)
    encoder.center = False
    raw = pair_cosines(encoder, images)
    assert raw.min() > 0.99 and np.std(raw) < 0.01  # why the centring: raw cosines are all about 1


PLACE = "rfsg/data/encoders/node_place_v1_64.pt"
PLACE_AUC = 0.9
"""Issue 23's bar for a node encoder on the v1 test pairs. Measured on 2,000 pairs (seed 0,
docs/data/encoder_eval_place_v1_test_64.json): 0.992 centred and raw, against 0.870 for random weights."""


def test_place_trained_node_encoder_tells_places_apart():
    """rfsg encoder train's encoder (configs/encoder/node_place_v1_64.yaml) on the same 400 test pairs:
    ROC-AUC >= 0.9 where the random encoder, raw or standardised, stays below it (negative controls),
    and its centred cosines spread (the adjacency is not a constant matrix)."""
    torch.set_num_threads(1)
    encoder = load_node_encoder(PLACE)
    images, labels, _ = render_pairs("test", PAIRS, 64, seed=3, version="v1")
    place = stats(encoder, images, labels)
    assert place["auc"] >= PLACE_AUC and place["std"] > 0.2 and place["gap"] > 0.5, (place["auc"], place["gap"])
    for control in (random_node_encoder(0), standardised_random_encoder()):
        assert stats(control, images, labels)["auc"] < PLACE_AUC
