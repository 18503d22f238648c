"""Imitation (rfsg.rl.il): the beta schedule, inflection weights and the loss by hand, bad settings,
DAgger's executed actions in a real trainer, and PPO's fine-tuning warm-ups."""

import math

import pytest
import torch
import torch.nn.functional as F

from rfsg.config import ConfigError, load_config
from rfsg.rl.config import ILConfig
from rfsg.rl.il import beta, il_loss, imitation_term, inflection_weights
from tests.rl.helpers import TINY_RUN


def test_beta_schedule():
    cfg = ILConfig(beta_start=1.0, beta_end=0.2, beta_frames=100)
    assert [beta(cfg, f) for f in (0, 50, 100, 1000)] == pytest.approx([1.0, 0.6, 0.2, 0.2])
    assert beta(ILConfig(beta_start=1.0, beta_end=0.3, beta_frames=0), 0) == 0.3


@pytest.mark.parametrize("key,value", [("il.beta_start", "1.5"), ("il.beta_end", "-0.1")])
def test_beta_outside_unit_interval_is_an_error_naming_the_value(key, value):
    with pytest.raises(ConfigError, match=rf"'{key}' is a probability.*{value}"):
        load_config(None, [f"{key}={value}"])


def test_unknown_algo_is_an_error():
    with pytest.raises(ConfigError, match="'train.algo' must be ppo or il, got 'bc'"):
        load_config(None, ["train.algo=bc"])


def test_inflection_weights_by_hand():
    # env 0: F F L L F with an episode start at t = 3; env 1: all FORWARD
    expert = torch.tensor([[1, 1], [1, 1], [2, 1], [2, 1], [1, 1]]).unsqueeze(-1)
    masks = torch.tensor([[0, 0], [1, 1], [1, 1], [0, 1], [1, 1]], dtype=torch.float32).unsqueeze(-1)
    w = inflection_weights(expert, masks, 3.0)[..., 0]
    assert w[:, 0].tolist() == [3.0, 1.0, 3.0, 3.0, 3.0]
    assert w[:, 1].tolist() == [3.0, 1.0, 1.0, 1.0, 1.0]


def test_loss_by_hand():
    # one env, 4 steps: expert STOP STOP LEFT LEFT, an episode start at t = 0. Inflections (weight 2) at
    # t = 0 (the start) and t = 2 (the label changes); t = 1 and t = 3 weigh 1, so the weighted mean
    # differs from the plain mean.
    rows = [[2.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.5, 0.0, 3.0, 0.0], [0.0, 0.0, 0.0, 2.5]]
    targets = [0, 0, 2, 2]
    logits = torch.tensor(rows).view(4, 1, 4).requires_grad_()
    out = {"logits": logits, "value": torch.tensor([1.0, 0.0, 2.0, 0.0]).view(4, 1, 1),
           "aux_losses": {"distill": torch.tensor(0.5)}}
    batch = {"labels": {"expert_action": torch.tensor(targets).view(4, 1, 1)},
             "masks": torch.tensor([0.0, 1.0, 1.0, 1.0]).view(4, 1, 1),
             "returns": torch.tensor([3.0, 0.0, 0.0, 1.0]).view(4, 1, 1)}

    def ce(row, target, ls=0.1):
        logp = F.log_softmax(torch.tensor(row), -1)
        return -((1 - ls) * logp[target] + ls * logp.mean()).item()

    ces = [ce(r, t) for r, t in zip(rows, targets)]
    weighted = (2 * ces[0] + ces[1] + 2 * ces[2] + ces[3]) / 6
    plain = sum(ces) / 4
    assert abs(weighted - plain) > 0.05  # the case tells the weighted mean from the plain one

    def check(inflection_weight):
        cfg = ILConfig(inflection_weight=inflection_weight, label_smoothing=0.1, value_loss_coef=0.5)
        total, parts = il_loss(out, batch, cfg)
        value = 0.5 * (4.0 + 0.0 + 4.0 + 1.0) / 4
        ok = (parts["action_loss"].item() == pytest.approx(weighted, rel=1e-6)
              and total.item() == pytest.approx(weighted + 0.5 * value + 0.5, rel=1e-6))
        return ok, parts

    ok, parts = check(2.0)
    assert ok, parts
    assert parts["value_loss"].item() == pytest.approx(0.5 * (4.0 + 0.0 + 4.0 + 1.0) / 4)
    assert parts["accuracy"].item() == 0.5  # argmax 0, 1, 2, 3 against 0, 0, 2, 2
    # negative control: the unweighted loss (inflection weights dropped) is the plain mean and fails
    ok_unweighted, parts_unweighted = check(1.0)
    assert parts_unweighted["action_loss"].item() == pytest.approx(plain, rel=1e-6)
    assert not ok_unweighted


