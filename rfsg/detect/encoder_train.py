"""``rfsg encoder train``: a node encoder whose cosine similarity says "same place" (issue 23, item 2).

The scene graph's adjacency (Eq. 13) is the cosine of frozen node features, and ``rfsg encoder eval``
measures how well that cosine tells nearby views (same room, < 1 m, < 45 degrees) from views of other
rooms. A policy's goal stream is never trained for that (ROC-AUC 0.88 against 0.87 for random weights,
docs/results.md), so this trains the ResNet9 for it directly, on renders of the train split:

- **views**: per scene, ``pairs_per_scene`` pairs (anchor, partner) drawn as the evaluation's positives
  (``scene_pairs``), rendered once into a cache;
- **loss**: InfoNCE over a batch of pairs from ``batch_scenes`` scenes (so that most negatives are other
  rooms of the same apartment, the evaluation's negatives) on the cosine of F_Image, the GAP of the last
  stage that the graph reads. For anchor i every partner j is a positive if it lies < 1 m and < 45
  degrees from it in the same scene, a negative if it lies in another room or scene, and left out
  otherwise (the same room, further or turned away: neither class of the evaluation);
- **held out**: ``rfsg encoder eval``'s ROC-AUC on ``val`` pairs every ``eval_interval`` steps.

The result is a node-encoder file (``rfsg.models.scene_graph``, format ``rfsg-node-encoder-v1``) with the
input statistics of the training views and the feature mean and scale of ``model.node_center``.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from rfsg.detect.config import EncoderTrainConfig
from rfsg.detect.encoder_eval import multi_room_scenes, render_pairs, roc_auc, scene_pairs
from rfsg.models.resnet import ResNet9
from rfsg.models.scene_graph import image_features, save_node_encoder


def render_views(split: str, scenes: int, pairs_per_scene: int, resolution: int, seed: int, version: str) -> dict:
    """Anchor/partner views of the first ``scenes`` multi-room scenes of ``split``.

    -> ``{"images": (2, P, H, W, 3) uint8, "poses": (2, P, 3) (x, z, heading), "scene": (P,), "room": (2, P)}``."""
    from rfsg.envs.imagenav import ImageNavEnv

    rng = np.random.default_rng(seed)
    env = ImageNavEnv(split=split, resolution=resolution, seed=seed, version=version, detections=False)
    images, poses, scene_ids, rooms = [[], []], [[], []], [], [[], []]
    try:
        found = multi_room_scenes(split, version, f"for {scenes} scenes")
        for s in range(scenes):
            scene = next(found)
            env._load_scene(scene)
            for pair in scene_pairs(scene, env._space, pairs_per_scene, 0, rng):
                for side in (0, 1):
                    x, z, heading = pair[side]
                    env.agent.pos = np.array([x, 0.0, z])
                    env.agent.dir = heading
                    images[side].append(env.render_obs().copy())
                    poses[side].append((x, z, heading))
                    rooms[side].append(scene.room_index(x, z))
                scene_ids.append(s)
    finally:
        env.close()
    return {"images": np.stack([np.stack(s) for s in images]), "poses": np.asarray(poses, np.float32),
            "scene": np.asarray(scene_ids), "room": np.asarray(rooms)}


def cached_views(cfg: EncoderTrainConfig, resolution: int, version: str) -> dict:
    """:func:`render_views` for ``cfg``, kept under ``cfg.cache_dir`` by a hash of what decides the renders."""
    recipe = {"split": "train", "scenes": cfg.scenes, "pairs_per_scene": cfg.pairs_per_scene,
              "resolution": resolution, "seed": cfg.seed, "version": version}
    key = hashlib.sha1(json.dumps(recipe, sort_keys=True).encode()).hexdigest()[:12]
    path = Path(cfg.cache_dir) / f"views_{key}.npz" if cfg.cache_dir else None
    if path is not None and path.is_file():
        with np.load(path) as f:
            return {k: f[k] for k in f.files}
    views = render_views("train", cfg.scenes, cfg.pairs_per_scene, resolution, cfg.seed, version)
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp.npz")
        np.savez(tmp, **views)
        tmp.replace(path)
    return views


def pair_targets(poses_a: torch.Tensor, poses_b: torch.Tensor, scene: torch.Tensor, room_a: torch.Tensor,
                 room_b: torch.Tensor, max_offset: float = 1.0, max_turn: float = math.radians(45)) -> torch.Tensor:
    """(N, N) int: 1 where partner j is the same place as anchor i (same scene, < ``max_offset`` m and
    < ``max_turn`` apart), 0 where it lies in another room or scene, -1 where it is neither (left out)."""
    same_scene = scene[:, None] == scene[None, :]
    dist = torch.cdist(poses_a[:, :2], poses_b[:, :2])
    turn = torch.remainder(poses_b[None, :, 2] - poses_a[:, None, 2] + math.pi, 2 * math.pi) - math.pi
    near = same_scene & (dist < max_offset) & (turn.abs() < max_turn)
    other = ~same_scene | (room_a[:, None] != room_b[None, :])
    out = torch.full(near.shape, -1, dtype=torch.long)
    out[other] = 0
    out[near] = 1
    return out


def place_loss(feat_a: torch.Tensor, feat_b: torch.Tensor, targets: torch.Tensor, temperature: float) -> torch.Tensor:
    """InfoNCE over partners for each anchor, both ways: -log of the softmax mass on the positives among
    positives and negatives, on cosines / ``temperature``; left-out partners take no part."""
    za, zb = F.normalize(feat_a, dim=-1), F.normalize(feat_b, dim=-1)
    logits = za @ zb.t() / temperature
    losses = []
    for lg, tg in ((logits, targets), (logits.t(), targets.t())):
        keep = tg >= 0
        masked = lg.masked_fill(~keep, float("-inf"))
        pos = lg.masked_fill(tg != 1, float("-inf"))
        rows = (tg == 1).any(1)
        losses.append((torch.logsumexp(masked, 1) - torch.logsumexp(pos, 1))[rows])
    return torch.cat(losses).mean()


def _shift(images: torch.Tensor, pixels: int, gen: torch.Generator) -> torch.Tensor:
    """Random translations of up to ``pixels`` (edge-padded), one per image."""
    if pixels <= 0:
        return images
    b, h, w, _ = images.shape
    padded = F.pad(images.permute(0, 3, 1, 2).float(), (pixels,) * 4, mode="replicate")
    dy, dx = (torch.randint(0, 2 * pixels + 1, (2, b), generator=gen))
    out = torch.stack([padded[i, :, dy[i]:dy[i] + h, dx[i]:dx[i] + w] for i in range(b)])
    return out.permute(0, 2, 3, 1).round().to(torch.uint8)


def init_resnet(init_from: str, seed: int) -> tuple[ResNet9, torch.Tensor | None, torch.Tensor | None]:
    """The ResNet9 to train: seeded random weights, a node-encoder file's, or a policy checkpoint's goal
    stream; with the input statistics that came with them (None for random weights)."""
    if not init_from:
        torch.manual_seed(seed)
        return ResNet9(3), None, None
    from rfsg.models.scene_graph import load_node_encoder

    try:
        enc = load_node_encoder(init_from)
    except ValueError:
        from rfsg.rl.checkpoint import load_policy

        policy, _ = load_policy(init_from, device="cpu")
        goal = slice(3, 6)
        resnet = ResNet9(3)
        resnet.load_state_dict(policy.encoder.goal.state_dict())
        norm = policy.encoder.normalizer
        return resnet, norm._mean.detach().view(-1)[goal].clone(), norm._var.detach().view(-1)[goal].clone()
    resnet = ResNet9(3)
    resnet.load_state_dict(enc.resnet.state_dict())
    return resnet, enc.mean.view(-1).clone(), enc.var.view(-1).clone()


def val_auc(resnet: ResNet9, mean: torch.Tensor, var: torch.Tensor, images: np.ndarray, labels: np.ndarray) -> float:
    """``rfsg encoder eval``'s ROC-AUC (raw features) on pre-rendered pairs."""
    was = resnet.training
    resnet.eval()
    with torch.no_grad():
        feats = [torch.cat([image_features(resnet, torch.from_numpy(side[i:i + 256]), mean, var)
                            for i in range(0, len(side), 256)]) for side in images]
    resnet.train(was)
    cos = F.cosine_similarity(feats[0], feats[1], dim=-1).numpy()
    return roc_auc(cos[labels == 1], cos[labels == 0])


