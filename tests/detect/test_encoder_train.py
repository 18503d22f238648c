"""``rfsg encoder train``: the pair targets and InfoNCE against hand computations, a run that learns, the CLI."""

import math

import numpy as np
import pytest
import torch

from rfsg.detect.encoder_train import pair_targets, place_loss


def test_pair_targets_by_hand():
    # Scene 0: anchors 0 and 1 in room 0, anchor 2 in room 1; scene 1: anchor 3 in room 0.
    pa = torch.tensor([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 5.0, 0.0], [0.0, 0.0, 0.0]])
    pb = torch.tensor([[0.5, 0.0, 0.3], [3.0, 0.2, math.radians(60)], [0.0, 5.5, 2 * math.pi - 0.1], [0.1, 0.0, 0.0]])
    scene = torch.tensor([0, 0, 0, 1])
    ra, rb = torch.tensor([0, 0, 1, 0]), torch.tensor([0, 0, 1, 0])
    t = pair_targets(pa, pb, scene, ra, rb)
    expected = torch.tensor([
        [1, -1, 0, 0],   # partner 1: same room, 3 m away: left out; partner 2: other room; 3: other scene
        [-1, -1, 0, 0],  # its own partner is turned 60 degrees: not a positive of the evaluation
        [0, 0, 1, 0],    # -0.1 rad across the wrap-around is a small turn
        [0, 0, 0, 1],    # partner 0 is 0.1 m away, same room index, but another scene
    ])
    assert torch.equal(t, expected)


def test_place_loss_equals_a_per_row_computation():
    torch.manual_seed(0)
    fa, fb = torch.randn(5, 7), torch.randn(5, 7)
    targets = torch.tensor([[1, 0, -1, 0, 0], [0, 1, 0, 1, -1], [-1, -1, -1, -1, -1], [0, 0, 0, 1, 0],
                            [0, -1, 0, 0, 1]])
    tau = 0.2
    cos = torch.nn.functional.cosine_similarity(fa[:, None], fb[None], dim=-1) / tau
    terms = []
    for mat, tg in ((cos, targets), (cos.t(), targets.t())):
        for i in range(5):
            pos = [mat[i, j] for j in range(5) if tg[i, j] == 1]
            kept = [mat[i, j] for j in range(5) if tg[i, j] >= 0]
            if pos:
                terms.append(-torch.log(sum(torch.exp(p) for p in pos) / sum(torch.exp(k) for k in kept)))
    assert place_loss(fa, fb, targets, tau).item() == pytest.approx(torch.stack(terms).mean().item(), rel=1e-5)
    # A pair matched exactly, against orthogonal negatives, costs little; swapped, much.
    eye = torch.eye(3)
    diag = torch.tensor([[1, 0, 0], [0, 1, 0], [0, 0, 1]])
    assert place_loss(eye, eye, diag, 0.1) < 1e-3 < place_loss(eye, eye[[1, 2, 0]], diag, 0.1) - 5


def test_a_short_run_learns_to_tell_places_apart_and_writes_a_loadable_file(tmp_path):
    """Renders 6 train scenes (and 24 val pairs), trains 40 steps from random weights: the loss on the
    training views and their in-sample ROC-AUC both improve on the untrained encoder's, measured here."""
    from rfsg.detect.config import EncoderTrainConfig
    from rfsg.detect.encoder_eval import roc_auc
    from rfsg.detect.encoder_train import cached_views, init_resnet, train_node_encoder
    from rfsg.models.scene_graph import load_node_encoder

    cfg = EncoderTrainConfig(scenes=6, pairs_per_scene=8, steps=40, batch_scenes=6, pairs_per_batch_scene=8,
                             val_pairs=24, eval_interval=20, center_pairs=12, threads=1, lr=2e-3,
                             cache_dir=str(tmp_path / "cache"))
    views = cached_views(cfg, 64, "v1")
    assert views["images"].shape == (2, 48, 64, 64, 3) and len(list((tmp_path / "cache").glob("*.npz"))) == 1
    again = cached_views(cfg, 64, "v1")  # read back from the cache, not re-rendered
    assert np.array_equal(again["images"], views["images"]) and np.array_equal(again["poses"], views["poses"])

    def in_sample(encoder):
        feats = [encoder(torch.from_numpy(side)) for side in views["images"]]
        t = pair_targets(torch.from_numpy(views["poses"][0]), torch.from_numpy(views["poses"][1]),
                         torch.from_numpy(views["scene"]), torch.from_numpy(views["room"][0]),
                         torch.from_numpy(views["room"][1]))
        cos = torch.nn.functional.cosine_similarity(feats[0][:, None], feats[1][None], dim=-1)
        return roc_auc(cos[t == 1].numpy(), cos[t == 0].numpy()), place_loss(feats[0], feats[1], t, 0.1).item()

    from rfsg.models.scene_graph import NodeEncoder

    resnet, _, _ = init_resnet("", cfg.seed)
    flat = torch.from_numpy(views["images"].reshape(-1, 3)).float() / 255.0
    untrained = NodeEncoder(flat.mean(0), flat.var(0))
    untrained.resnet.load_state_dict(resnet.state_dict())
    untrained.center = False
    auc0, loss0 = in_sample(untrained)

    out = tmp_path / "enc.pt"
    report = train_node_encoder(cfg, str(out), resolution=64, version="v1", log=lambda *_: None)
    enc = load_node_encoder(out)
    assert enc.feature_mean.abs().sum() > 0 and enc.feature_scale.item() > 0
    enc.center = False
    auc1, loss1 = in_sample(enc)
    assert loss1 < loss0 - 0.3 and auc1 > auc0 + 0.02, (loss0, loss1, auc0, auc1)
    assert [c["step"] for c in report["curve"]] == [0, 20, 40] and (tmp_path / "enc.pt.json").is_file()
    assert all(0.0 <= c["val_auc"] <= 1.0 for c in report["curve"])


def test_bad_settings_name_the_key():
    from rfsg.config import ConfigError, load_config

    with pytest.raises(ConfigError, match="batch_scenes"):
        load_config(None, ["detector.encoder.batch_scenes=1"])
    with pytest.raises(ConfigError, match="temperature"):
        load_config(None, ["detector.encoder.temperature=0"])
