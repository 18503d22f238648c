"""``rfsg pretrain``: goal-relative pretraining of the visual encoder on rendered view pairs.

An addition to the paper, for budgets far below its 5e8 frames. On two CPU cores the visual encoder
is what learns slowly (docs/training.md): DAgger sees about 100 correlated frames a second, each with
about one bit of label. Here the encoder (both ResNet9 streams and the goal fusion) and the
goal-relative head (``rfsg.models.supervision``) learn from independent (observation, goal) pairs,
NRNS-style "how far, which way, am I there" supervision (Hahn et al. 2021):

- per scene, ``goals_per_scene`` goal views are drawn as the episode sampler draws them (informative
  on v1), each with its geodesic distance field;
- observation views are drawn near each goal (half within the success distance, half out to
  ``near_radius``; half of them facing roughly the goal's way) and uniformly over free space, and every observation of a scene is paired with
  every goal of the scene: G x M labelled pairs from G + M renders;
- each pair is also labelled with the shortest-path expert's action from the observation pose, and
  the policy (GRU from a zero state, no previous action, actor) is trained to take it: the pair as
  the first step of an episode (``pretrain.action_coef``);
- a batch is ``batch_goals`` goals with ``obs_per_goal`` observations each, a ``stop_fraction`` of
  them within the success distance; the goal stream runs once per goal (``goal_index``).

The result is a checkpoint that ``rfsg train --init-from`` reads (``train.init_keep_actions=true``
keeps the actor and previous-action embedding too); the critic is not trained here.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
import yaml

from rfsg.envs.visibility import sees
from rfsg.errors import ConfigError
from rfsg.rl.fusion_fit import fusion_losses, freeze_all_but_fusions
from rfsg.rl.rollout_pairs import rollout_pairs
from rfsg.rl.view_pairs import COVIS_CELL, ViewPairs
from rfsg.models.supervision import STOP_SUCCESS, supervision_loss


LANDMARK_RANGE = (2.0, 4.0)
"""Geodesic metres of the ``pretrain.landmark_per_goal`` views that face the goal position from afar."""
RENDER_CHUNK = 25
"""Scenes per render task; each chunk has its own seed, so the views do not depend on the worker count."""
COVIS_COVER = 0.25
"""Share of a cell's pixels an object must cover to be that cell's object."""
COVIS_STAGE = 2
"""The stage (0-based) whose goal-guided map u_3 the co-visibility and depth heads read."""
DEPTH_MAX = 10.0
"""Depths beyond this (m) count as this much: the apartments are smaller, so only open sky would be."""


def cell_objects(ids: np.ndarray, cell: int = COVIS_CELL, cover: float = COVIS_COVER) -> np.ndarray:
    """(H, W) object ids (0 = no object) -> (H / cell, W / cell) uint8: the most frequent object id of each
    cell if it covers at least ``cover`` of it, else 0."""
    h, w = ids.shape
    blocks = ids.reshape(h // cell, cell, w // cell, cell).transpose(0, 2, 1, 3).reshape(-1, cell * cell)
    n = len(blocks)  # one bincount over all cells: cell i counts in bins 256 i .. 256 i + 255
    counts = np.bincount((blocks + 256 * np.arange(n)[:, None]).ravel(), minlength=256 * n).reshape(n, 256)
    counts[:, 0] = 0
    best = counts.argmax(1)
    best[counts.max(1) < cover * cell * cell] = 0
    return best.reshape(h // cell, w // cell).astype(np.uint8)


def cell_depth(depth: np.ndarray, cell: int = COVIS_CELL) -> np.ndarray:
    """(H, W) depth in metres -> (H / cell, W / cell) float16: each cell's mean depth, clipped to DEPTH_MAX."""
    h, w = depth.shape
    d = np.minimum(depth, DEPTH_MAX).reshape(h // cell, cell, w // cell, cell).mean(axis=(1, 3))
    return d.astype(np.float16)


def render_view_pairs(cfg, split: str, num_scenes: int, seed: int, workers: int = 1) -> ViewPairs:
    """Render the views of the first ``num_scenes`` usable scenes of ``split`` (see the module doc),
    in chunks of RENDER_CHUNK scenes over ``workers`` processes."""
    from rfsg.envs.episodes import scene_indices

    ec = cfg.env
    indices = scene_indices(split, ec.num_scenes, ec.min_rooms, ec.max_rooms)
    if num_scenes > len(indices):
        raise ConfigError(f"split {split} has {len(indices)} usable scenes, fewer than the {num_scenes} asked for")
    tasks = [(cfg, split, indices[i:min(i + RENDER_CHUNK, num_scenes)], [seed, i // RENDER_CHUNK])
             for i in range(0, num_scenes, RENDER_CHUNK)]
    if workers <= 1 or len(tasks) == 1:
        return ViewPairs.concatenate([_render_chunk(*t) for t in tasks])
    import multiprocessing as mp

    with mp.get_context("spawn").Pool(workers) as pool:  # one GL context per process
        return ViewPairs.concatenate(pool.starmap(_render_chunk, tasks))


def _render_chunk(cfg, split: str, indices: list[int], seed) -> ViewPairs:
    from rfsg.envs.episodes import sample_episode
    from rfsg.envs.imagenav import ImageNavEnv
    from rfsg.envs.scenes import scene_of

    pc, ec = cfg.pretrain, cfg.env
    rng = np.random.default_rng(seed)
    env = ImageNavEnv(config=ec, split=split, supervision=False, detections=False)

    def render(x, z, heading):
        """-> (RGB, object ids, depth) of the view; the ids are the stencil pass the detections read."""
        env.agent.pos, env.agent.dir = np.array([x, 0.0, z]), heading
        rgb = env.render_obs().copy()
        return rgb, env.obs_fb.read_ids().copy(), env.view_depth()

    def expert(field_, goal_dir, x, z, heading):
        """The env's oracle_action at a pose with no visit history (the first step of an episode)."""
        env._field, env._visits, env._goal_dir = field_, {}, goal_dir
        env.agent.pos, env.agent.dir = np.array([x, 0.0, z]), heading
        env._distance = field_.lookup(x, z)
        return env.oracle_action(ec.expert_stop_distance or None)

    obs, obs_pose, obs_start, goals, goal_pose, goal_scene = [], [], [0], [], [], []
    dist, action, dist_start, visible, obs_cells, goal_objects, obs_depth = [], [], [0], [], [], [], []
    try:
        for s, index in enumerate(indices):
            scene = scene_of(ec.version, split, index)
            env._load_scene(scene)
            scene_goals = []  # ((x, z, heading), distance field)
            for _ in range(pc.goals_per_scene):
                got = sample_episode(scene, env._space, rng, "", min_distance=ec.min_goal_distance,
                                     max_distance=ec.max_goal_distance, hfov=ec.hfov,
                                     min_view_depth=ec.goal_view_min_depth,
                                     goal_ok=env.goal_informative if ec.version == "v1" else None)
                if got is not None:
                    ep, field_ = got
                    scene_goals.append(((*ep.goal_xz, ep.goal_dir), field_))
            poses = []
            for (gx, gz, gdir), field_ in scene_goals:
                # half of them where STOP succeeds, half just beyond: the classifier's hard negatives
                inside = (pc.near_per_goal + 1) // 2
                for lo, hi, n in ((0.0, ec.success_distance, inside),
                                  (ec.success_distance, pc.near_radius, pc.near_per_goal - inside)):
                    near = field_.cells_within(lo, hi)
                    for x, z in near[rng.choice(len(near), min(n, len(near)), replace=False)]:
                        aligned = rng.random() < 0.5
                        heading = gdir + rng.uniform(-math.pi / 3, math.pi / 3) if aligned else rng.uniform(-math.pi, math.pi)
                        poses.append((x, z, heading))
                if pc.landmark_per_goal:  # the goal's landmark seen from afar: STOP's hard negatives
                    mid = field_.cells_within(*LANDMARK_RANGE)
                    for x, z in mid[rng.choice(len(mid), min(pc.landmark_per_goal, len(mid)), replace=False)]:
                        facing = math.atan2(-(gz - z), gx - x) + rng.uniform(-math.pi / 12, math.pi / 12)
                        poses.append((x, z, facing))
            free = env._space.centres[env._space.free]
            for x, z in free[rng.choice(len(free), pc.far_per_scene, replace=False)]:
                poses.append((x, z, rng.uniform(-math.pi, math.pi)))
            walls = scene.wall_segments()
            for p in poses:
                rgb, ids, depth = render(*p)
                obs.append(rgb)
                obs_cells.append(cell_objects(ids))
                obs_depth.append(cell_depth(depth))
            obs_pose += poses
            obs_start.append(len(obs))
            for pose, field_ in scene_goals:
                goal_pose.append(pose)
                goal_scene.append(s)
                rgb, ids, _ = render(*pose)
                goals.append(rgb)
                goal_objects.append(np.bincount(ids.ravel(), minlength=256) >= ec.det_min_pixels)
                goal_objects[-1][0] = False
                dist.append(np.array([field_.lookup(x, z) for x, z, _ in poses], np.float32))
                action.append(np.array([expert(field_, pose[2], *p) for p in poses], np.int8))
                visible.append(np.array([sees(walls, (x, z), h, np.array([pose[:2]]), ec.hfov)[0] for x, z, h in poses]))
                dist_start.append(dist_start[-1] + len(poses))
    finally:
        env.close()
    return ViewPairs(np.stack(obs), np.array(obs_pose, np.float32), np.array(obs_start), np.stack(goals),
                     np.array(goal_pose, np.float32), np.array(goal_scene), np.concatenate(dist), np.concatenate(action),
                     np.array(dist_start), np.concatenate(visible), np.stack(obs_cells), np.stack(goal_objects),
                     np.stack(obs_depth))


def sample_batch(pairs: ViewPairs, rng: np.random.Generator, batch_goals: int, obs_per_goal: int,
                 stop_fraction: float, success_distance: float, max_distance: float,
                 max_heading_error: float = math.pi, visible_fraction: float = 0.0, view_yaw: float = math.pi):
    """-> (goal ids (M,), observation rows (M * K,), goal_relative labels (M * K, 6), expert actions
    (M * K,)); goal i owns rows i*K:(i+1)*K. ``max_heading_error`` (rad): the STOP label's view match;
    ``visible_fraction``: share of the non-STOP picks drawn among the pairs that share a view
    (:meth:`ViewPairs.shares_view` with ``view_yaw``, rad)."""
    goal_ids = rng.integers(len(pairs.goals), size=batch_goals)
    rows, labels, actions = [], [], []
    for g in goal_ids:
        d = pairs.distances(g)
        reachable = np.flatnonzero(np.isfinite(d) & (d <= max_distance))
        near = np.flatnonzero(d < success_distance)
        pick = reachable[rng.integers(len(reachable), size=obs_per_goal)]
        stop = np.zeros(obs_per_goal, bool)
        if len(near):
            stop = rng.random(obs_per_goal) < stop_fraction
            pick[stop] = near[rng.integers(len(near), size=int(stop.sum()))]
        if visible_fraction > 0:
            seen = np.flatnonzero(pairs.shares_view(g, view_yaw) & np.isfinite(d) & (d <= max_distance))
            take = ~stop & (rng.random(obs_per_goal) < visible_fraction)
            if len(seen):
                pick[take] = seen[rng.integers(len(seen), size=int(take.sum()))]
        r = pick + pairs.obs_start[pairs.goal_scene[g]]
        rows.append(r)
        labels.append(pairs.labels(g, r, success_distance, max_heading_error))
        actions.append(pairs.actions(g, r))
    return goal_ids, np.concatenate(rows), np.concatenate(labels), np.concatenate(actions)


def augment(rgb: torch.Tensor, generator: torch.Generator, shift: int, jitter: float) -> torch.Tensor:
    """uint8 (B, H, W, 3) images, each shifted by up to ``shift`` pixels (edges replicated) and scaled in
    brightness and per-channel gain by factors in [1 - jitter, 1 + jitter]; deterministic in ``generator``."""
    b, h, w, _ = rgb.shape
    x = rgb.permute(0, 3, 1, 2).float()
    if shift:
        x = F.pad(x, (shift, shift, shift, shift), mode="replicate")
        dy, dx = (torch.randint(0, 2 * shift + 1, (b,), generator=generator) for _ in range(2))
        rows = (dy[:, None] + torch.arange(h)[None]).to(x.device)  # (B, H)
        cols = (dx[:, None] + torch.arange(w)[None]).to(x.device)  # (B, W)
        x = x[torch.arange(b, device=x.device)[:, None, None, None], torch.arange(3, device=x.device)[None, :, None, None],
              rows[:, None, :, None], cols[:, None, None, :]]
    if jitter:
        gain = 1 + jitter * (2 * torch.rand(b, 1, 1, 1, generator=generator) - 1)
        gain = gain * (1 + jitter * (2 * torch.rand(b, 3, 1, 1, generator=generator) - 1))
        x = x * gain.to(x.device)
    return x.clamp(0, 255).round().to(torch.uint8).permute(0, 2, 3, 1).contiguous()


def pair_inputs(pairs: ViewPairs, goal_ids, rows, device, transform=None) -> tuple[dict, torch.Tensor]:
    """The observations of ``rows`` (mapped by ``transform``) and the M goal images of ``goal_ids``, with
    the goal of each row (``goal_index``, K rows per goal)."""
    rgb = torch.from_numpy(pairs.obs[rows])
    obs = {"rgb": (rgb if transform is None else transform(rgb)).to(device),
           "imagegoal": torch.from_numpy(pairs.goals[goal_ids]).to(device)}
    return obs, torch.arange(len(goal_ids), device=device).repeat_interleave(len(rows) // len(goal_ids))


def pair_predictions(policy, pairs: ViewPairs, goal_ids, rows, device, transform=None, heads=None):
    """Each pair as the first step of an episode (zero GRU state, no previous action), for goals
    ``goal_ids`` with K rows each -> (supervision head (M * K, 6), action logits (M * K, A), the
    policy's auxiliary loss or None, ``{name: output}`` of the training-only ``heads``
    (:func:`make_training_heads`): ``covis`` logits (M * K, C, C), ``inview`` logits (M * K,), ``depth``
    log-depths (M * K, C, C)).
    ``transform`` maps the observation images (not the goals)."""
    obs, goal_index = pair_inputs(pairs, goal_ids, rows, device, transform)
    state = policy.initial_state(len(rows), device)
    masks = torch.zeros(len(rows), 1, device=device)
    prev = torch.zeros(len(rows), 1, dtype=torch.long, device=device)
    with policy.encoder.capture_stages() as maps:
        x, aux, _, visual = policy._core_input(obs, state, prev, masks, policy.training, goal_index)
    out, _ = policy.core.step(x, state["rnn"], masks)
    extra = {}
    if heads is not None and "covis" in heads:
        extra["covis"] = heads["covis"](maps[COVIS_STAGE]).squeeze(1)
    if heads is not None and "inview" in heads:
        extra["inview"] = heads["inview"](visual).squeeze(-1)
    if heads is not None and "depth" in heads:
        extra["depth"] = heads["depth"](maps[COVIS_STAGE]).squeeze(1)
    return policy.supervision(visual), policy.action_logits(out, visual), aux, extra


def make_training_heads(pc, policy, device) -> torch.nn.ModuleDict:
    """The training-only heads that ``pc`` (``cfg.pretrain``) turns on, beside the policy's weights:

    - ``covis`` (``covis_coef``): a 1x1 conv on the stage's goal-guided map, per-cell co-visibility;
    - ``inview`` (``inview_coef``): a linear layer on the fused embedding that the supervision head
      reads, "is the goal position in view from here" (issue 22 item 4's in-view target);
    - ``depth`` (``depth_coef``): a 1x1 conv on the same map as ``covis``, the log of each cell's mean
      depth (issue 22 item 4's coarse depth target)."""
    from rfsg.models.resnet import STAGE_CHANNELS

    heads = torch.nn.ModuleDict()
    if pc.covis_coef:
        heads["covis"] = torch.nn.Conv2d(STAGE_CHANNELS[COVIS_STAGE], 1, 1)
    if pc.inview_coef:
        heads["inview"] = torch.nn.Linear(policy.supervision.mlp[0].in_features, 1)
    if pc.depth_coef:
        heads["depth"] = torch.nn.Conv2d(STAGE_CHANNELS[COVIS_STAGE], 1, 1)
    return heads.to(device)


AHEAD = math.radians(15.0)
"""Half a turn step: the goal position within this bearing counts as ahead (direction class 1)."""


def direction_class(forward: torch.Tensor, left: torch.Tensor) -> torch.Tensor:
    """Where the goal position lies in the agent frame: 0 left, 1 ahead (|bearing| <= AHEAD), 2 right."""
    bearing = torch.atan2(left, forward)
    return torch.where(bearing > AHEAD, 0, torch.where(bearing < -AHEAD, 2, 1))


def _wrong_goals(pairs: ViewPairs, goal_ids: np.ndarray) -> np.ndarray:
    """For each goal, a goal of another scene (the wrong-goal control), deterministically."""
    out = []
    for g in goal_ids:
        others = np.flatnonzero(pairs.goal_scene != pairs.goal_scene[g])
        out.append(others[(int(g) * 7919) % len(others)] if len(others) else g)
    return np.array(out)


def _pair_metrics(p: torch.Tensor, t: torch.Tensor, visible: torch.Tensor, agree: torch.Tensor) -> dict[str, float]:
    from rfsg.detect.encoder_eval import roc_auc

    stop = t[:, STOP_SUCCESS] > 0.5
    yaw_err = torch.atan2(p[:, 4], p[:, 3]) - torch.atan2(t[:, 4], t[:, 3])
    yaw_err = torch.rad2deg(torch.atan2(torch.sin(yaw_err), torch.cos(yaw_err)).abs())
    logit = p[:, STOP_SUCCESS]
    truth, guess = direction_class(t[:, 1], t[:, 2])[visible], direction_class(p[:, 1], p[:, 2])[visible]
    majority = float(torch.bincount(truth, minlength=3).max() / max(len(truth), 1)) if len(truth) else math.nan
    return {"distance_mae": float((p[:, 0] - t[:, 0]).abs().mean()),
            "position_mae": float((p[:, 1:3] - t[:, 1:3]).abs().mean()),
            "heading_error_deg": float(yaw_err.mean()),
            "stop_auc": roc_auc(logit[stop].numpy(), logit[~stop].numpy()) if stop.any() and (~stop).any() else math.nan,
            "stop_accuracy": float(((logit > 0) == stop).float().mean()),
            "action_accuracy": float(agree.float().mean()),
            "direction_accuracy": float((guess == truth).float().mean()) if len(truth) else math.nan,
            "direction_majority": majority,
            "visible_share": float(visible.float().mean())}


@torch.no_grad()
def evaluate_pairs(policy, pairs: ViewPairs, batches, device, success_distance: float,
                   controls: bool = True, heads=None) -> dict[str, float]:
    """Held-out metrics: distance and position MAE (m), heading error (deg), STOP-success ROC-AUC and
    accuracy, the agreement of the greedy first action with the expert's, and the 3-class direction
    accuracy (left / ahead / right of the goal position, on the pairs whose goal is in view) beside its
    majority rate. With the training-only ``heads``: ``covis`` gives the ROC-AUC of its cells against
    the true goal's co-visibility (``covis_auc``), and over the cells that show an object only
    (``covis_object_auc``: which objects are the goal's, where "is there an object" cannot help);
    ``inview`` the ROC-AUC of its logit for "the goal position is in view" (``inview_auc``); ``depth``
    the mean relative error of its cell depths (``depth_abs_rel``) beside that of the best constant in
    log space, the median over the same cells (``depth_abs_rel_constant``). With
    ``controls`` the same under ``wrong_goal/``, each goal image replaced by one of another scene: what
    the metrics reach without the goal."""
    from rfsg.detect.encoder_eval import roc_auc

    def auc(scores, truth):
        return roc_auc(scores[truth], scores[~truth]) if truth.any() and (~truth).any() else math.nan

    was_training = policy.training
    policy.eval()
    out = {}
    for prefix, swap in (("", False), ("wrong_goal/", True)) if controls else (("", False),):
        preds, targets, agree, visible, covis, covis_true, objects, inview, depth, depth_true = ([] for _ in range(10))
        for goal_ids, rows, labels, actions in batches:
            shown = _wrong_goals(pairs, goal_ids) if swap else goal_ids
            sup, logits, _, extra = pair_predictions(policy, pairs, shown, rows, device, heads=heads)
            preds.append(sup.float().cpu())
            targets.append(torch.from_numpy(labels))
            agree.append(logits.argmax(-1).cpu() == torch.from_numpy(actions))
            visible.append(torch.from_numpy(pairs.visibility(goal_ids, rows)))
            if "covis" in extra:
                covis.append(extra["covis"].float().cpu().flatten())
                covis_true.append(torch.from_numpy(pairs.covisibility(goal_ids, rows)).flatten() > 0.5)
                objects.append(torch.from_numpy(pairs.obs_cells[rows]).flatten() > 0)
            if "inview" in extra:
                inview.append(extra["inview"].float().cpu())
            if "depth" in extra:
                depth.append(extra["depth"].float().cpu().flatten())
                depth_true.append(torch.from_numpy(pairs.obs_depth[rows]).float().flatten())
        m = _pair_metrics(torch.cat(preds), torch.cat(targets), torch.cat(visible), torch.cat(agree))
        if covis:
            c, t, o = torch.cat(covis).numpy(), torch.cat(covis_true).numpy(), torch.cat(objects).numpy()
            m["covis_auc"], m["covis_object_auc"] = auc(c, t), auc(c[o], t[o])
        if inview:
            m["inview_auc"] = auc(torch.cat(inview).numpy(), torch.cat(visible).numpy())
        if depth:
            d = torch.cat(depth_true)
            m["depth_abs_rel"] = float(((torch.cat(depth).exp() - d).abs() / d).mean())
            m["depth_abs_rel_constant"] = float(((d.log().median().exp() - d).abs() / d).mean())
        out.update({f"{prefix}{k}": v for k, v in m.items()})
    policy.train(was_training)
    return out


@torch.no_grad()
def fusion_r2(student, teacher, pairs: ViewPairs, batches, device) -> dict[str, float]:
    """R^2 of the student's fused maps and visual embedding against the teacher's on held-out ``batches``
    (``pretrain.trainable: fusion``), per term, averaged over the batches."""
    per_batch = [fusion_losses(student, teacher, *pair_inputs(pairs, goal_ids, rows, device))
                 for goal_ids, rows, _, _ in batches]
    return {k: float(np.mean([1.0 - b[k].item() for b in per_batch])) for k in per_batch[0]}


RENDER_KEYS = ("goals_per_scene", "near_per_goal", "near_radius", "far_per_scene", "landmark_per_goal")
UNRENDERED_ENV_KEYS = ("search_view_yaw", "search_seen_within", "stop_label_distance")
"""Env settings added after the cache name's recipe that change no view or label of the pairs: left out of
it, so that the caches rendered before them stay valid."""


def held_out_batches(cfg, val_pairs: ViewPairs) -> list:
    """The fixed ``val`` batches that every evaluation of a pretraining run measures (seed + 2)."""
    pc = cfg.pretrain
    rng = np.random.default_rng(cfg.seed + 2)
    return [sample_batch(val_pairs, rng, pc.batch_goals, pc.obs_per_goal, pc.stop_fraction, cfg.env.stop_label_radius,
                         pc.max_distance, math.radians(cfg.env.stop_label_angle), pc.visible_fraction,
                         math.radians(pc.shared_view_yaw)) for _ in range(pc.eval_batches)]


def cache_dir(cfg) -> Path:
    """Where ``cfg``'s rendered views are kept (``pretrain.cache_dir``, else ``train.run_dir``), created."""
    path = Path(cfg.pretrain.cache_dir or cfg.train.run_dir)
    path.mkdir(parents=True, exist_ok=True)
    return path


def held_out_pairs(cfg) -> ViewPairs:
    """The ``val`` views of ``cfg``'s pretraining run, from its cache (rendered if it is missing)."""
    return _view_pairs(cfg, "val", cfg.pretrain.val_scenes, cfg.seed + 1, cache_dir(cfg))


def _view_pairs(cfg, split: str, num_scenes: int, seed: int, data_dir: Path) -> ViewPairs:
    """The rendered views, from the cache file named by everything that changes them, else rendered now."""
    import dataclasses
    import hashlib
    import json

    env = {k: v for k, v in dataclasses.asdict(cfg.env).items() if k not in UNRENDERED_ENV_KEYS}
    what = {"env": env, **{k: getattr(cfg.pretrain, k) for k in RENDER_KEYS},
            "split": split, "scenes": num_scenes, "seed": seed, "chunk": RENDER_CHUNK, "fields": list(ViewPairs.__dataclass_fields__)}
    digest = hashlib.sha1(json.dumps(what, sort_keys=True, default=str).encode()).hexdigest()[:10]
    cache = data_dir / f"pairs_{split}_{num_scenes}_{digest}.npz"
    if cache.is_file():
        return ViewPairs.load(cache)
    t0 = time.time()
    pairs = render_view_pairs(cfg, split, num_scenes, seed, cfg.pretrain.render_workers)
    pairs.save(cache)
    print(f"rendered {len(pairs.obs) + len(pairs.goals)} views of {len(pairs.obs_start) - 1} {split} scenes "
          f"({len(pairs.dist)} pairs) in {time.time() - t0:.0f} s -> {cache}", flush=True)
    return pairs


def _pair_losses(policy, heads, pairs: ViewPairs, goal_ids, rows, labels, actions, device, transform, pc, yaw) -> dict:
    """The pretraining targets of one batch: the goal-relative supervision, the training-only heads' targets,
    the first action's cross-entropy and the policy's auxiliary loss, each weighted."""
    pred, logits, aux, extra = pair_predictions(policy, pairs, goal_ids, rows, device, transform, heads)
    visible = torch.from_numpy(pairs.visibility(goal_ids, rows)).to(device)
    shared = visible if pc.shared_view_yaw >= 180 else torch.from_numpy(pairs.visibility(goal_ids, rows, yaw)).to(device)
    losses = supervision_loss(pred, torch.from_numpy(labels).to(device), shared if pc.mask_direction else None)
    if "covis" in extra:
        target = torch.from_numpy(pairs.covisibility(goal_ids, rows)).to(device)
        losses["covis"] = pc.covis_coef * F.binary_cross_entropy_with_logits(extra["covis"].float(), target)
    if "inview" in extra:
        losses["inview"] = pc.inview_coef * F.binary_cross_entropy_with_logits(extra["inview"].float(), visible.float())
    if "depth" in extra:
        target = torch.from_numpy(pairs.obs_depth[rows]).float().log().to(device)
        losses["depth"] = pc.depth_coef * F.l1_loss(extra["depth"].float(), target)
    if pc.action_coef:
        losses["action"] = pc.action_coef * F.cross_entropy(logits.float(), torch.from_numpy(actions).to(device))
    if aux is not None:
        losses["distill"] = aux
    return losses


def pretrain(cfg, resume: bool = False) -> Path:
    """Run the pretraining of ``cfg`` (its ``pretrain`` section) in ``train.run_dir``; -> last checkpoint."""
    from rfsg.config import config_to_dict, resolve_device
    from rfsg.models import build_policy
    from rfsg.rl import checkpoint as ckpt_io
    from rfsg.rl.logger import RunLogger
    from rfsg.rl.trainer import init_policy, run_checkpoint

    pc = cfg.pretrain
    pc.validate()
    if not cfg.model.supervision:
        raise ConfigError("rfsg pretrain trains the goal-relative head: set model.supervision=true")
    if cfg.model.scene_graph:
        raise ConfigError("rfsg pretrain trains the encoder without the scene graph (it needs episodes): set "
                          "model.scene_graph=false here; rfsg train --init-from then loads all but the graph")
    if pc.trainable == "fusion" and not cfg.train.init_from:
        raise ConfigError("pretrain.trainable=fusion fits the fusions to the model train.init_from loads: set train.init_from")
    device = resolve_device(cfg.device)
    torch.manual_seed(cfg.seed)
    if cfg.train.num_threads:
        torch.set_num_threads(cfg.train.num_threads)
    run_dir = Path(cfg.train.run_dir)
    ckpt_dir = run_dir / "ckpt"
    ckpt_dir.mkdir(parents=True, exist_ok=True)
    if pc.rollout_policy:
        train_pairs = rollout_pairs(cfg, cache_dir(cfg))
    else:
        train_pairs = _view_pairs(cfg, "train", pc.scenes, cfg.seed, cache_dir(cfg))
    val_pairs = held_out_pairs(cfg)
    # the STOP label's radius: the near pairs (stop_fraction) are drawn inside it, and its bit is 1 there
    sd, view = cfg.env.stop_label_radius, math.radians(cfg.env.stop_label_angle)
    yaw = math.radians(pc.shared_view_yaw)
    val_batches = held_out_batches(cfg, val_pairs)

    policy = build_policy(cfg, device=device).train()
    heads = make_training_heads(pc, policy, device)
    teacher = None
    if pc.trainable == "supervision":  # the policy stays as loaded: eval mode keeps its input statistics too
        policy.requires_grad_(False).supervision.requires_grad_(True)
        policy.eval()
    elif pc.trainable == "fusion":
        freeze_all_but_fusions(policy, pc.fusion_also)
        teacher, _ = ckpt_io.load_policy(pc.fusion_teacher or cfg.train.init_from, device)
        teacher.requires_grad_(False)
    trained = [p for p in policy.parameters() if p.requires_grad] + list(heads.parameters())
    optimizer = torch.optim.Adam(trained, lr=pc.lr, eps=cfg.ppo.eps)
    counters = {"update": 0, "frames": 0, "pairs": 0, "wall_time": 0.0}
    saved = run_checkpoint(ckpt_dir, cfg, resume, policy, device)
    if saved is not None:
        optimizer.load_state_dict(saved["optimizer"])
        counters.update(saved["counters"])
        for name, head in heads.items():
            head.load_state_dict(saved[f"{name}_head"])
    elif cfg.train.init_from:
        init_policy(policy, cfg.train)
    (run_dir / "config.yaml").write_text(yaml.safe_dump(config_to_dict(cfg), sort_keys=False))
    counters["frames"] = len(train_pairs.obs) + len(train_pairs.goals)
    log = RunLogger(run_dir, pc.steps, counters["update"], enabled=True, progress=False)

    def save() -> Path:
        payload = {"model": policy.state_dict(), "optimizer": optimizer.state_dict(), "config": config_to_dict(cfg),
                   "counters": dict(counters), "git_revision": ckpt_io.git_revision()}
        for name, head in heads.items():  # training-only: beside the policy's weights, not in them
            payload[f"{name}_head"] = head.state_dict()
        return ckpt_io.save_checkpoint(payload, ckpt_dir, int(counters["update"]), cfg.train.keep_checkpoints)

    path = ckpt_dir / "latest.pt"
    t_last, running, since = time.time(), {}, 0
    while counters["update"] < pc.steps:
        step = int(counters["update"])
        # The batch depends on (seed, step) only, so a resumed run draws the same batches.
        goal_ids, rows, labels, actions = sample_batch(train_pairs, np.random.default_rng([cfg.seed, step]), pc.batch_goals,
                                              pc.obs_per_goal, pc.stop_fraction, sd, pc.max_distance, view,
                                              pc.visible_fraction, yaw)
        for group in optimizer.param_groups:  # linear warm-up, then cosine decay to 10%
            warm = min(1.0, (step + 1) / max(pc.warmup_steps, 1))
            group["lr"] = pc.lr * warm * (0.55 + 0.45 * math.cos(math.pi * step / pc.steps))
        transform = None
        if pc.augment_shift or pc.augment_jitter:
            gen = torch.Generator().manual_seed(cfg.seed * 1_000_003 + step)
            transform = lambda rgb, gen=gen: augment(rgb, gen, pc.augment_shift, pc.augment_jitter)  # noqa: E731
        if teacher is not None:
            losses = fusion_losses(policy, teacher, *pair_inputs(train_pairs, goal_ids, rows, device, transform),
                                   switch_coef=pc.fusion_switch_coef)
        else:
            losses = _pair_losses(policy, heads, train_pairs, goal_ids, rows, labels, actions, device, transform, pc, yaw)
        loss = sum(losses.values())
        if not torch.isfinite(loss):
            raise FloatingPointError(f"pretraining loss is {loss.item()} at step {step}: lower pretrain.lr")
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(trained, cfg.ppo.max_grad_norm)
        optimizer.step()
        now = time.time()
        counters["wall_time"] += now - t_last
        t_last = now
        counters["update"] = step + 1
        counters["pairs"] += len(rows)
        for k, v in losses.items():
            running[k] = running.get(k, 0.0) + v.item()
        since += 1
        done = counters["update"]
        if done % pc.eval_interval == 0 or done == pc.steps:
            # per step since the last evaluation: the last one may follow fewer than eval_interval steps
            values = {f"loss/{k}": v / since for k, v in running.items()}
            values.update({f"val/{k}": v for k, v in evaluate_pairs(policy, val_pairs, val_batches, device, sd,
                                                                              heads=heads).items()})
            if teacher is not None:
                values.update({f"val/fusion_r2_{k}": v for k, v in fusion_r2(policy, teacher, val_pairs, val_batches, device).items()})
            values["perf/pairs_per_s"] = counters["pairs"] / max(counters["wall_time"], 1e-9)
            log.scalars(done, int(counters["pairs"]), values)
            print(f"step {done}/{pc.steps} " + " ".join(f"{k.split('/', 1)[1]} {v:.3f}" for k, v in values.items()), flush=True)
            running, since = {}, 0
        if done % pc.checkpoint_interval == 0 or done == pc.steps:
            path = save()
    log.close()
    return path
