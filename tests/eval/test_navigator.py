import numpy as np
import pytest
import torch

from rfsg import Navigator
from rfsg.eval.agents import PolicyAgent, load_policy
from rfsg.navigator import resize_center_crop


def frames(n, size=64, seed=0):
    rng = np.random.default_rng(seed)
    return [rng.integers(0, 256, (size, size, 3), dtype=np.uint8) for _ in range(n)]


@pytest.fixture(scope="module")
def nav(random_checkpoint):
    return Navigator.from_checkpoint(random_checkpoint, device="cpu")


def test_act_before_reset_is_an_error(random_checkpoint):
    with pytest.raises(RuntimeError, match=r"reset\(goal_image\)"):
        Navigator.from_checkpoint(random_checkpoint, device="cpu").act(frames(1)[0])


@pytest.mark.parametrize("image, error, match", [
    (np.zeros((3, 64, 64), np.uint8), ValueError, "channel-first"),
    (np.zeros((64, 64, 4), np.uint8), ValueError, "RGBA"),
    (np.zeros((64, 64), np.uint8), ValueError, r"shape \(H, W, 3\)"),
    (np.zeros((64, 64, 3), np.uint16), TypeError, "uint8 in \\[0, 255\\] or float in \\[0, 1\\]"),
    (np.full((64, 64, 3), 2.0, np.float32), ValueError, "float images must be in \\[0, 1\\]"),
    (np.full((64, 64, 3), np.nan, np.float32), ValueError, "NaN"),
    ([[0, 0, 0]], TypeError, "numpy array"),
])
def test_image_validation_errors(nav, image, error, match):
    with pytest.raises(error, match=match):
        nav.reset(image)
    nav.reset(frames(1)[0])
    with pytest.raises(error, match=match):
        nav.act(image)


@pytest.mark.parametrize("det, match", [
    (np.zeros((2, 5)), r"shape \(n, 6\)"),
    (np.array([[0.1, 0.1, 1.5, 0.5, 0.9, 1]]), r"in \[0, 1\]"),
    (np.array([[0.5, 0.1, 0.2, 0.5, 0.9, 1]]), "x2 >= x1"),
    (np.array([[0.1, 0.1, 0.2, 0.5, 0.9, 1.5]]), "non-negative integers"),
    (np.array([[0.1, 0.1, 0.2, np.inf, 0.9, 1]]), "NaN or infinite"),
])
def test_detection_validation_errors(nav, det, match):
    nav.reset(frames(1)[0])
    with pytest.raises(ValueError, match=match):
        nav.act(frames(1)[0], detections=det)


def test_size_mismatch_resized_or_rejected(random_checkpoint):
    strict = Navigator.from_checkpoint(random_checkpoint, device="cpu", on_size_mismatch="error")
    with pytest.raises(ValueError, match=r"is 96x128 but the policy was trained on 64x64"):
        strict.reset(np.zeros((96, 128, 3), np.uint8))
    # Resizing: short side to 64, centre crop. A 96x128 image with a distinct centre keeps only the centre.
    img = np.zeros((96, 128, 3), np.uint8)
    img[:, 16:112] = 200
    out = resize_center_crop(img, 64)
    assert out.shape == (64, 64, 3) and out.dtype == np.uint8 and (out[:, 2:-2] == 200).all()  # edges blend
    nav = Navigator.from_checkpoint(random_checkpoint, device="cpu")
    nav.reset(np.zeros((96, 128, 3), np.uint8))
    assert nav.act(np.zeros((480, 640, 3), np.uint8)) in range(5)


def test_float_images_equal_uint8(nav):
    goal, *obs = frames(6)
    nav.reset(goal)
    a = [nav.act(o) for o in obs]
    nav.reset(goal.astype(np.float32) / 255)
    b = [nav.act(o.astype(np.float64) / 255) for o in obs]
    assert a == b


def test_reset_clears_recurrent_and_graph_state(nav):
    goal, *obs = frames(8)
    nav.reset(goal)
    first = [nav.act(o) for o in obs]
    assert nav.state["graph_valid"].sum() > 0 and nav.state["rnn"].abs().sum() > 0
    nav.reset(goal)
    assert nav.state["graph_valid"].sum() == 0 and nav.state["rnn"].abs().sum() == 0
    assert [nav.act(o) for o in obs] == first


def test_navigator_equals_policy_agent_and_detections_padding(random_checkpoint, nav):
    """The Navigator feeds the policy exactly what the vector env would: same actions as stepping
    PolicyAgent (what rfsg eval runs) on the same observations."""
    policy, cfg = load_policy(random_checkpoint, torch.device("cpu"))
    goal, *obs = frames(10, seed=3)
    det = np.array([[0.1, 0.2, 0.3, 0.4, 0.5, 2], [0.5, 0.5, 0.9, 0.9, 0.8, 1]], np.float32)
    agent = PolicyAgent(policy, torch.device("cpu"))
    agent.reset(1)
    expected = []
    K = cfg.env.max_detections
    padded = np.zeros((1, K, 6), np.float32)
    padded[0, :2] = det[[1, 0]]  # most confident first
    for t, o in enumerate(obs):
        batch = {"rgb": o[None], "imagegoal": goal[None], "detections": padded, "num_detections": np.array([[2]])}
        expected.append(int(agent.act(batch, np.array([t == 0]))[0]))
    nav.reset(goal)
    assert [nav.act(o, detections=det) for o in obs] == expected


def test_too_many_detections_keep_the_most_confident(nav):
    K = nav.max_detections
    det = np.array([[0.0, 0.0, 0.5, 0.5, (i + 1) / (K + 5), 0] for i in range(K + 4)], np.float32)
    padded, count = nav._detections(det)
    assert count[0, 0] == K and np.allclose(padded[0, :, 4], sorted(det[:, 4], reverse=True)[:K])


def test_seeded_sampling_is_reproducible(random_checkpoint):
    policy, _ = load_policy(random_checkpoint, torch.device("cpu"))
    goal, *obs = frames(12, seed=5)

    def run(seed):
        agent = PolicyAgent(policy, torch.device("cpu"), deterministic=False, seed=seed)
        agent.reset(1)
        return [int(agent.act({"rgb": o[None], "imagegoal": goal[None], "detections": np.zeros((1, 16, 6), np.float32),
                               "num_detections": np.zeros((1, 1), np.int64)}, np.array([t == 0]))[0])
                for t, o in enumerate(obs)]

    assert run(1) == run(1)
    assert any(run(1) != run(s) for s in (2, 3, 4))


def test_goal_detections_reach_the_goal_node(nav):
    """``reset(goal, goal_detections)`` puts the goal's instance feature into graph slot 0; without them it is zeros."""
    goal, rgb = frames(2, seed=5)
    det = np.array([[0.1, 0.2, 0.3, 0.4, 0.5, 2], [0.5, 0.5, 0.9, 0.9, 0.8, 1]], np.float32)
    nav.reset(goal, goal_detections=det)
    nav.act(rgb)
    with_det = nav.state["graph_nodes"][0, 0].clone()
    nav.reset(goal)
    nav.act(rgb)
    without = nav.state["graph_nodes"][0, 0]
    torch.testing.assert_close(with_det[:256], without[:256])  # the same F_Image
    assert without[256:].abs().sum() == 0 and with_det[256:].abs().sum() > 0
    with pytest.raises(ValueError, match=r"shape \(n, 6\)"):
        nav.reset(goal, goal_detections=np.zeros((2, 5)))
