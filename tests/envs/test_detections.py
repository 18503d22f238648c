"""Ground-truth boxes against the pixels each object really covers in the RGB frame, and the noise model."""

import numpy as np
import pytest

from rfsg.envs.detections import apply_noise, boxes_from_ids, pack
from rfsg.envs.scenes import CLASSES, CLASSES_V1


@pytest.fixture(scope="module")
def env128():
    from rfsg.envs.imagenav import ImageNavEnv

    e = ImageNavEnv(split="test", resolution=128, seed=0)
    yield e
    e.close()


def _rendered_pixels(env, k):
    """Pixels that change when object k is taken out of the scene: exactly the ones it covers."""
    full = env.render_obs().astype(int)
    ent = env._objects[k][0]
    i = env.entities.index(ent)
    env.entities.pop(i)
    env._render_static()
    without = env.render_obs().astype(int)
    env.entities.insert(i, ent)
    env._render_static()
    return np.abs(full - without).max(axis=-1) > 0


def _in_horizontal_fov(env):
    """Objects in front of the agent within the 90 degree horizontal field of view (either may be occluded)."""
    out = []
    for k, (ent, _) in enumerate(env._objects):
        v = ent.pos - env.agent.pos
        z, x = float(v @ env.agent.dir_vec), float(v @ env.agent.right_vec)
        if z > 1.3 and abs(x) < z + ent.radius:
            out.append(k)
    return out


def test_boxes_cover_the_rendered_pixels_and_skip_occluded_objects(env128):
    env = env128
    checked = occluded = 0
    for seed in range(40):
        obs, _ = env.reset(seed=seed)
        for _ in range(3):
            obs, *_ = env.step(1)
        rows = obs["detections"][: obs["num_detections"][0]]
        ahead = set(_in_horizontal_fov(env))
        # Objects behind the camera plane cannot show with a 90 degree field of view.
        front = [k for k, (ent, _) in enumerate(env._objects) if float((ent.pos - env.agent.cam_pos) @ env.agent.dir_vec) > -ent.radius]
        pixels = {k: _rendered_pixels(env, k) for k in front}
        counts = {k: int(m.sum()) for k, m in pixels.items()}
        occluded += sum(1 for k in ahead if counts[k] == 0)
        # One box per object that shows (MSAA edge pixels may add a few RGB pixels the id sample lacks).
        assert sum(n >= 10 for n in counts.values()) <= len(rows) <= sum(n > 0 for n in counts.values())
        for k, mask in pixels.items():
            if counts[k] < 3:
                continue
            ys, xs = np.nonzero(mask)
            best = 0.0
            for x1, y1, x2, y2, conf, cls in rows:
                if int(cls) == env._objects[k][1]:
                    inside = (xs >= x1 * 128 - 1) & (xs < x2 * 128 + 1) & (ys >= y1 * 128 - 1) & (ys < y2 * 128 + 1)
                    best = max(best, inside.mean())
            assert best >= 0.97, (seed, k, counts[k], best)
            checked += 1
        if checked >= 12 and occluded >= 2:
            break
    assert checked >= 12 and occluded >= 2, (checked, occluded)


def test_noise_model_statistics():
    rng = np.random.default_rng(0)
    gt = np.array([[0.2, 0.2, 0.6, 0.8, 1.0, 3, 100]], np.float32)
    assert len(apply_noise(gt, rng, jitter=0, miss_rate=1.0, false_positives=0, confidence_noise=0)) == 0
    counts = [len(apply_noise(gt[:0], rng, jitter=0, miss_rate=0, false_positives=3.0, confidence_noise=0)) for _ in range(2000)]
    assert np.mean(counts) == pytest.approx(3.0, rel=0.05)
    jittered = np.stack([apply_noise(gt, rng, jitter=0.1, miss_rate=0, false_positives=0, confidence_noise=0)[0]
                         for _ in range(2000)])
    # Edge noise std = 0.1 x box width (0.4) and height (0.6).
    assert jittered[:, 0].std() == pytest.approx(0.04, rel=0.1) and jittered[:, 1].std() == pytest.approx(0.06, rel=0.1)
    assert np.all(jittered[:, 2] > jittered[:, 0]) and np.all(jittered[:, :4] >= 0) and np.all(jittered[:, :4] <= 1)
    noisy = apply_noise(np.repeat(gt, 5, 0), rng, jitter=0, miss_rate=0, false_positives=2, confidence_noise=0.2)
    assert np.all(np.diff(noisy[:, 4]) <= 0) and np.all((noisy[:, 4] >= 0.01) & (noisy[:, 4] <= 1))
    # False positives draw a uniform class of the benchmark: v0's 11 by default, v1's 12 with paintings.
    for n, top in ((len(CLASSES), len(CLASSES) - 1), (len(CLASSES_V1), len(CLASSES_V1) - 1)):
        fp = np.concatenate([apply_noise(gt[:0], rng, jitter=0, miss_rate=0, false_positives=3.0, confidence_noise=0,
                                         num_classes=n) for _ in range(300)])
        assert set(fp[:, 5].astype(int)) == set(range(top + 1))