def train_node_encoder(cfg: EncoderTrainConfig, out: str, resolution: int = 64, version: str = "v1",
                       log=print) -> dict:
    """Train, write the node-encoder file ``out`` atomically, and return the report (also ``out``.json)."""
    cfg.validate()
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    t0 = time.time()
    views = cached_views(cfg, resolution, version)
    n = views["images"].shape[1]
    log(f"{n} view pairs of {cfg.scenes} train scenes at {resolution} px ({time.time() - t0:.0f} s)")
    val_images, val_labels, _ = render_pairs("val", cfg.val_pairs, resolution, seed=cfg.seed, version=version)
    resnet, mean, var = init_resnet(cfg.init_from, cfg.seed)
    if mean is None:
        flat = torch.from_numpy(views["images"].reshape(-1, 3)).float() / 255.0
        mean, var = flat.mean(0), flat.var(0)
    mean4, var4 = mean.view(1, 3, 1, 1), var.view(1, 3, 1, 1)
    opt = torch.optim.Adam(resnet.parameters(), lr=cfg.lr)
    gen = torch.Generator().manual_seed(cfg.seed)
    scene = torch.from_numpy(views["scene"])
    by_scene = [torch.nonzero(scene == s).view(-1) for s in torch.unique(scene)]
    images = torch.from_numpy(views["images"])
    poses = torch.from_numpy(views["poses"])
    rooms = torch.from_numpy(views["room"])
    curve = [{"step": 0, "samples": 0, "wall_s": time.time() - t0, "val_auc": val_auc(resnet, mean4, var4, val_images, val_labels)}]
    log(f"step 0: val ROC-AUC {curve[-1]['val_auc']:.3f}")
    resnet.train()
    for step in range(1, cfg.steps + 1):
        for g in opt.param_groups:
            g["lr"] = cfg.lr * 0.5 * (1 + math.cos(math.pi * (step - 1) / cfg.steps))
        pick = torch.randperm(len(by_scene), generator=gen)[: cfg.batch_scenes]
        idx = torch.cat([by_scene[s][torch.randperm(len(by_scene[s]), generator=gen)[: cfg.pairs_per_batch_scene]]
                         for s in pick.tolist()])
        targets = pair_targets(poses[0, idx], poses[1, idx], scene[idx], rooms[0, idx], rooms[1, idx])
        fa = image_features(resnet, _shift(images[0, idx], cfg.augment_shift, gen), mean4, var4)
        fb = image_features(resnet, _shift(images[1, idx], cfg.augment_shift, gen), mean4, var4)
        loss = place_loss(fa, fb, targets, cfg.temperature)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        if step % cfg.eval_interval == 0 or step == cfg.steps:
            auc = val_auc(resnet, mean4, var4, val_images, val_labels)
            curve.append({"step": step, "samples": step * 2 * len(idx), "wall_s": time.time() - t0,
                          "loss": loss.item(), "val_auc": auc})
            log(f"step {step}: loss {loss.item():.3f}, val ROC-AUC {auc:.3f} ({time.time() - t0:.0f} s)")
    resnet.eval()
    frames = torch.from_numpy(views["images"][:, : cfg.center_pairs].reshape(-1, *views["images"].shape[2:]))
    save_node_encoder(resnet.state_dict(), mean, var, out, frames=frames,
                      source=f"rfsg encoder train ({json.dumps(cfg.__dict__, sort_keys=True)})")
    report = {"out": str(out), "resolution": resolution, "version": version, "config": dict(cfg.__dict__),
              "pairs": int(n), "curve": curve, "wall_s": time.time() - t0}
    Path(str(out) + ".json").write_text(json.dumps(report, indent=2))
    return report
