"""pretrain.trainable=fusion: RFSG's fusions fitted to a FiLM model's fused maps, the rest loaded and frozen
(rfsg.rl.fusion_fit)."""

import numpy as np
import pytest
import torch

from rfsg.config import load_config
from rfsg.errors import ConfigError
from rfsg.models import build_policy
from rfsg.rl.checkpoint import init_from, load_checkpoint, load_policy
from rfsg.rl.fusion_fit import fusion_losses, normalized_mse
from rfsg.rl.pretrain import ViewPairs, fusion_r2, pair_inputs, pretrain, sample_batch
from tests.rl.test_pretrain_shared_view import TINY

FIT = ["pretrain.trainable=fusion", "pretrain.action_coef=0", "model.fusion=rfsg", "train.init_keep_actions=true",
       "train.init_reset_critic=false"]
STEPS = 150


def test_normalized_mse_by_hand():
    target = torch.tensor([[1.0, 2.0], [3.0, 6.0]])  # variances over the batch 1 and 4, mean 2.5
    pred = target + torch.tensor([[1.0, 0.0], [1.0, 0.0]])  # squared error 0.5 on average
    assert normalized_mse(pred, target).item() == pytest.approx(0.2)
    assert normalized_mse(target.mean(0, keepdim=True).expand_as(target), target).item() == pytest.approx(1.0)
    assert normalized_mse(target, target).item() == 0.0


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A FiLM teacher (a few pretraining steps) and an RFSG student fitted to it for STEPS steps, measured on
    the pairs it was fitted on."""
    root = tmp_path_factory.mktemp("fusion_fit")
    common = [*TINY, f"pretrain.cache_dir={root / 'pairs'}", "pretrain.eval_interval=1000"]
    teacher = pretrain(load_config(None, [*common, f"train.run_dir={root / 'film'}", "pretrain.steps=4",
                                          "pretrain.checkpoint_interval=4", "pretrain.lr=2e-3"]))
    fitted = pretrain(load_config(None, [*common, *FIT, f"train.run_dir={root / 'rfsg'}", f"train.init_from={teacher}",
                                         f"pretrain.steps={STEPS}", f"pretrain.checkpoint_interval={STEPS}",
                                         "pretrain.lr=3e-3", "pretrain.warmup_steps=5"]))
    cfg = load_config(None, [*common, *FIT])
    pairs = next(ViewPairs.load(p) for p in sorted((root / "pairs").glob("pairs_train_*.npz")))  # the fitted pairs
    rng = np.random.default_rng(0)
    batches = [sample_batch(pairs, rng, 4, 6, 0.35, 1.0, 8.0) for _ in range(3)]
    return teacher, fitted, cfg, pairs, batches


def test_the_fitted_fusions_reproduce_the_teachers_maps_beyond_the_fresh_ones(runs):
    teacher_path, fitted_path, cfg, pairs, batches = runs
    teacher, _ = load_policy(teacher_path, "cpu")
    fitted, _ = load_policy(fitted_path, "cpu")
    fresh = build_policy(cfg, device="cpu").eval()  # the control: the same load, no fitting
    init_from(fresh, teacher_path, skip=())
    before = fusion_r2(fresh, teacher, pairs, batches, "cpu")
    after = fusion_r2(fitted, teacher, pairs, batches, "cpu")
    assert set(after) == {f"{t}{g}" for t in ("stage1", "stage2", "stage3", "stage4", "embedding", "supervision")
                          for g in ("", "_goal")}
    for k in after:  # measured: every term gains 0.4 to 48 (the fresh head's R^2 is -47)
        assert after[k] > before[k] + 0.2, (k, before[k], after[k])
    # what the heads read: measured 0.85 / 0.90 for the embedding and the head, their goal contrasts 0.90 / 0.94
    assert min(after["embedding"], after["supervision"], after["embedding_goal"], after["supervision_goal"]) > 0.6, after


def test_only_the_fusions_move(runs):
    teacher_path, fitted_path, *_ = runs
    teacher, fitted = load_checkpoint(teacher_path)["model"], load_checkpoint(fitted_path)["model"]
    shared = [k for k in fitted if k in teacher]
    assert len(shared) > 50 and not any(k.startswith("encoder.fusions.") for k in shared)
    for k in shared:  # the input statistics too: the frozen policy is in eval mode
        torch.testing.assert_close(fitted[k], teacher[k], rtol=0, atol=0, msg=k)


def test_identical_fusions_have_zero_loss_and_others_do_not(runs):
    teacher_path, _, cfg, pairs, batches = runs
    teacher, _ = load_policy(teacher_path, "cpu")
    twin, _ = load_policy(teacher_path, "cpu")
    goal_ids, rows, _, _ = batches[0]
    same = fusion_losses(twin, teacher, *pair_inputs(pairs, goal_ids, rows, "cpu"))
    assert all(v.item() == 0.0 for v in same.values()), same
    other = build_policy(cfg, device="cpu").eval()
    init_from(other, teacher_path, skip=())
    assert all(v.item() > 0.1 for v in fusion_losses(other, teacher, *pair_inputs(pairs, goal_ids, rows, "cpu")).values())


@pytest.mark.parametrize("extra, match", [
    ([], "set train.init_from"),
    (["pretrain.action_coef=1", "train.init_from=x.pt"], "action_coef"),
    (["train.init_from=x.pt", "pretrain.fusion_also=[encoder.compresion]"], "encoder.compresion"),
    (["train.init_from=x.pt", "pretrain.trainable=all", "pretrain.action_coef=1",
      "pretrain.fusion_also=[encoder.compression]"], "trainable=fusion"),
    (["train.init_from=x.pt", "pretrain.fusion_switch_coef=-1"], ">= 0"),
    (["train.init_from=x.pt", "pretrain.trainable=all", "pretrain.action_coef=1", "pretrain.fusion_switch_coef=1"],
     "trainable=fusion")])
def test_bad_fit_config_is_named(tmp_path, extra, match):
    with pytest.raises(ConfigError, match=match):
        pretrain(load_config(None, [*TINY, *FIT, *extra, f"train.run_dir={tmp_path}"]))


@pytest.mark.parametrize("own_teacher", [True, False])
def test_fusion_teacher_names_the_teacher_apart_from_init_from(runs, tmp_path, own_teacher):
    """Going on from a fit: train.init_from the fit, pretrain.fusion_teacher the teacher. Without it the
    fit's own maps are the target (R^2 exactly 1 at a vanishing learning rate, the control)."""
    import json

    teacher_path, fitted_path, *_ = runs
    cache = next(p for p in teacher_path.parents if (p / "pairs").is_dir()) / "pairs"
    extra = [] if own_teacher else [f"pretrain.fusion_teacher={teacher_path}"]
    pretrain(load_config(None, [*TINY, *FIT, *extra, f"pretrain.cache_dir={cache}", f"train.run_dir={tmp_path}",
                                f"train.init_from={fitted_path}", "pretrain.steps=1", "pretrain.lr=1e-30"]))
    row = json.loads((tmp_path / "metrics.jsonl").read_text().splitlines()[-1])
    r2 = row["val/fusion_r2_embedding"]
    assert (r2 == pytest.approx(1.0, abs=1e-6)) if own_teacher else (r2 < 0.99), r2


