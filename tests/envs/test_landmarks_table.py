"""benchmarks/landmarks.py: the docs table reports each measurement of the run, retrieval over all
draws; the real measurement at a tiny setting aggregates every draw of every goal it tried; thumbnails
of a real frame are its 16 x 16 grey box average."""

import importlib.util
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("landmarks", REPO / "benchmarks" / "landmarks.py")
landmarks = importlib.util.module_from_spec(spec)
spec.loader.exec_module(landmarks)


def row(version, by_draw, blank):
    return {"version": version, "no_object": 0.24, "median_objects": 1.0, "median_share": 0.0145,
            "informative": 0.5, "landmark_frames": 0.186, "landmark_goals_none": 0.0,
            "retrieval": [sum(by_draw), 150 * len(by_draw)], "retrieval_by_draw": by_draw, "retrieval_goals": 150,
            "retrieval_no_object": blank}


def test_table_reports_retrieval_over_draws():
    text = landmarks.table([row("v0", [145, 134, 140], [36, 36]), row("v1", [139, 142, 141], [0, 0])], "*meta*")
    lines = text.splitlines()
    assert lines[1] == "| on the 150 shipped `test` goals, 128 px | v0 | v1 |"
    assert ("| thumbnail NN retrieval (within 1 m, 45 deg), goals x draws | 419/450 (93.1%; by draw 145, 134, 140) | "
            "422/450 (93.8%; by draw 139, 142, 141) |") in lines
    assert "| goal views with no object or painting | 24.0% | 24.0% |" in lines and lines[-1] == "*meta*"


# v0's first 4 test goals (test_easy_0000-0003) with retrieval on every 3rd: goals 0 and 3 are tried,
# and goal 3's view shows no object (measured: instances >= 2 px in the goal views 2, 1, 7, 0).
GOALS, EVERY, DRAWS, FRAMES = 4, 3, 2, 2


def independent_draws(version, seed_of_draw, tried=None):
    """Each draw recomputed on its own, draw by draw (the measurement runs goal by goal): the outcome
    and nearest-neighbour distance of each tried goal, and whether its view shows an object."""
    from rfsg.envs.episodes import episode_set_path, load_episodes
    from rfsg.envs.imagenav import ImageNavEnv

    eps = load_episodes(episode_set_path("test_easy"))[:GOALS:EVERY][:tried]
    env = ImageNavEnv(split="test", resolution=128, version=version)
    ok, dist, blank = np.zeros((len(eps), DRAWS), bool), np.zeros((len(eps), DRAWS)), np.zeros(len(eps), bool)
    try:
        for k in range(DRAWS):
            rng = np.random.default_rng(seed_of_draw(k))
            for g, ep in enumerate(eps):
                env.reset(options={"episode": ep})
                goal_rgb, px = landmarks.render(env, *ep.goal_xz, ep.goal_dir)
                blank[g] = not (px >= 2).any()
                reach = env.distance_field.space.centres[np.isfinite(env.distance_field.dist)]
                ok[g, k], dist[g, k] = landmarks.retrieve(env, ep, goal_rgb, reach, rng)
    finally:
        env.close()
    return ok, dist, blank


def totals_agree(report, ok, blank) -> bool:
    """The report's retrieval rows equal the sums of the per-draw outcomes, computed here."""
    return (report["retrieval"] == [int(ok.sum()), ok.size]
            and report["retrieval_by_draw"] == [int(ok[:, k].sum()) for k in range(ok.shape[1])]
            and report["retrieval_goals"] == len(ok)
            and report["retrieval_no_object"] == [int(ok[blank].sum()), int(blank.sum()) * ok.shape[1]])


def draws_differ(dist) -> bool:
    """No two draws of a goal found the same nearest neighbour distance (each draw has its own frames)."""
    return all(len(set(np.round(d, 4))) == len(d) for d in dist)


def test_measurement_aggregates_every_draw_of_a_tiny_run():
    report = landmarks.measure("v0", FRAMES, retrieval_every=EVERY, retrieval_draws=DRAWS, goals=GOALS)
    ok, dist, blank = independent_draws("v0", lambda k: [0, 1, k])
    assert report["goals"] == GOALS and blank.tolist() == [False, True]
    np.testing.assert_array_equal(np.array(report["retrieval_outcomes"]), ok)
    np.testing.assert_allclose(np.array(report["retrieval_nn_distance"]), dist, rtol=1e-6)
    assert totals_agree(report, ok, blank), (report, ok, blank)
    assert draws_differ(dist), dist
    assert ok.sum() > 0  # a dropped draw changes the totals
    # negative controls: an aggregation that drops the last draw, and draws that share one stream
    dropped = {**report, **landmarks.retrieval_totals(ok[:, :-1], blank)}
    assert not totals_agree(dropped, ok, blank)
    _, same_dist, _ = independent_draws("v0", lambda k: [0, 1, 0], tried=1)
    assert not draws_differ(same_dist)
    text = landmarks.table([report], "*meta*")
    by_draw = ", ".join(str(int(ok[:, k].sum())) for k in range(DRAWS))
    assert f"| {int(ok.sum())}/{ok.size} (" in text and f"by draw {by_draw}) |" in text


def test_thumbnail_of_a_rendered_frame_is_its_grey_box_average():
    from rfsg.envs.episodes import episode_set_path, load_episodes
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(split="test", resolution=128, version="v1")
    try:
        env.reset(options={"episode": load_episodes(episode_set_path("v1/test_easy"))[0]})
        frame = env.render_obs().copy()
    finally:
        env.close()
    assert frame.shape == (128, 128, 3) and frame.std() > 10  # a real frame, not a flat one
    rgb = frame.astype(np.float64)
    grey = rgb @ [0.299, 0.587, 0.114]  # ITU-R 601-2 luma, PIL's "L"
    want = grey.reshape(16, 8, 16, 8).mean((1, 3)).ravel()  # box average of each 8 x 8 block
    got = landmarks.thumb(frame)
    assert got.shape == (256,) and np.abs(got - want).max() <= 1.0
    assert want.std() > 5  # the blocks differ, so the checks below can fail
    # negative controls: a transposed thumbnail, or one sampled (nearest) instead of averaged
    assert np.abs(got.reshape(16, 16).T.ravel() - want).max() > 1.0
    nearest = grey[4::8, 4::8].ravel()
    assert np.abs(nearest - want).max() > 1.0