def test_near_goal_weight_by_hand():
    # one env, 4 steps, all FORWARD after the start (inflection weight 2 at t = 0 only), the goal 3.0, 0.5, 0.99
    # and 1.0 m away: with near_goal_weight 4 within 1 m, t = 1 and t = 2 weigh 4 and t = 3 (at the boundary) 1
    rows = [[0.0, 2.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.5, 0.0], [0.0, 0.3, 0.0, 0.0]]
    logits = torch.tensor(rows).view(4, 1, 4)
    relative = torch.zeros(4, 1, 6)
    relative[:, 0, 0] = torch.tensor([3.0, 0.5, 0.99, 1.0])
    batch = {"labels": {"expert_action": torch.ones(4, 1, 1, dtype=torch.long), "goal_relative": relative},
             "masks": torch.tensor([0.0, 1.0, 1.0, 1.0]).view(4, 1, 1)}
    ces = [-F.log_softmax(torch.tensor(r), -1)[1].item() for r in rows]
    by_hand = (2 * ces[0] + 4 * ces[1] + 4 * ces[2] + ces[3]) / 11
    cfg = ILConfig(inflection_weight=2.0, near_goal_weight=4.0, near_goal_distance=1.0)
    assert imitation_term({"logits": logits}, batch, cfg).item() == pytest.approx(by_hand, rel=1e-6)
    plain = (2 * ces[0] + ces[1] + ces[2] + ces[3]) / 5
    assert abs(by_hand - plain) > 0.05  # the case tells the weighted term from the one without it
    off = imitation_term({"logits": logits}, {**batch, "labels": {"expert_action": batch["labels"]["expert_action"]}},
                         ILConfig(inflection_weight=2.0))
    assert off.item() == pytest.approx(plain, rel=1e-6)  # weight 1 reads no goal_relative


def test_near_goal_moves_loss_by_hand_reaches_the_moves_only():
    # one env, 4 steps of a stop-switch policy: STOP probability s_t, moves softmax p_t. Expert FORWARD (1) at
    # 0.5 m, STOP at 0.3 m (not a move), LEFT (2) at 0.8 m, RIGHT (3) at 2.0 m (not near): the term is the mean
    # of -log p_0[FORWARD - 1] and -log p_2[LEFT - 1], whatever s is
    from rfsg.models.policy import stop_switch_log_probs

    moves = torch.tensor([[0.5, 1.0, -1.0], [0.0, 0.0, 0.0], [2.0, -0.5, 0.3], [0.0, 1.0, 2.0]]).view(4, 1, 3)
    switch = torch.tensor([1.5, -2.0, 0.7, 0.0]).view(4, 1).requires_grad_()
    logits = stop_switch_log_probs(torch.cat([torch.zeros(4, 1, 1), moves], -1), switch, 0.5)
    expert = torch.tensor([1, 0, 2, 3]).view(4, 1, 1)
    relative = torch.zeros(4, 1, 6)
    relative[:, 0, 0] = torch.tensor([0.5, 0.3, 0.8, 2.0])
    p = F.log_softmax(moves, -1)
    by_hand = -(p[0, 0, 0] + p[2, 0, 1]).item() / 2
    cfg = ILConfig(inflection_weight=1.0, near_goal_moves_coef=2.0)
    batch = {"labels": {"expert_action": expert, "goal_relative": relative}, "masks": torch.ones(4, 1, 1)}
    from rfsg.rl.il import imitation_loss, near_goal_moves_loss
    loss = near_goal_moves_loss(logits, expert, relative[..., :1], cfg)
    assert loss.item() == pytest.approx(by_hand, rel=1e-6)
    loss.backward()
    assert switch.grad.abs().max().item() < 1e-6  # the STOP switch gets no gradient from it
    term = imitation_term({"logits": logits}, batch, cfg)
    assert term.item() == pytest.approx(imitation_loss(logits, expert, batch["masks"], cfg).item() + 2 * by_hand,
                                        rel=1e-6)