def test_a_fit_on_the_students_own_rollouts_fits_them_better(runs, tmp_path):
    """pretrain.rollout_policy: the fitted student's own training episodes as the pairs of a fit that goes on
    from it; on those frames the fit's R^2 gains over the student's (the frames are cached for the next run)."""
    teacher_path, fitted_path, *_ = runs
    cfg = load_config(None, [*TINY, *FIT, f"pretrain.cache_dir={tmp_path / 'cache'}", f"train.run_dir={tmp_path / 'run'}",
                             f"train.init_from={fitted_path}", f"pretrain.fusion_teacher={teacher_path}",
                             f"pretrain.rollout_policy={fitted_path}", "pretrain.rollout_frames=80",
                             "pretrain.rollout_envs=2", "pretrain.steps=60", "pretrain.lr=3e-3",
                             "pretrain.warmup_steps=5", "pretrain.eval_interval=1000", "pretrain.checkpoint_interval=60"])
    refit = pretrain(cfg)
    cached = list((tmp_path / "cache").glob("rollouts_80_*.npz"))
    assert len(cached) == 1
    pairs = ViewPairs.load(cached[0])
    assert 0 < len(pairs.obs) <= 80 and (pairs.action == -1).all()
    teacher, _ = load_policy(teacher_path, "cpu")
    rng = np.random.default_rng(1)
    batches = [sample_batch(pairs, rng, 4, 6, 0.35, 1.0, 8.0) for _ in range(3)]
    before = fusion_r2(load_policy(fitted_path, "cpu")[0], teacher, pairs, batches, "cpu")
    after = fusion_r2(load_policy(refit, "cpu")[0], teacher, pairs, batches, "cpu")
    for k in after:  # measured: every term gains 0.15 to 4.3 (the student's own R^2 is below 0 on these frames)
        assert after[k] > before[k] + 0.1, (k, before[k], after[k])


