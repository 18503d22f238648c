"""Kill-and-resume: a run SIGKILLed after a checkpoint and resumed makes exactly the updates of an
uninterrupted run (same weights, optimizer state and counters, bit for bit on CPU with one thread)."""

import signal
import subprocess
import sys
import time

import pytest
import torch

from rfsg.config import ConfigError, load_config
from rfsg.rl.trainer import check_resume_config
from rfsg.config import config_to_dict
from tests.rl.helpers import TINY_RUN, python_env

UPDATES = 4


def _train_cmd(run_dir, *extra):
    return [sys.executable, "-m", "rfsg", "train", *TINY_RUN, f"train.run_dir={run_dir}",
            f"train.total_frames={UPDATES * 2 * 8}", "train.checkpoint_interval=1", "ppo.lr=0.001", *extra]


ALGOS = {"ppo": [], "il": ["train.algo=il", "model.supervision=true", "il.beta_frames=32"],
         "il_buffer": ["train.algo=il", "model.supervision=true", "il.beta_frames=32", "il.buffer_episodes=8",
                       "il.buffer_passes=2"]}


@pytest.mark.slow
@pytest.mark.parametrize("algo", ALGOS)
def test_sigkill_then_resume_equals_uninterrupted(tmp_path, algo):
    a_dir, b_dir = tmp_path / "a", tmp_path / "b"
    extra = ALGOS[algo]  # il: beta crosses from expert to policy actions across the kill
    full = subprocess.run(_train_cmd(a_dir, *extra), env=python_env(), capture_output=True, text=True, timeout=240)
    assert full.returncode == 0, full.stderr[-3000:]

    killed = subprocess.Popen(_train_cmd(b_dir, *extra), env=python_env(), stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    target = b_dir / "ckpt" / "ckpt.0000002.pt"
    deadline = time.time() + 240
    while not target.exists() and killed.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    killed.send_signal(signal.SIGKILL)
    killed.wait()
    assert target.exists(), "the run ended before its second checkpoint"
    saved = torch.load(b_dir / "ckpt/latest.pt", weights_only=False)["counters"]["update"]
    # latest.pt is swapped in just after the numbered file appears, so the kill may still find update 1
    assert 1 <= saved < UPDATES, "the kill must land before the run finished"

    resumed = subprocess.run(_train_cmd(b_dir, *extra, "--resume"), env=python_env(), capture_output=True, text=True,
                             timeout=240)
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    a = torch.load(a_dir / "ckpt/latest.pt", weights_only=False)
    b = torch.load(b_dir / "ckpt/latest.pt", weights_only=False)
    assert a["counters"]["update"] == b["counters"]["update"] == UPDATES
    assert a["counters"]["frames"] == b["counters"]["frames"]
    for k in a["model"]:
        assert torch.equal(a["model"][k], b["model"][k]), f"{k} differs after resume"
    for k, state in a["optimizer"]["state"].items():
        assert torch.equal(state["exp_avg_sq"], b["optimizer"]["state"][k]["exp_avg_sq"])
    assert a["window"] == b["window"]
    # The metrics file continues: every update appears, the resumed ones after the killed run's.
    updates = [int(line.split('"update": ')[1].split(",")[0]) for line in open(b_dir / "metrics.jsonl")]
    assert updates[-1] == UPDATES and set(range(1, UPDATES + 1)) <= set(updates)


def test_resume_refuses_a_changed_config():
    cfg = load_config(None, ["ppo.lr=0.001"])
    saved = config_to_dict(load_config(None, []))
    with pytest.raises(ConfigError, match=r"ppo.lr: checkpoint 0.00025, now 0.001"):
        check_resume_config(saved, cfg)
    check_resume_config(saved, load_config(None, ["train.total_frames=5"]))  # allowed: extends the run


def test_unknown_config_key_lists_valid_keys():
    with pytest.raises(ConfigError, match="Did you mean 'num_envs'.*Valid keys here: algo, supervision_coef, stop_coef, num_envs, total_frames"):
        load_config(None, ["train.num_env=4"])
    with pytest.raises(ConfigError, match="must not exceed train.num_envs"):
        from rfsg.rl.trainer import Trainer

        Trainer(load_config(None, ["train.num_envs=1", "ppo.num_mini_batch=2"]))


def test_cli_reports_config_errors(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "rfsg", "train", "ppo.clipp=0.1"], env=python_env(),
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "unknown config key 'ppo.clipp'" in proc.stderr and "Did you mean 'clip'" in proc.stderr
