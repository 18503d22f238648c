"""`rfsg encoder export` on a freshly built policy checkpoint."""

import pytest
import torch

from rfsg.cli import main
from rfsg.config import config_to_dict, load_config
from rfsg.models import build_policy
from rfsg.detect.encoder_eval import render_pairs
from rfsg.models.scene_graph import load_node_encoder
from rfsg.rl.checkpoint import capture_rng, load_model_state, save_checkpoint


def _checkpoint(tmp_path):
    cfg = load_config(None, ["env.resolution=64", "device=cpu", "model.scene_graph=true", "env.version=v1"])
    torch.manual_seed(0)
    policy = build_policy(cfg, device="cpu")
    norm = policy.encoder.normalizer
    with torch.no_grad():  # statistics a trained policy would have, distinct per channel
        norm._mean.copy_(torch.arange(6.0).view_as(norm._mean))
        norm._var.copy_(torch.arange(1.0, 7.0).view_as(norm._var))
    ckpt = save_checkpoint({"model": policy.state_dict(), "config": config_to_dict(cfg), "optimizer": {},
                            "counters": {}, "rng": capture_rng(), "git_revision": "test"}, tmp_path / "ckpt", 1, 1)
    return policy, ckpt


def test_export_writes_the_goal_stream_and_its_statistics(tmp_path, capsys):
    policy, ckpt = _checkpoint(tmp_path)
    out = tmp_path / "enc" / "node_encoder.pt"
    assert main(["encoder", "export", "--from-checkpoint", str(ckpt), "--out", str(out), "--center-frames", "0"]) == 0
    assert f"model.node_encoder={out}" in capsys.readouterr().out

    data = torch.load(out, weights_only=True)
    assert data["format"] == "rfsg-node-encoder-v1" and data["source"] == str(ckpt.resolve())
    torch.testing.assert_close(data["mean"], torch.tensor([3.0, 4.0, 5.0]))  # the goal channels of [rgb; goal]
    torch.testing.assert_close(data["var"], torch.tensor([4.0, 5.0, 6.0]))
    encoder = load_node_encoder(out)
    goal = policy.encoder.goal.state_dict()
    for name, tensor in encoder.resnet.state_dict().items():
        torch.testing.assert_close(tensor, goal[name], msg=name)
    assert "feature_mean" not in data and not encoder.feature_mean.any()  # no centring asked: raw features


def test_export_stores_the_mean_feature_of_rendered_views_and_the_graph_subtracts_it(tmp_path, capsys):
    policy, ckpt = _checkpoint(tmp_path)
    out = tmp_path / "node_encoder.pt"
    assert main(["encoder", "export", "--from-checkpoint", str(ckpt), "--out", str(out), "--center-frames", "8"]) == 0
    assert "mean feature over 8 v1 train views at 64 px" in capsys.readouterr().out
    images, _, _ = render_pairs("train", 4, 64, seed=1, version="v1")  # the views the export rendered
    frames = torch.from_numpy(images.reshape(-1, 64, 64, 3))
    encoder = load_node_encoder(out)
    raw = encoder.raw_features(frames)
    scale = (raw - raw.mean(0)).pow(2).mean().sqrt()
    torch.testing.assert_close(encoder.feature_mean, raw.mean(0))
    torch.testing.assert_close(encoder.feature_scale, scale.view(1))
    standardised = encoder(frames)
    torch.testing.assert_close(standardised, (raw - raw.mean(0)) / scale)
    torch.testing.assert_close(standardised.mean(0), torch.zeros(256), atol=1e-4, rtol=0)
    assert standardised.pow(2).mean().sqrt() == pytest.approx(1.0, rel=1e-4)

    # model.node_center switches it off (Eq. 13 on raw features); a policy built either way keeps the mean.
    for center in (True, False):
        cfg = load_config(None, ["env.resolution=64", "device=cpu", "model.scene_graph=true",
                                 f"model.node_encoder={out}", f"model.node_center={str(center).lower()}"])
        node = build_policy(cfg, device="cpu").encoder.scene_graph.node_encoder
        torch.testing.assert_close(node(frames), (raw - raw.mean(0)) / scale if center else raw)


def test_a_checkpoint_from_before_the_mean_feature_loads_uncentred(tmp_path):
    policy, _ = _checkpoint(tmp_path)
    node = policy.encoder.scene_graph.node_encoder
    state = {k: v for k, v in policy.state_dict().items() if not k.endswith(("feature_mean", "feature_scale"))}
    assert len(state) == len(policy.state_dict()) - 2
    with torch.no_grad():
        node.feature_mean.fill_(3.0)
        node.feature_scale.fill_(5.0)
    load_model_state(policy, state)  # strict, with the legacy defaults
    assert not node.feature_mean.any() and node.feature_scale.item() == 1.0
    with pytest.raises(RuntimeError, match="feature_mean"):  # a plain strict load names the key
        policy.load_state_dict(state)


def test_odd_center_frames_is_a_clear_error(tmp_path, capsys):
    _, ckpt = _checkpoint(tmp_path)
    assert main(["encoder", "export", "--from-checkpoint", str(ckpt), "--out", str(tmp_path / "x.pt"),
                 "--center-frames", "7"]) == 2
    assert "--center-frames must be an even number" in capsys.readouterr().err


def test_missing_checkpoint_says_how_to_make_one(tmp_path, capsys):
    assert main(["encoder", "export", "--from-checkpoint", str(tmp_path / "no.pt"), "--out", "x.pt"]) == 2
    assert "checkpoint not found" in capsys.readouterr().err
