"""rfsg pretrain: rendered view pairs, their labels, the batch sampler, learning, resume and init-from."""

import math

import numpy as np
import pytest
import torch

from rfsg.config import ConfigError, load_config
from rfsg.rl.pretrain import ViewPairs, evaluate_pairs, pretrain, render_view_pairs, sample_batch
from tests.rl.helpers import PRETRAIN_TINY as TINY


@pytest.fixture(scope="module")
def pairs(tmp_path_factory):
    cfg = load_config(None, TINY)
    return render_view_pairs(cfg, "train", 2, seed=0)


def test_distances_and_labels_match_the_env(pairs):
    """Every stored distance is the env's geodesic distance from the observation pose to the goal,
    and the labels are goal_relative of the two poses."""
    from rfsg.envs.episodes import scene_indices
    from rfsg.envs.imagenav import ImageNavEnv
    from rfsg.envs.scenes import scene_of

    ec = load_config(None, TINY).env
    env = ImageNavEnv(split="train", config=ec)
    indices = scene_indices("train", ec.num_scenes, ec.min_rooms, ec.max_rooms)
    try:
        for g in range(len(pairs.goals)):
            s = pairs.goal_scene[g]
            env._load_scene(scene_of("v1", "train", indices[s]))
            gx, gz, gdir = pairs.goal_pose[g]
            field_ = env._space.distance_field(float(gx), float(gz))
            rows = np.arange(pairs.obs_start[s], pairs.obs_start[s + 1])
            want = [field_.lookup(float(x), float(z)) for x, z, _ in pairs.obs_pose[rows]]
            # the sampler seeds its field at the unrounded cell centre: equal up to a few cm far away
            np.testing.assert_allclose(pairs.distances(g), want, rtol=1e-5, atol=0.1)
            lab = pairs.labels(g, rows, 1.0)
            np.testing.assert_array_equal(lab[:, 5], (pairs.distances(g) < 1.0).astype(np.float32))
            # forward/left: the goal in the agent frame has the straight-line distance
            straight = np.hypot(pairs.obs_pose[rows, 0] - gx, pairs.obs_pose[rows, 1] - gz)
            np.testing.assert_allclose(np.hypot(lab[:, 1], lab[:, 2]), straight, rtol=1e-4, atol=1e-5)
            # the goal image is the view rendered at the goal pose (stored in float32: a pixel may differ by 1)
            env.agent.pos, env.agent.dir = np.array([gx, 0.0, gz]), float(gdir)
            diff = np.abs(env.render_obs().astype(int) - pairs.goals[g])
            assert diff.max() <= 2 and (diff > 0).mean() < 0.01
    finally:
        env.close()


def test_actions_are_the_experts_first_action_of_an_episode(pairs):
    """An episode from each observation pose to each goal: the env's oracle, right after reset, takes
    the stored action (the env seeds its field at the rounded goal position: a rare tie may flip)."""
    assert _agreement_with_env(pairs, load_config(None, TINY).env) >= 0.95
    assert {0, 1} <= set(pairs.action.tolist())  # STOP near the goals, FORWARD elsewhere


def test_actions_follow_the_aligning_expert():
    """With env.expert_stop_heading the expert turns to each goal's own heading before it STOPs: the
    stored actions still equal the env's, and near a goal some are turns where the heading-free expert STOPs."""
    cfg = load_config(None, [*TINY, "env.expert_stop_heading=15"])
    aligned = render_view_pairs(cfg, "train", 2, seed=0)
    assert _agreement_with_env(aligned, cfg.env) >= 0.95
    free = render_view_pairs(load_config(None, TINY), "train", 2, seed=0)
    near = (free.action == 0) & (aligned.action != 0)
    assert near.sum() >= 1 and set(aligned.action[near].tolist()) <= {2, 3}


def _agreement_with_env(pairs, ec) -> float:
    from rfsg.envs.episodes import GOAL_ROTATION, Episode, scene_indices, yaw_quaternion
    from rfsg.envs.imagenav import ImageNavEnv
    from rfsg.envs.scenes import scene_of

    indices = scene_indices("train", ec.num_scenes, ec.min_rooms, ec.max_rooms)
    env = ImageNavEnv(split="train", config=ec)
    same = n = 0
    try:
        for g in range(len(pairs.goals)):
            s = pairs.goal_scene[g]
            gx, gz, gdir = (float(v) for v in pairs.goal_pose[g])
            rows = np.arange(pairs.obs_start[s], pairs.obs_start[s + 1])
            stored = pairs.actions(g, rows)
            for row, want in zip(rows, stored):
                x, z, h = (float(v) for v in pairs.obs_pose[row])
                ep = Episode("t", scene_of("v1", "train", indices[s]).scene_id, [x, 0.0, z], yaw_quaternion(h),
                             [{"position": [gx, 0.0, gz]}], {GOAL_ROTATION: yaw_quaternion(gdir)})
                env.reset(seed=0, options={"episode": ep})
                same += env.oracle_action() == want
                n += 1
    finally:
        env.close()
    assert n > 50
    return same / n


