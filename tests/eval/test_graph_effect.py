"""benchmarks/graph_effect.py on the shipped RFSG checkpoint, one val easy episode cut to one step:
the |F_env| / |F_backbone| ratio it reports is the one computed here by hand (Eq. 15 from the
reference modules on the episode's first observation), and graph_zero really zeroes F_env."""

import dataclasses
import importlib.util
from pathlib import Path

import numpy as np
import torch

REPO = Path(__file__).resolve().parents[2]
CHECKPOINT = REPO / "rfsg/data/checkpoints/rfsg_ppo_64_v3.pt"
spec = importlib.util.spec_from_file_location("graph_effect", REPO / "benchmarks" / "graph_effect.py")
graph_effect = importlib.util.module_from_spec(spec)
spec.loader.exec_module(graph_effect)


@torch.no_grad()
def first_step_by_hand(policy, cfg, ep, zero_graph: bool = False):
    """(F_backbone, F_env) at the compression input on ``ep``'s first observation: both ResNet9 streams,
    the fusions, H_graph from the scene graph's first step, and Eq. 15, F_env = gate(F_goal) * H_graph."""
    from rfsg.envs import make_vector_env
    from rfsg.eval.evaluate import run_config
    from rfsg.models.encoder import images_to_float
    from rfsg.rl.rollout import obs_to_torch

    envs = make_vector_env(run_config(cfg).env, 1, cfg.seed, detector_cfg=cfg.detector, episodes=[ep])
    try:
        obs = obs_to_torch(envs.reset(seed=cfg.seed)[0], "cpu")
    finally:
        envs.close()
    enc = policy.encoder.eval()
    res = enc.resolution
    u = enc.obs.stem(enc.normalizer.normalize(images_to_float(obs["rgb"], res, "rgb"), slice(0, 3)))
    g = enc.goal.stem(enc.normalizer.normalize(images_to_float(obs["imagegoal"], res, "imagegoal"), slice(3, 6)))
    for obs_stage, goal_stage, fusion in zip(enc.obs.stages, enc.goal.stages, enc.fusions):
        u, g = obs_stage(u), goal_stage(g)
        w1, t2 = fusion.goal_terms(g)
        u = fusion.apply_terms(u, w1, t2)
    state = {k: v for k, v in policy.initial_state(1, "cpu").items() if k != "rnn"}
    h_graph, _ = enc.scene_graph.step(obs, state, torch.zeros(1, 1))
    if zero_graph:
        h_graph = torch.zeros_like(h_graph)
    f_env = (enc.goal_gate(g) * h_graph[:, :, None, None]).expand(-1, -1, *u.shape[2:])
    if enc.scale_env and not zero_graph:  # model.graph_scale=backbone: F_env at u_4's RMS, by hand
        f_env = f_env * (rms(u) / rms(f_env))
    return u, f_env


def rms(x):
    return float(x.pow(2).mean().sqrt())


def test_reported_ratio_is_f_env_over_f_backbone_at_the_first_step(tmp_path, monkeypatch):
    from rfsg.eval.evaluate import select_episodes
    from rfsg.rl.checkpoint import load_policy

    monkeypatch.chdir(tmp_path)  # the script writes outputs/graph_effect/ in the working directory
    torch.set_num_threads(1)
    report = graph_effect.run(str(CHECKPOINT), "val", "easy", episodes=1, num_envs=1, max_steps=1)
    assert report["intact"]["n"] == report["graph_zero"]["n"] == 1
    f = report["f_env_over_f_backbone"]
    assert f["steps"] == 1

    policy, cfg = load_policy(CHECKPOINT, "cpu")
    ep = select_episodes(dataclasses.replace(cfg, eval=dataclasses.replace(cfg.eval, split="val", difficulty="easy",
                                                                           episodes=1)))[0]
    assert ep.episode_id == "v1_val_easy_0000"
    u, f_env = first_step_by_hand(policy, cfg, ep)
    want_rms = rms(f_env) / rms(u)
    want_norm = float(f_env.flatten().norm() / u.flatten().norm())
    assert want_rms > 0
    np.testing.assert_allclose(f["rms_ratio_mean"], want_rms, rtol=2e-3)
    np.testing.assert_allclose(f["norm_ratio_mean"], want_norm, rtol=2e-3)
    # F_env has 32 channels and F_backbone 256 at the same 2 x 2 positions
    np.testing.assert_allclose(want_norm, want_rms * np.sqrt(f_env.numel() / u.numel()), rtol=1e-5)
    # what the compression conv reads of each: its bias-free output from each input's channels alone
    w = policy.encoder.compression[0].weight
    read = rms(torch.nn.functional.conv2d(f_env, w[:, 256:], padding=1)) / rms(torch.nn.functional.conv2d(u, w[:, :256], padding=1))
    np.testing.assert_allclose(f["conv_read_ratio_mean"], read, rtol=2e-3)
    assert f["graph_scale"] == cfg.model.graph_scale
    # negative control: with H_graph zeroed, as model.graph_zero does, the ratio is 0, not the reported one
    u0, f_env0 = first_step_by_hand(policy, cfg, ep, zero_graph=True)
    assert rms(f_env0) == 0 and abs(f["rms_ratio_mean"] - rms(f_env0) / rms(u0)) > 0.5 * want_rms
