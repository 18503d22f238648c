"""pretrain.trainable=supervision recalibrates a trained agent's STOP switch without moving its policy,
and env.stop_label_distance sets the STOP bit's radius."""

import math

import pytest
import torch

from rfsg.config import load_config
from rfsg.rl.checkpoint import load_checkpoint
from rfsg.rl.pretrain import pretrain
from tests.rl.test_pretrain_shared_view import TINY


def test_only_the_supervision_head_moves(tmp_path):
    base = [*TINY, "pretrain.eval_interval=4", "pretrain.checkpoint_interval=4", "pretrain.steps=4",
            f"pretrain.cache_dir={tmp_path / 'pairs'}"]
    first = load_checkpoint(pretrain(load_config(None, [*base, f"train.run_dir={tmp_path / 'a'}"])))
    again = load_config(None, [*base, f"train.run_dir={tmp_path / 'b'}", "pretrain.trainable=supervision",
                               f"train.init_from={tmp_path / 'a' / 'ckpt' / 'latest.pt'}", "train.init_keep_actions=true",
                               "train.init_reset_critic=false", "pretrain.lr=1e-2", "env.stop_label_distance=0.5"])
    second = load_checkpoint(pretrain(again))
    moved = sorted(k for k, v in first["model"].items() if not torch.equal(v, second["model"][k]))
    assert moved and all(k.startswith("supervision.") for k in moved), moved
    assert len(moved) == len([k for k in first["model"] if k.startswith("supervision.")])
    # negative control: the same run with everything trainable moves the encoder (and its input statistics)
    full = load_checkpoint(pretrain(load_config(None, [*base, f"train.run_dir={tmp_path / 'c'}", "pretrain.lr=1e-2",
                                                       f"train.init_from={tmp_path / 'a' / 'ckpt' / 'latest.pt'}",
                                                       "train.init_keep_actions=true", "train.init_reset_critic=false"])))
    changed = {k for k, v in first["model"].items() if not torch.equal(v, full["model"][k])}
    assert any(k.startswith("encoder.obs.") for k in changed) and any("normalizer" in k for k in changed)


@pytest.mark.parametrize("radius, inside", [(0.0, [1.0, 1.0, 0.0]), (0.5, [1.0, 0.0, 0.0])])
def test_stop_label_distance_sets_the_stop_bits_radius(radius, inside):
    from rfsg.envs.episodes import episode_set_path, load_episodes
    from rfsg.envs.imagenav import ImageNavEnv

    ep = load_episodes(episode_set_path("v1/val_easy"))[0]
    env = ImageNavEnv(split="val", resolution=16, seed=0, num_actions=4, detections=False, supervision=True,
                      stop_label_distance=radius)
    try:
        env.reset(seed=0, options={"episode": ep})
        gx, gz = ep.goal_xz
        bits = []
        for back in (0.3, 0.7, 1.3):  # behind the goal along its view, facing its way
            x, z = gx - back * math.cos(ep.goal_dir), gz + back * math.sin(ep.goal_dir)
            env.place_agent(x, z, ep.goal_dir)
            info = env._supervise({})
            assert info["goal_relative"][0] == pytest.approx(env.geodesic_distance())
            bits.append(float(info["goal_relative"][5]))
        assert bits == inside
    finally:
        env.close()
