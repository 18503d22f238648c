"""DD-PPO: two CPU workers over gloo keep bit-identical weights (DDP gradients + synced normaliser)."""

import socket
import subprocess
import sys

import pytest
import torch

from tests.rl.helpers import REPO, TINY_RUN, python_env


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
@pytest.mark.parametrize("sync_frac", [0.5])  # 0.5: straggler preemption on; the ranks must still agree
def test_two_gloo_workers_stay_bit_identical(tmp_path, sync_frac):
    updates = 3
    run = [*TINY_RUN, f"train.run_dir={tmp_path / 'run'}", f"train.total_frames={updates * 2 * 2 * 8}",
           f"train.sync_frac={sync_frac}", "train.checkpoint_interval=2",
           # the full RFSG model: SCA+WDM fusion, distillation and the scene-graph memory
           "model.fusion=rfsg", "model.distill=true", "model.scene_graph=true"]
    port = _free_port()
    cmd = [sys.executable, "-m", "torch.distributed.run", "--nproc_per_node=2", "--master_addr=127.0.0.1",
           f"--master_port={port}", str(REPO / "tests/rl/ddppo_worker.py"), str(tmp_path), *run]
    proc = subprocess.run(cmd, env=python_env(), capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stderr[-4000:]
    a, b = (torch.load(tmp_path / f"rank{r}.pt", weights_only=False) for r in (0, 1))
    assert a["model"].keys() == b["model"].keys()
    for k in a["model"]:
        assert torch.equal(a["model"][k], b["model"][k]), f"{k} differs between the ranks"
    # Training happened: the normaliser has seen the minibatches of both workers.
    assert a["model"]["encoder.normalizer._count"] > 0
    ckpt = torch.load(tmp_path / "run/ckpt/latest.pt", weights_only=False)
    assert ckpt["counters"]["update"] == updates and len(ckpt["rng"]) == 2
    assert all(torch.equal(ckpt["model"][k], a["model"][k]) for k in a["model"])
