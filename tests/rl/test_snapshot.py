"""Shipping snapshots: weights-only, fp16, loadable with weights_only=True, same actions as the source."""

import subprocess
import sys

import pytest
import torch

from rfsg.rl.checkpoint import load_policy
from tests.rl.helpers import TINY_RUN, python_env


@pytest.mark.slow
def test_snapshot_is_weights_only_and_acts_like_the_source(tmp_path):
    run = tmp_path / "run"
    cmd = [sys.executable, "-m", "rfsg", "train", *TINY_RUN, f"train.run_dir={run}", "train.total_frames=16",
           "model.fusion=film", "model.scene_graph=false", "model.distill=false"]
    done = subprocess.run(cmd, env=python_env(), capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stderr[-2000:]
    snap = tmp_path / "snap.pt"
    made = subprocess.run([sys.executable, "-m", "rfsg", "snapshot", str(run / "ckpt/latest.pt"), "--out", str(snap),
                           "--command", "rfsg train ..."], env=python_env(), capture_output=True, text=True)
    assert made.returncode == 0, made.stderr[-2000:]
    payload = torch.load(snap, weights_only=True)  # raises if anything but tensors and plain values is inside
    assert set(payload) == {"model", "config", "counters", "git_revision", "card"}
    assert payload["card"]["frames"] == 16 and payload["card"]["command"] == "rfsg train ..."
    stats = [k for k in payload["model"] if ".normalizer._" in k]
    assert stats and all(payload["model"][k].dtype == torch.float32 for k in stats)  # the count overflows fp16
    assert all(v.dtype == torch.float16 for k, v in payload["model"].items() if k not in stats and v.is_floating_point())
    # (no scene graph here: a node encoder would stay float32, see the next test)
    assert snap.stat().st_size < 0.6 * (run / "ckpt/latest.pt").stat().st_size
    a, _ = load_policy(run / "ckpt/latest.pt", "cpu")
    b, cfg = load_policy(snap, "cpu")
    g = torch.Generator().manual_seed(0)
    r = cfg.env.resolution
    obs = {"rgb": torch.randint(0, 256, (4, r, r, 3), dtype=torch.uint8, generator=g),
           "imagegoal": torch.randint(0, 256, (4, r, r, 3), dtype=torch.uint8, generator=g)}
    args = (obs, a.initial_state(4, "cpu"), torch.zeros(4, 1, dtype=torch.long), torch.zeros(4, 1))
    with torch.no_grad():
        la, lb = a.action_logits(*a._step(*args)[::2]), b.action_logits(*b._step(*args)[::2])
    assert torch.equal(la.argmax(-1), lb.argmax(-1))
    torch.testing.assert_close(la, lb, atol=2e-2, rtol=2e-2)  # fp16 rounding of the weights


def test_snapshot_keeps_the_frozen_node_encoder_in_float32(tmp_path):
    from rfsg.config import config_to_dict, load_config
    from rfsg.models import build_policy
    from rfsg.rl.checkpoint import capture_rng, save_checkpoint, save_snapshot

    cfg = load_config(None, ["env.resolution=64", "device=cpu", "model.scene_graph=true"])
    policy = build_policy(cfg, device="cpu")
    ckpt = save_checkpoint({"model": policy.state_dict(), "config": config_to_dict(cfg), "optimizer": {},
                            "counters": {}, "rng": capture_rng(), "git_revision": "test"}, tmp_path / "ckpt", 1, 1)
    model = torch.load(save_snapshot(ckpt, tmp_path / "snap.pt"), weights_only=True)["model"]
    node = [k for k in model if ".node_encoder." in k and model[k].is_floating_point()]
    assert any(k.endswith("feature_mean") for k in node) and any(".resnet." in k for k in node)
    assert all(model[k].dtype == torch.float32 for k in node)
    assert model["encoder.obs.stem.1.weight"].dtype == torch.float16


@pytest.mark.slow
def test_training_continues_from_a_snapshot(tmp_path):
    """--init-from a snapshot whose normaliser has counted more samples than fp16 can hold."""
    from rfsg.rl.checkpoint import atomic_save, save_snapshot

    run, cont = tmp_path / "run", tmp_path / "cont"
    base = [sys.executable, "-m", "rfsg", "train", *TINY_RUN, "model.fusion=film", "model.scene_graph=false",
            "model.distill=false", "train.total_frames=16", "train.algo=il"]
    done = subprocess.run([*base, f"train.run_dir={run}"], env=python_env(), capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stderr[-2000:]
    ckpt = torch.load(run / "ckpt/latest.pt", weights_only=False)
    ckpt["model"]["encoder.normalizer._count"] = torch.tensor(409600.0)
    atomic_save(ckpt, tmp_path / "big.pt")
    save_snapshot(tmp_path / "big.pt", tmp_path / "snap.pt")
    done = subprocess.run([*base, f"train.run_dir={cont}", f"train.init_from={tmp_path / 'snap.pt'}",
                           "train.init_keep_actions=true"], env=python_env(), capture_output=True, text=True,
                          timeout=240)
    assert done.returncode == 0, done.stderr[-2000:]
    after = torch.load(cont / "ckpt/latest.pt", weights_only=False)
    assert after["counters"]["skipped_updates"] == 0
    assert all(torch.isfinite(v).all() for v in after["model"].values() if v.is_floating_point())


def test_snapshot_sets_an_evaluation_setting_and_refuses_a_weight_setting(tmp_path):
    """--set model.stop_threshold=0.15 reaches the loaded policy; --set model.fusion=rfsg is refused, naming
    the keys it may set, and writes nothing."""
    from rfsg.config import ConfigError, config_to_dict, load_config
    from rfsg.models import build_policy
    from rfsg.rl.checkpoint import capture_rng, load_policy, save_checkpoint, save_snapshot

    cfg = load_config(None, ["env.resolution=64", "device=cpu", "model.fusion=film", "model.scene_graph=false",
                             "model.supervision=true", "model.stop_switch=true"])
    policy = build_policy(cfg, device="cpu")
    ckpt = save_checkpoint({"model": policy.state_dict(), "config": config_to_dict(cfg), "optimizer": {},
                            "counters": {}, "rng": capture_rng(), "git_revision": "test"}, tmp_path / "ckpt", 1, 1)
    snap = save_snapshot(ckpt, tmp_path / "snap.pt", settings=["model.stop_threshold=0.15"])
    loaded, loaded_cfg = load_policy(snap, "cpu")
    assert loaded_cfg.model.stop_threshold == 0.15 and loaded.stop_threshold == 0.15 and loaded.stop_switch
    assert cfg.model.stop_threshold == 0.5  # the source's own
    with pytest.raises(ConfigError, match="model.fusion would change what the weights mean.*model.stop_threshold"):
        save_snapshot(ckpt, tmp_path / "bad.pt", settings=["model.fusion=rfsg"])
    with pytest.raises(ConfigError, match="stop_threshold"):
        save_snapshot(ckpt, tmp_path / "bad.pt", settings=["model.stop_threshold=1.5"])
    assert not (tmp_path / "bad.pt").exists()