@pytest.mark.parametrize("overrides,match", [
    (["il.near_goal_weight=0"], r"'il.near_goal_weight' \(0.0\) and 'il.near_goal_distance' \(1.0\) must be positive"),
    (["il.near_goal_weight=3", "il.teacher=x.pt"],
     r"'il.near_goal_weight' \(3.0\) and 'il.near_goal_moves_coef' \(0.0\) weight the expert's.*x.pt"),
    (["il.near_goal_moves_coef=-1"], r"'il.near_goal_moves_coef' must be >= 0 \(0 = none\), got -1.0")])
def test_bad_near_goal_settings_are_errors_naming_them(overrides, match):
    with pytest.raises(ConfigError, match=match):
        load_config(None, overrides)


def _trainer(tmp_path, *overrides):
    from rfsg.rl.trainer import Trainer

    cfg = load_config(None, [*TINY_RUN, f"train.run_dir={tmp_path}", "env.num_actions=4", "train.algo=il",
                             "ppo.num_steps=16", "train.total_frames=64", *overrides])
    return Trainer(cfg)


@pytest.mark.parametrize("b", [1.0, 0.0])
def test_dagger_executes_the_expert_with_probability_beta(tmp_path, b):
    trainer = _trainer(tmp_path, f"il.beta_start={b}", f"il.beta_end={b}", "il.beta_frames=0")
    try:
        trainer.collect_rollout()
        st = trainer.storage
        same = (st.actions == st.labels["expert_action"][:-1]).float().mean().item()
        # continue_after_wrong_stop: a STOP is only ever executed where the expert stops too
        assert torch.all(st.labels["expert_action"][:-1][st.actions == 0] == 0)
        # the stored previous action of each step is the executed one
        assert torch.equal(st.prev_actions[1:][st.masks[1:] > 0], st.actions[st.masks[1:] > 0])
    finally:
        trainer.close()
    if b == 1.0:
        assert same == 1.0
    else:  # an untrained policy's samples agree with the expert about as often as chance
        assert same < 0.6


def test_missing_expert_labels_name_the_backend(tmp_path):
    trainer = _trainer(tmp_path)
    try:
        with pytest.raises(ConfigError, match="env backend 'miniworld' gives no \\['expert_action'\\]"):
            trainer._labels({"goal_relative": [[0.0] * 6] * 2})
    finally:
        trainer.close()


def test_critic_warmup_moves_only_the_critic_then_lr_ramps():
    from rfsg.models import build_policy
    from rfsg.rl.ppo import PPO
    from tests.rl.test_ppo import _filled_storage

    cfg = load_config(None, ["env.resolution=64", "env.num_actions=4", "model.fusion=film", "model.distill=false",
                             "model.scene_graph=false", "ppo.critic_warmup_updates=1", "ppo.lr_warmup_updates=3",
                             "ppo.lr=1e-3", "ppo.ppo_epochs=1", "ppo.num_mini_batch=1"])
    torch.manual_seed(0)
    policy = build_policy(cfg)
    ppo = PPO(policy, cfg.ppo)
    storage = _filled_storage(policy, 6, 2, 64)
    before = {k: v.clone() for k, v in policy.state_dict().items()}
    ppo.set_progress(0.0, update=0)
    ppo.update(storage)
    changed = {k for k, v in policy.state_dict().items() if not torch.equal(v, before[k])}
    assert {k for k in changed if not k.startswith("encoder.normalizer")} == {"critic.weight", "critic.bias"}
    lrs = []
    for update in range(1, 6):
        ppo.set_progress(0.0, update=update)
        lrs.append(ppo.lr)
        assert ppo.frozen == []
    assert lrs == pytest.approx([0.25e-3, 0.5e-3, 0.75e-3, 1e-3, 1e-3])
    assert math.isclose(ppo.cfg.lr, 1e-3)
