"""il.teacher (rfsg.rl.teacher): a trained agent labels the imitation term (kickstarting)."""

import math

import pytest
import torch
import torch.nn.functional as F

from rfsg.config import ConfigError, config_to_dict, load_config
from rfsg.models import build_policy
from rfsg.rl.teacher import distillation_loss
from tests.rl.helpers import TINY_RUN

RUN = [*TINY_RUN, "env.num_actions=4", "train.algo=ppo", "model.fusion=film", "model.scene_graph=false",
       "model.supervision=true", "model.stop_switch=true", "ppo.sample_moves=true", "ppo.num_steps=16",
       "train.total_frames=64", "ppo.il_coef=0.5", "ppo.critic_warmup_updates=1"]


def test_distillation_loss_is_the_teachers_kl_by_hand():
    teacher = torch.log(torch.tensor([[[0.5, 0.25, 0.25]], [[0.1, 0.8, 0.1]]]))  # (T=2, N=1, A=3)
    logits = torch.tensor([[[0.0, 0.0, 0.0]], [[1.0, 2.0, 3.0]]])
    q1 = [1 / 3] * 3
    z = math.log(math.e + math.e ** 2 + math.e ** 3)
    q2 = [math.exp(v - z) for v in (1.0, 2.0, 3.0)]
    kl = [sum(p * math.log(p / q) for p, q in zip(ps, qs)) for ps, qs in (([0.5, 0.25, 0.25], q1), ([0.1, 0.8, 0.1], q2))]
    assert distillation_loss(logits, teacher).item() == pytest.approx(sum(kl) / 2, rel=1e-6)
    assert distillation_loss(teacher, teacher).item() == pytest.approx(0.0, abs=1e-7)


def _checkpoint(path, seed):
    cfg = load_config(None, RUN)
    torch.manual_seed(seed)
    torch.save({"model": build_policy(cfg).state_dict(), "config": config_to_dict(cfg)}, path)
    return str(path)


@pytest.mark.parametrize("same", [True, False])
def test_the_stored_teacher_labels_are_its_distribution_on_the_rollouts_own_steps(tmp_path, same):
    """A teacher that is the student itself must give, at every stored step, exactly the distribution the
    learner recomputes for that step (so the labels are aligned with the frames, the executed actions and
    the episode starts); a teacher with other weights (the negative control) must not."""
    from rfsg.rl.trainer import Trainer

    student = _checkpoint(tmp_path / "student.pt", 0)
    teacher = student if same else _checkpoint(tmp_path / "other.pt", 1)
    cfg = load_config(None, [*RUN, f"train.run_dir={tmp_path / 'run'}", f"train.init_from={student}",
                             "train.init_keep_actions=true", f"il.teacher={teacher}", "env.max_steps=5"])
    trainer = Trainer(cfg)
    try:
        trainer.collect_rollout()
        st = trainer.storage
        batch = next(st.minibatches(1))
        with torch.no_grad():
            out = trainer.policy.evaluate_sequence(batch["obs"], batch["states"], batch["prev_actions"], batch["masks"])
            loss, parts = trainer.ppo.loss(out, batch)
    finally:
        trainer.close()
    assert (st.masks[:st.step] == 0).sum() > 2  # several episodes start inside the rollout
    stored = batch["labels"]["teacher_log_probs"]
    recomputed = F.log_softmax(out["logits"].float(), -1)
    if same:
        torch.testing.assert_close(stored, recomputed, atol=1e-4, rtol=1e-4)
        assert parts["imitation"].item() < 1e-6
    else:
        assert (stored - recomputed).abs().max() > 1e-2
        assert parts["imitation"].item() > 1e-4


def test_teacher_errors_name_what_to_change(tmp_path):
    from rfsg.models import build_policy as build
    from rfsg.rl.il import make_learner
    from rfsg.rl.teacher import Teacher

    policy = build(load_config(None, RUN))
    with pytest.raises(ConfigError, match="set ppo.il_coef > 0"):
        make_learner(policy, load_config(None, [*RUN, "ppo.il_coef=0", "il.teacher=x.pt"]))
    with pytest.raises(ConfigError, match="set ppo.il_coef=0, or train.algo=ppo"):
        make_learner(policy, load_config(None, [*RUN, "train.algo=il"]))
    path = _checkpoint(tmp_path / "t.pt", 0)
    with pytest.raises(ConfigError, match="env.resolution=64, this run has 128"):
        Teacher(path, load_config(None, [*RUN, "env.resolution=128"]), "cpu")
