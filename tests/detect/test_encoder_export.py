"""`rfsg encoder export` on a freshly built policy checkpoint."""

import torch

from rfsg.cli import main
from rfsg.config import config_to_dict, load_config
from rfsg.models import build_policy
from rfsg.models.scene_graph import load_node_encoder
from rfsg.rl.checkpoint import capture_rng, save_checkpoint


def test_export_writes_the_goal_stream_and_its_statistics(tmp_path, capsys):
    cfg = load_config(None, ["env.resolution=64", "device=cpu", "model.scene_graph=true"])
    torch.manual_seed(0)
    policy = build_policy(cfg, device="cpu")
    norm = policy.encoder.normalizer
    with torch.no_grad():  # statistics a trained policy would have, distinct per channel
        norm._mean.copy_(torch.arange(6.0).view_as(norm._mean))
        norm._var.copy_(torch.arange(1.0, 7.0).view_as(norm._var))
    ckpt = save_checkpoint({"model": policy.state_dict(), "config": config_to_dict(cfg), "optimizer": {},
                            "counters": {}, "rng": capture_rng(), "git_revision": "test"}, tmp_path / "ckpt", 1, 1)
    out = tmp_path / "enc" / "node_encoder.pt"
    assert main(["encoder", "export", "--from-checkpoint", str(ckpt), "--out", str(out)]) == 0
    assert f"model.node_encoder={out}" in capsys.readouterr().out

    data = torch.load(out, weights_only=True)
    assert data["format"] == "rfsg-node-encoder-v1" and data["source"] == str(ckpt.resolve())
    torch.testing.assert_close(data["mean"], torch.tensor([3.0, 4.0, 5.0]))  # the goal channels of [rgb; goal]
    torch.testing.assert_close(data["var"], torch.tensor([4.0, 5.0, 6.0]))
    encoder = load_node_encoder(out)
    goal = policy.encoder.goal.state_dict()
    for name, tensor in encoder.resnet.state_dict().items():
        torch.testing.assert_close(tensor, goal[name], msg=name)


def test_missing_checkpoint_says_how_to_make_one(tmp_path, capsys):
    assert main(["encoder", "export", "--from-checkpoint", str(tmp_path / "no.pt"), "--out", "x.pt"]) == 2
    assert "checkpoint not found" in capsys.readouterr().err