def test_every_goal_has_observations_within_success_distance(pairs):
    assert len(pairs.goals) >= 4
    for g in range(len(pairs.goals)):
        assert (pairs.distances(g) < 1.0).any()


def test_batches_hold_the_stop_fraction_and_stay_in_the_goal_scene(pairs):
    rng = np.random.default_rng(0)
    stops, n = 0, 0
    for _ in range(200):
        goals, rows, labels, actions = sample_batch(pairs, rng, 4, 8, 0.4, 1.0, 8.0)
        assert rows.shape == (32,) and labels.shape == (32, 6) and actions.shape == (32,)
        scenes = np.searchsorted(pairs.obs_start, rows, side="right") - 1
        np.testing.assert_array_equal(scenes, np.repeat(pairs.goal_scene[goals], 8))
        assert np.all(labels[:, 0] <= 8.0)
        stops += labels[:, 5].sum()
        n += len(labels)
    # a 0.4 draw from the near set, plus the uniform draws that land within 1 m by chance
    assert 0.4 <= stops / n <= 0.6


def test_save_load_round_trip(pairs, tmp_path):
    pairs.save(tmp_path / "p.npz")
    back = ViewPairs.load(tmp_path / "p.npz")
    for k in ViewPairs.__dataclass_fields__:
        np.testing.assert_array_equal(getattr(back, k), getattr(pairs, k))


def _cfg(tmp_path, *extra):
    return load_config(None, [*TINY, f"train.run_dir={tmp_path}", *extra])


@pytest.mark.parametrize("override, match", [("model.scene_graph=true", "model.scene_graph=false"),
                                             ("model.supervision=false", "model.supervision=true"),
                                             ("pretrain.stop_fraction=1.5", "stop_fraction")])
def test_bad_config_is_named(tmp_path, override, match):
    with pytest.raises(ConfigError, match=match):
        pretrain(_cfg(tmp_path, override))


@pytest.fixture(scope="module")
def view_cache(tmp_path_factory):
    """One cache of rendered views for the pretraining runs below (the same config renders the same views)."""
    return tmp_path_factory.mktemp("view_cache")


@pytest.mark.parametrize("covis", [0.0, 1.0])
def test_pretraining_resumes_exactly(tmp_path, view_cache, covis):
    """A run killed after 4 steps and resumed ends with the same weights as one that ran 8 steps straight,
    the training-only heads' too (co-visibility, in-view and depth, all on with ``covis``)."""
    from rfsg.rl.checkpoint import load_checkpoint

    common = ["pretrain.steps=8", "pretrain.eval_interval=4", "pretrain.checkpoint_interval=4",
              "pretrain.lr=2e-3", f"pretrain.cache_dir={view_cache}", f"pretrain.covis_coef={covis}",
              f"pretrain.inview_coef={covis}", f"pretrain.depth_coef={covis}"]
    cfg = _cfg(tmp_path / "a", *common)
    straight = load_checkpoint(pretrain(cfg))
    # the same run killed between its checkpoints at steps 4 and 8: its latest.pt is the one of step 4
    ckpt = tmp_path / "a" / "ckpt"
    (ckpt / "ckpt.0000008.pt").unlink()
    (ckpt / "latest.pt").unlink()
    (ckpt / "latest.pt").write_bytes((ckpt / "ckpt.0000004.pt").read_bytes())
    resumed = load_checkpoint(pretrain(cfg, resume=True))
    assert resumed["counters"]["update"] == 8
    for k, v in straight["model"].items():
        torch.testing.assert_close(resumed["model"][k], v, rtol=0, atol=0, msg=k)
    for head in ("covis_head", "inview_head", "depth_head"):
        assert (head in straight) == bool(covis)
        for k, v in straight.get(head, {}).items():
            torch.testing.assert_close(resumed[head][k], v, rtol=0, atol=0, msg=f"{head}.{k}")


LEARN_STEPS = 150
DISTANCE_FACTOR = 0.85
"""The trained distance error must be below this fraction of the best constant's."""
STOP_AUC = 0.8
"""A constant STOP logit scores 0.5."""


def constant_baselines(batches) -> dict:
    """What a model that ignores its input scores on ``batches``: the distance error of the best constant
    (the median; the mean of a predict-the-mean model is no better), STOP AUC 0.5, the majority action."""
    d = np.concatenate([labels[:, 0] for _, _, labels, _ in batches])
    a = np.concatenate([actions for *_, actions in batches])
    return {"distance_mae": float(np.abs(d - np.median(d)).mean()), "mean_mae": float(np.abs(d - d.mean()).mean()),
            "stop_auc": 0.5, "action_accuracy": float(np.bincount(a).max() / len(a))}


