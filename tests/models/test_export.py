"""ONNX export of the step policy and the onnxruntime runner."""

import pytest
import torch

pytest.importorskip("onnxruntime")
onnx = pytest.importorskip("onnx")

from rfsg.config import config_to_dict  # noqa: E402
from rfsg.models import build_policy  # noqa: E402
from rfsg.models.export import OnnxPolicy, export_onnx, goal_path, parity_check  # noqa: E402
from tests.models.helpers import make_cfg  # noqa: E402

RES = 64


@pytest.fixture(scope="module")
def rfsg_export(tmp_path_factory):
    torch.manual_seed(0)
    cfg = make_cfg("rfsg", RES)
    policy = build_policy(cfg).eval()
    path = tmp_path_factory.mktemp("onnx") / "rfsg.onnx"
    export_onnx(policy, path)
    return policy, cfg, path


def test_onnx_matches_torch_over_an_episode_with_a_reset(rfsg_export):
    policy, _, path = rfsg_export
    assert parity_check(policy, path, steps=50, reset_at=23) <= 1e-4


def test_onnx_batch_two_with_staggered_resets(rfsg_export):
    policy, _, path = rfsg_export
    from tests.models.test_fastpath import _rollout

    assert _rollout(policy, OnnxPolicy(path, threads=1), steps=10) <= 1e-4


def test_state_and_memory_are_explicit_inputs_and_outputs(rfsg_export):
    _, _, path = rfsg_export
    step = onnx.load(str(path))
    inputs = [i.name for i in step.graph.input]
    outputs = [o.name for o in step.graph.output]
    for name in ("rnn", "graph_nodes", "graph_valid", "graph_adj"):
        assert name in inputs and f"new_{name}" in outputs
    assert outputs[:2] == ["logits", "value"]
    goal = onnx.load(str(goal_path(path)))
    assert [i.name for i in goal.graph.input] == ["imagegoal", "imagegoal_detections", "imagegoal_num_detections"]
    assert [o.name for o in goal.graph.output] == [n for n in inputs if n.startswith("goal_")]


def test_export_without_scene_graph(tmp_path):
    policy = build_policy(make_cfg("film", RES, scene_graph=False)).eval()
    path = tmp_path / "film.onnx"
    export_onnx(policy, path)
    assert parity_check(policy, path, steps=10) <= 1e-4
    assert "graph_nodes" not in OnnxPolicy(path).initial_state(1, "cpu")


def test_cli_export_from_checkpoint(rfsg_export, tmp_path, capsys):
    from rfsg.cli import main
    from rfsg.rl.checkpoint import FORMAT, atomic_save

    policy, cfg, _ = rfsg_export
    ckpt = tmp_path / "ckpt.pt"
    atomic_save({"format": FORMAT, "model": policy.state_dict(), "config": config_to_dict(cfg)}, ckpt)
    out = tmp_path / "exported" / "policy.onnx"
    assert main(["export", "--onnx", "--checkpoint", str(ckpt), "--out", str(out)]) == 0
    assert out.is_file() and goal_path(out).is_file()
    assert parity_check(policy, out, steps=6) <= 1e-4


def test_runner_errors_name_the_fix(tmp_path):
    with pytest.raises(FileNotFoundError, match="rfsg export --onnx"):
        OnnxPolicy(tmp_path / "missing.onnx")
    lin = torch.nn.Linear(2, 2)
    bare = tmp_path / "bare.onnx"
    torch.onnx.export(lin, (torch.zeros(1, 2),), str(bare), dynamo=False)
    torch.onnx.export(lin, (torch.zeros(1, 2),), str(goal_path(bare)), dynamo=False)
    with pytest.raises(ValueError, match="rfsg export --onnx"):
        OnnxPolicy(bare)


def test_paired_export_matches_torch(rfsg_export, tmp_path):
    policy, _, _ = rfsg_export
    path = tmp_path / "paired.onnx"
    export_onnx(policy, path, paired=True)
    assert parity_check(policy, path, steps=8) <= 1e-4