def test_fusion_fit_frames_scores_the_teacher_itself_one_and_the_fit_below(runs, capsys):
    """benchmarks/fusion_fit_frames.py on the fitted student's own val frames: the teacher as its own student
    is the control (R^2 exactly 1 on every term), the fitted student is below it."""
    import importlib.util
    from pathlib import Path

    spec = importlib.util.spec_from_file_location("fusion_fit_frames", Path(__file__).parents[2] / "benchmarks" / "fusion_fit_frames.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    teacher_path, fitted_path, *_ = runs
    bench.main(["--teacher", str(teacher_path), "--frames-of", str(fitted_path), "--student", f"itself={teacher_path}",
                "--student", f"fitted={fitted_path}", "--frames", "60", "--envs", "2", "--batches", "2"])
    rows = {line.split(" | ")[0].strip("| "): line for line in capsys.readouterr().out.splitlines() if line.startswith("| ")}
    assert rows["itself"].count("1.000 (1.000)") == 3, rows["itself"]
    assert "1.000 (1.000)" not in rows["fitted"], rows["fitted"]


def test_fusion_also_trains_the_named_modules_beside_the_fusions_and_nothing_else(runs, tmp_path):
    teacher_path, fitted_path, *_ = runs
    cache = next(p for p in teacher_path.parents if (p / "pairs").is_dir()) / "pairs"
    also = ["encoder.compression", "encoder.visual_fc"]
    out = pretrain(load_config(None, [*TINY, *FIT, f"pretrain.cache_dir={cache}", f"train.run_dir={tmp_path}",
                                      f"train.init_from={fitted_path}", f"pretrain.fusion_teacher={teacher_path}",
                                      f"pretrain.fusion_also={also}", "pretrain.steps=5", "pretrain.lr=3e-3"]))
    start, after = load_checkpoint(fitted_path)["model"], load_checkpoint(out)["model"]
    moved = {k.split(".")[1] for k in after if k.startswith("encoder.") and not torch.equal(after[k], start[k])}
    assert moved == {"fusions", "compression", "visual_fc"}, moved
    assert all(torch.equal(after[k], start[k]) for k in after if not k.startswith(("encoder.fusions.",
               "encoder.compression.", "encoder.visual_fc.")))


def test_switch_kl_by_hand():
    from rfsg.rl.fusion_fit import switch_kl

    teacher = torch.tensor([0.0, 0.0])  # p = 0.5
    assert switch_kl(teacher, teacher).item() == pytest.approx(0.0, abs=1e-7)
    # q = 0.75 on the second: KL = 0.5 ln(0.5 / 0.75) + 0.5 ln(0.5 / 0.25) = 0.5 ln(4 / 3), averaged with 0
    student = torch.tensor([0.0, float(np.log(3.0))])
    assert switch_kl(student, teacher).item() == pytest.approx(0.25 * np.log(4 / 3), rel=1e-5)
    # a confident teacher: the same logit error costs more where the student crosses to the other side
    far = torch.tensor([-6.0])
    assert switch_kl(torch.tensor([0.0]), far).item() > 10 * switch_kl(torch.tensor([-4.0]), far).item()


def test_the_switch_term_is_the_weighted_kl_of_both_halves_and_zero_for_a_twin(runs):
    """pretrain.fusion_switch_coef: "switch" is the weight x switch_kl of the two heads' STOP logits over the
    batch under its own goals and under the next goals (computed here apart), 0 for a twin of the teacher, and
    absent at weight 0."""
    import copy

    from rfsg.models.supervision import STOP_SUCCESS
    from rfsg.rl.fusion_fit import fused_maps, switch_kl

    teacher_path, fitted_path, cfg, pairs, batches = runs
    teacher, _ = load_policy(teacher_path, "cpu")
    student, _ = load_policy(fitted_path, "cpu")
    obs, goal_index = pair_inputs(pairs, *batches[0][:2], "cpu")
    assert "switch" not in fusion_losses(student, teacher, obs, goal_index)
    assert fusion_losses(copy.deepcopy(teacher), teacher, obs, goal_index, switch_coef=5.0)["switch"].item() == 0.0
    both = torch.cat([goal_index, (goal_index + 1) % (int(goal_index.max()) + 1)])
    doubled = {**obs, "rgb": torch.cat([obs["rgb"], obs["rgb"]])}
    with torch.no_grad():
        s = student.supervision(fused_maps(student, doubled, both)[1])[:, STOP_SUCCESS]
        t = teacher.supervision(fused_maps(teacher, doubled, both)[1])[:, STOP_SUCCESS]
        got = fusion_losses(student, teacher, obs, goal_index, switch_coef=7.0)["switch"]
    assert got.item() == pytest.approx(7.0 * switch_kl(s, t).item(), rel=1e-5) and got.item() > 0