def learned(metrics: dict, baseline: dict) -> bool:
    return metrics["distance_mae"] < DISTANCE_FACTOR * baseline["distance_mae"] and metrics["stop_auc"] > STOP_AUC


def test_pretraining_fits_its_pairs_beyond_a_constant(tmp_path, view_cache):
    """150 steps fit the training pairs (2 scenes, 102 pairs) beyond what an input-blind predictor scores
    on the same 16 batches: the distance error falls below 0.85 x the best constant's and the STOP
    classifier ranks above 0.8 AUC. Measured (2 vCPU, torch 2.13, loaded machine, 68 s): distance MAE
    0.99 against the best constant's (the median) 1.33 and the mean's 1.56, STOP AUC 0.89 against 0.5.
    Not asserted, because at this size they stay at the constant's level: held-out scenes (1 val scene:
    distance MAE 1.61 against the constant's 1.02 in a trial run) and the expert's first action (0.387,
    exactly the majority rate)."""
    from rfsg.models import build_policy
    from rfsg.rl.checkpoint import load_checkpoint

    common = [f"pretrain.steps={LEARN_STEPS}", f"pretrain.eval_interval={LEARN_STEPS}",
              f"pretrain.checkpoint_interval={LEARN_STEPS}", "pretrain.lr=2e-3", f"pretrain.cache_dir={view_cache}"]
    cfg = _cfg(tmp_path / "a", *common)
    trained_ckpt = load_checkpoint(pretrain(cfg))
    train_pairs = ViewPairs.load(next(view_cache.glob("pairs_train_*.npz")))
    batches = [sample_batch(train_pairs, np.random.default_rng(100 + i), 4, 4, 0.35, 1.0, 8.0) for i in range(16)]
    baseline = constant_baselines(batches)
    torch.manual_seed(0)
    fresh = evaluate_pairs(build_policy(cfg, device="cpu"), train_pairs, batches, "cpu", 1.0)
    trained = build_policy(cfg, device="cpu")
    trained.load_state_dict(trained_ckpt["model"])
    after = evaluate_pairs(trained, train_pairs, batches, "cpu", 1.0)
    assert learned(after, baseline), (after, baseline)
    # negative controls: the predict-the-mean model (its STOP logit a constant too) and the untrained one
    predict_the_mean = {"distance_mae": baseline["mean_mae"], "stop_auc": 0.5}
    assert not learned(predict_the_mean, baseline)
    assert not learned(fresh, baseline), fresh
    assert math.isfinite(after["stop_auc"])


def test_train_init_from_loads_the_pretrained_encoder(tmp_path):
    from rfsg.rl.checkpoint import init_from
    from rfsg.models import build_policy

    path = pretrain(_cfg(tmp_path, "pretrain.steps=2", "pretrain.eval_interval=1", "pretrain.checkpoint_interval=2"))
    policy = build_policy(load_config(None, [*TINY]), device="cpu")
    loaded, skipped = init_from(policy, path)
    assert any(k.startswith("encoder.obs.") for k in loaded)
    assert any(k.startswith("supervision.") for k in loaded)
    assert all(k.split(" ")[0].startswith(("actor.", "prev_action")) for k in skipped)


def test_pretraining_starts_from_init_from(tmp_path, view_cache):
    """train.init_from: a run at a vanishing learning rate ends on the weights it started from; without
    it, on fresh ones (the negative control). The observation normaliser's running statistics move
    with the data, whatever the learning rate."""
    from rfsg.rl.checkpoint import load_checkpoint

    common = ["pretrain.steps=1", "pretrain.eval_interval=1", "pretrain.checkpoint_interval=1",
              f"pretrain.cache_dir={view_cache}"]
    source = load_checkpoint(pretrain(_cfg(tmp_path / "a", *common, "pretrain.lr=2e-3", "seed=5")))["model"]
    still = ["pretrain.lr=1e-30", "seed=6"]
    started = load_checkpoint(pretrain(_cfg(tmp_path / "b", *common, *still, f"train.init_from={tmp_path}/a/ckpt/latest.pt",
                                            "train.init_keep_actions=true", "train.init_reset_critic=false")))["model"]
    fresh = load_checkpoint(pretrain(_cfg(tmp_path / "c", *common, *still)))["model"]
    weights = [k for k, v in source.items() if v.is_floating_point() and "normalizer" not in k]
    for k in weights:
        torch.testing.assert_close(started[k], source[k], msg=k)
    assert any(not torch.equal(fresh[k], source[k]) for k in weights)
