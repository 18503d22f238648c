"""``rfsg bench train``: one run times today's PPO loop and the IL loop side by side, end to end
(real trainer, real MiniWorld envs) and learner-only (timings themselves are never asserted)."""

import json

from rfsg.cli import main
from rfsg.config import load_config
from tests.rl.helpers import REPO


def test_bench_train_times_ppo_and_il_end_to_end_and_learner(tmp_path, capsys):
    out = tmp_path / "train.json"
    assert main(["bench", "train", "--configs", str(REPO / "configs/tiny.yaml"), "--resolutions", "64",
                 "--updates", "1", "--bf16", "off", "--num-envs", "2", "--num-steps", "4", "--threads", "1",
                 "--rollout-threads", "1", "--json", str(out)]) == 0
    rows = json.loads(out.read_text())
    assert sorted((r["kind"], r["algo"]) for r in rows) == [
        ("end_to_end", "il"), ("end_to_end", "il_buffer"), ("end_to_end", "ppo"),
        ("learner", "il"), ("learner", "il_buffer"), ("learner", "ppo")]
    for r in rows:
        assert r["rollout_threads"] == 1 and r["threads"] == 1 and r["resolution"] == 64
        assert r["update_s"] > 0 and r["peak_rss_mb"] > 0
        if r["kind"] == "end_to_end":
            assert r["rollout_frames_per_s"] > r["frames_per_s"] > 0
        else:
            assert r["samples_per_s"] > 0 and r["bytes_per_step"] > 0
    learner = {r["algo"]: r for r in rows if r["kind"] == "learner"}
    assert learner["il"]["bytes_per_step"] > learner["ppo"]["bytes_per_step"]  # the stored labels
    # every epoch passes over the 4 steps x 2 envs; the buffer adds 4 minibatches of 4 steps x (2 envs / num_mini_batch 2)
    epochs = load_config(REPO / "configs/tiny.yaml").ppo.ppo_epochs
    assert learner["ppo"]["samples_per_update"] == learner["il"]["samples_per_update"] == epochs * 4 * 2
    assert learner["il_buffer"]["samples_per_update"] == epochs * 4 * 2 + 4 * 4 * 1
    end = {r["algo"]: r for r in rows if r["kind"] == "end_to_end"}
    assert end["il"]["samples_per_update"] == epochs * 4 * 2 <= end["il_buffer"]["samples_per_update"]
    assert all(r["learner_samples_per_s"] > 0 for r in end.values())
    printed = capsys.readouterr().out
    assert "end_to_end il " in printed and "learner    ppo" in printed and "learner    il_buffer" in printed


def test_bench_train_rejects_an_unknown_algo(capsys):
    assert main(["bench", "train", "--algos", "ppo,sac"]) == 2
    assert "--algos: unknown ['sac']" in capsys.readouterr().err


def test_a_missing_config_is_named_before_anything_runs(tmp_path, capsys):
    assert main(["bench", "train", "--configs", f"{REPO / 'configs/tiny.yaml'},film"]) == 2
    err = capsys.readouterr().err
    assert "no such config file film" in err and "configs/film.yaml" in err


def test_the_learner_bench_stores_what_the_trainer_stores(tmp_path):
    """The learner-only bench asks rfsg.rl.il.stores_labels, as the trainer does, and with il.teacher also
    stores the teacher's log-probabilities (the imitation term reads them; without them it raised KeyError)."""
    from rfsg.rl import bench
    from rfsg.rl.il import stores_labels

    assert [stores_labels(load_config(None, o)) for o in
            (["train.algo=il"], ["model.supervision=true"], ["ppo.il_coef=0.5"], [])] == [True, True, True, False]
    spec = {"kind": "learner", "algo": "ppo", "resolution": 64, "bf16": False, "num_envs": 2, "num_steps": 4,
            "updates": 1, "threads": 1, "rollout_threads": 1, "device": "cpu"}
    sizes = {}
    for name, extra in (("plain", ""), ("imitation", "ppo:\n  il_coef: 0.5\n"),
                        ("teacher", "ppo:\n  il_coef: 0.5\nil:\n  teacher: unused.pt\n")):
        (tmp_path / f"{name}.yaml").write_text(f"base: {REPO / 'configs/tiny.yaml'}\nmodel:\n  supervision: false\n{extra}")
        sizes[name] = bench._learner({**spec, "config": str(tmp_path / f"{name}.yaml")})["bytes_per_step"]
    num_actions = load_config(REPO / "configs/tiny.yaml").env.num_actions
    assert sizes["imitation"] > sizes["plain"]  # the expert's labels
    assert sizes["teacher"] - sizes["imitation"] >= num_actions * 4  # + one float32 per action
