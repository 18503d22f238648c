"""``rfsg encoder eval``: does a node encoder's cosine similarity tell nearby views from other rooms?

The scene graph's adjacency (Eq. 13) is the cosine similarity of node features, so the frozen node
encoder is only useful if that similarity says "same place". This measures it on rendered benchmark
frames: ROC-AUC of the cosine of F_Image (the encoder's average-pooled last stage) separating

- positives: two views in the same room, less than ``max_offset`` (1 m) apart and facing within
  ``max_turn`` (45 degrees) of each other;
- negatives: two views of the same apartment in different rooms, headings uniform.

Poses are drawn uniformly over free space (``FreeSpace.is_free``: clear of walls and objects by the
agent radius), the same number of positives and negatives per scene, scenes of the split in order.
AUC 0.5 is chance; the random encoder (``model.node_encoder: null``) is the baseline.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from rfsg.envs.scenes import SPLIT_SIZE, scene_of


def roc_auc(positives: np.ndarray, negatives: np.ndarray) -> float:
    """P(score of a random positive > score of a random negative), ties counting one half (Mann-Whitney U)."""
    pos, neg = np.asarray(positives, np.float64).ravel(), np.asarray(negatives, np.float64).ravel()
    if len(pos) == 0 or len(neg) == 0:
        raise ValueError("ROC-AUC needs at least one positive and one negative")
    scores = np.concatenate([pos, neg])
    order = np.argsort(scores, kind="stable")
    ranks = np.empty(len(scores))
    ranks[order] = np.arange(1, len(scores) + 1)
    # Tied scores share the mean of their ranks.
    uniq, inverse, counts = np.unique(scores, return_inverse=True, return_counts=True)
    if len(uniq) < len(scores):
        sums = np.zeros(len(uniq))
        np.add.at(sums, inverse, ranks)
        ranks = (sums / counts)[inverse]
    u = ranks[: len(pos)].sum() - len(pos) * (len(pos) + 1) / 2
    return float(u / (len(pos) * len(neg)))


def _free_pose(space, room, rng, tries=200):
    for _ in range(tries):
        x, z = rng.uniform(room.min_x, room.max_x), rng.uniform(room.min_z, room.max_z)
        if space.is_free(x, z):
            return x, z
    return None


Pose = tuple[float, float, float]


def scene_pairs(scene, space, n_pos: int, n_neg: int, rng: np.random.Generator, max_offset: float = 1.0,
                max_turn: float = math.radians(45)) -> list[tuple[Pose, Pose, int]]:
    """``[(pose_a, pose_b, label)]`` with poses ``(x, z, heading)``: ``n_pos`` positives, ``n_neg`` negatives."""
    rooms = scene.rooms
    out = []
    while sum(lab for *_, lab in out) < n_pos:
        room = rooms[int(rng.integers(len(rooms)))]
        a = _free_pose(space, room, rng)
        if a is None:
            continue
        for _ in range(200):
            d, phi = rng.uniform(0, max_offset), rng.uniform(0, 2 * math.pi)
            x, z = a[0] + d * math.cos(phi), a[1] + d * math.sin(phi)
            if math.hypot(x - a[0], z - a[1]) < max_offset and scene.room_index(x, z) == rooms.index(room) \
                    and space.is_free(x, z):
                theta = rng.uniform(0, 2 * math.pi)
                turn = rng.uniform(-max_turn, max_turn) * (1 - 1e-6)
                out.append(((a[0], a[1], theta), (x, z, theta + turn), 1))
                break
    negatives = 0
    while negatives < n_neg:
        i, j = rng.choice(len(rooms), size=2, replace=False)
        a, b = _free_pose(space, rooms[i], rng), _free_pose(space, rooms[j], rng)
        if a is None or b is None or scene.room_index(*a) == scene.room_index(*b):
            continue
        out.append(((a[0], a[1], rng.uniform(0, 2 * math.pi)), (b[0], b[1], rng.uniform(0, 2 * math.pi)), 0))
        negatives += 1
    return out


def multi_room_scenes(split: str, version: str, need: str):
    """The scenes of ``split`` with at least two rooms, in order; past the last, a ValueError naming ``need``."""
    for index in range(SPLIT_SIZE[split]):
        scene = scene_of(version, split, index)
        if len(scene.rooms) >= 2:
            yield scene
    raise ValueError(f"split {split} has too few multi-room scenes {need}")


def render_pairs(split: str, pairs: int, resolution: int = 128, seed: int = 0, per_scene: int = 20, version: str = "v1"):
    """Render ``pairs`` view pairs (half positives) of ``split``'s multi-room scenes of benchmark
    ``version``, ``per_scene`` per scene.

    -> (images (2, P, H, W, 3) uint8, labels (P,) int, metadata rows (scene_id, pose_a, pose_b))."""
    from rfsg.envs.imagenav import ImageNavEnv

    rng = np.random.default_rng(seed)
    env = ImageNavEnv(split=split, resolution=resolution, seed=seed, version=version, detections=False)
    a_imgs, b_imgs, labels, meta = [], [], [], []
    try:
        scenes = multi_room_scenes(split, version, f"for {pairs} pairs at {per_scene} per scene")
        while len(labels) < pairs:
            scene = next(scenes)
            env._load_scene(scene)
            want = min(per_scene, pairs - len(labels))
            n_pos = (want + 1) // 2
            for pa, pb, lab in scene_pairs(scene, env._space, n_pos, want - n_pos, rng):
                for pose, store in ((pa, a_imgs), (pb, b_imgs)):
                    env.agent.pos = np.array([pose[0], 0.0, pose[1]])
                    env.agent.dir = pose[2]
                    store.append(env.render_obs().copy())
                labels.append(lab)
                meta.append((scene.scene_id, pa, pb))
    finally:
        env.close()
    return np.stack([np.stack(a_imgs), np.stack(b_imgs)]), np.asarray(labels), meta


@torch.no_grad()
def pair_cosines(encoder, images: np.ndarray, batch: int = 128) -> np.ndarray:
    """Cosine similarity of the encoder's features of ``images[0][p]`` and ``images[1][p]`` -> (P,)."""
    encoder.eval()
    feats = []
    for side in images:
        chunks = [encoder(torch.from_numpy(side[i:i + batch])).float() for i in range(0, len(side), batch)]
        feats.append(torch.cat(chunks))
    return torch.nn.functional.cosine_similarity(feats[0], feats[1], dim=-1).numpy()


def load_encoder(path: str | None, seed: int = 0):
    """A node-encoder file (``rfsg encoder export``), or the seeded random encoder when ``path`` is None."""
    from rfsg.models.scene_graph import load_node_encoder, random_node_encoder

    return random_node_encoder(seed) if path is None else load_node_encoder(path)


def evaluate(encoders: dict, split: str = "test", pairs: int = 2000, resolution: int = 128, seed: int = 0,
             version: str = "v1") -> dict:
    """ROC-AUC of every ``{name: NodeEncoder}`` on the same rendered pairs."""
    images, labels, _ = render_pairs(split, pairs, resolution, seed, version=version)
    report = {"split": split, "version": version, "pairs": int(len(labels)), "positives": int(labels.sum()),
              "resolution": resolution,
              "seed": seed, "encoders": {}}
    for name, enc in encoders.items():
        cos = pair_cosines(enc, images)
        report["encoders"][name] = {
            "auc": roc_auc(cos[labels == 1], cos[labels == 0]),
            "cos_positive_mean": float(cos[labels == 1].mean()),
            "cos_negative_mean": float(cos[labels == 0].mean()),
            "cos_std": float(cos.std()),
        }
    return report