def test_pack_truncates_to_k():
    rows = np.arange(20 * 7, dtype=np.float32).reshape(20, 7)  # distinct rows; column 6 (pixels) is dropped
    det, n = pack(rows, 16)
    assert det.shape == (16, 6) and det.dtype == np.float32 and n.tolist() == [16] and n.dtype == np.int64
    np.testing.assert_array_equal(det, rows[:16, :6])
    det, n = pack(rows[:3], 16)
    assert n.tolist() == [3] and not det[3:].any()
    np.testing.assert_array_equal(det[:3], rows[:3, :6])


def test_boxes_from_a_hand_made_id_image():
    ids = np.zeros((4, 8), np.uint8)
    ids[1:3, 2:5] = 1  # object 0: 6 px, columns 2-4, rows 1-2
    ids[3, 7] = 2      # object 1: 1 px
    rows = boxes_from_ids(ids, np.array([5.0, 9.0]), min_pixels=1)
    np.testing.assert_allclose(rows, [[2 / 8, 1 / 4, 5 / 8, 3 / 4, 1, 5, 6], [7 / 8, 3 / 4, 1, 1, 1, 9, 1]])
    assert len(boxes_from_ids(ids, np.array([5.0, 9.0]), min_pixels=2)) == 1


def test_goal_detections_are_the_goal_views_ground_truth(env):
    """``imagegoal_detections`` = the boxes of the goal view (rendered again at the goal pose), fixed for the episode."""
    differs = 0
    for seed in range(30):
        obs, _ = env.reset(seed=seed)
        n = int(obs["imagegoal_num_detections"][0])
        start = (env.agent.pos.copy(), env.agent.dir)
        env.agent.pos = np.array([env.episode.goal_xz[0], 0.0, env.episode.goal_xz[1]])
        env.agent.dir = env.episode.goal_dir
        np.testing.assert_array_equal(env.render_obs(), obs["imagegoal"])
        truth, count = pack(env.ground_truth_boxes(render=False), env.cfg.max_detections)
        np.testing.assert_array_equal(obs["imagegoal_detections"], truth)
        assert n == int(count[0])
        env.agent.pos, env.agent.dir = start
        differs += not np.array_equal(obs["detections"], obs["imagegoal_detections"])
        for action in (1, 2, 1):
            nxt, *_ = env.step(action)
            np.testing.assert_array_equal(nxt["imagegoal_detections"], obs["imagegoal_detections"])
            assert nxt["imagegoal_num_detections"].tolist() == [n]
        if differs >= 3 and n > 0:
            break
    assert differs >= 3 and n > 0


def test_goal_detections_go_through_the_noise_model():
    """Every true box missed and Poisson(4) false positives: the goal detections are the false positives only."""
    from rfsg.envs.imagenav import ImageNavEnv

    e = ImageNavEnv(split="test", resolution=64, seed=0, det_miss_rate=1.0, det_false_positives=4.0)
    try:
        counts, truths = [], 0
        for seed in range(40):
            obs, _ = e.reset(seed=seed)
            n = int(obs["imagegoal_num_detections"][0])
            rows = obs["imagegoal_detections"][:n]
            assert ((rows[:, 4] >= 0.25) & (rows[:, 4] <= 1.0)).all()  # false positives' confidence U(0.25, 1)
            assert np.all(obs["imagegoal_detections"][n:] == 0)
            counts.append(n)
            e.agent.pos = np.array([e.episode.goal_xz[0], 0.0, e.episode.goal_xz[1]])
            e.agent.dir = e.episode.goal_dir
            truths += len(e.ground_truth_boxes()) > 0
        assert 3.0 <= np.mean(counts) <= 5.0, np.mean(counts)  # Poisson(4), 40 draws: sd of the mean 0.32
        assert truths >= 10  # the goal views did show objects, all dropped
    finally:
        e.close()


def test_goal_detections_off_with_the_detections_switch():
    from rfsg.envs.imagenav import ImageNavEnv

    e = ImageNavEnv(split="test", resolution=64, seed=0, detections=False)
    try:
        for seed in range(5):
            obs, _ = e.reset(seed=seed)
            assert obs["imagegoal_num_detections"].tolist() == [0] and not obs["imagegoal_detections"].any()
    finally:
        e.close()
