"""PPO fine-tuning of an imitation snapshot: ppo.sample_moves (rollouts act as eval.sample_moves does, and
PPO trains the moves only) and ppo.il_coef (the imitation term on the rollout's own states)."""

import math

import pytest
import torch

import torch.nn.functional as F

from rfsg.config import ConfigError, load_config
from rfsg.models import build_policy
from rfsg.models.policy import move_log_probs
from rfsg.rl.config import PPOConfig
from rfsg.rl.ppo import PPO
from tests.rl.helpers import TINY_RUN
from tests.rl.test_ppo import _filled_storage


def test_move_log_probs_by_hand():
    logits = torch.tensor([[3.0, 1.0, 2.0, 0.0], [0.0, 1.0, 2.0, 0.0]])
    logp, ent = move_log_probs(logits, torch.tensor([0, 2]))
    z = math.log(math.e + math.e ** 2 + 1.0)  # the moves' softmax ignores the STOP logit
    assert logp.tolist() == pytest.approx([0.0, 2.0 - z])
    p = [math.exp(v - z) for v in (1.0, 2.0, 0.0)]
    assert ent.tolist() == pytest.approx([0.0, -sum(q * math.log(q) for q in p)])


def _switch_policy():
    cfg = load_config(None, ["model.fusion=film", "model.scene_graph=false", "model.distill=false",
                             "model.supervision=true", "model.stop_switch=true", "env.resolution=64",
                             "env.num_actions=4", "device=cpu"])
    torch.manual_seed(0)
    return build_policy(cfg).eval()


@pytest.mark.parametrize("sample_moves", [True, False])
def test_the_switch_gets_no_policy_gradient_from_move_only_ppo(sample_moves):
    policy = _switch_policy()
    storage = _filled_storage(policy, 6, 2, 64)
    storage.actions[0] = 0  # some STOPs, whose deterministic decision must carry no gradient either
    ppo = PPO(policy, PPOConfig(sample_moves=sample_moves, num_mini_batch=1, entropy_coef=0.1))
    batch = next(storage.minibatches(1))
    policy.train()
    out = ppo.evaluate(batch["obs"], batch["states"], batch["prev_actions"], batch["masks"])
    loss, parts = ppo.loss(out, batch)
    (parts["action_loss"] - 0.1 * parts["entropy"]).backward()
    switch = sum(float(p.grad.abs().sum()) for p in policy.supervision.parameters() if p.grad is not None)
    actor = float(policy.actor.weight.grad[1:].abs().sum())
    assert actor > 0
    if sample_moves:  # log(1 - s) is common to every move and cancels in their softmax, up to rounding
        assert switch < 1e-4 * actor, (switch, actor)
        assert float(policy.actor.weight.grad[0].abs().sum()) == 0.0  # the actor's STOP logit is unused
    else:  # negative control: the full distribution's STOP is the switch, so it gets a policy gradient
        assert switch > 1e-2 * actor, (switch, actor)


def test_rollouts_act_as_evaluation_and_store_the_moves_log_probs(tmp_path):
    from rfsg.rl.trainer import Trainer

    cfg = load_config(None, [*TINY_RUN, f"train.run_dir={tmp_path}", "env.num_actions=4", "train.algo=ppo",
                             "model.fusion=film", "model.scene_graph=false", "model.supervision=true",
                             "model.stop_switch=true", "model.stop_threshold=0.95", "ppo.sample_moves=true",
                             "ppo.num_steps=16", "train.total_frames=64", "train.stop_coef=3"])
    trainer = Trainer(cfg)
    assert trainer.ppo.stop_coef == 3.0  # train.stop_coef reaches the learner
    try:
        trainer.collect_rollout()
        st = trainer.storage
        with torch.no_grad():
            out = trainer.policy.evaluate_sequence(*(st.minibatches(1).__next__()[k]
                                                     for k in ("obs", "states", "prev_actions", "masks")))
    finally:
        trainer.close()
    actions = st.actions.squeeze(-1)
    logp, _ = move_log_probs(out["logits"], actions)
    torch.testing.assert_close(st.log_probs.squeeze(-1), logp, atol=1e-4, rtol=1e-4)
    greedy_stop = out["logits"].argmax(-1) == 0
    assert torch.equal(actions == 0, greedy_stop)  # STOP exactly where it is the greedy decision
    assert (actions > 0).any() and len(set(actions[~greedy_stop].tolist())) > 1  # the moves are drawn


def test_imitation_ppo_adds_the_weighted_imitation_term_after_the_warm_up():
    from rfsg.rl.config import ILConfig
    from rfsg.rl.il import ImitationPPO

    policy = _switch_policy()
    storage = _filled_storage(policy, 6, 2, 64)
    batch = next(storage.minibatches(1))
    expert = torch.randint(0, 4, (6, 2, 1), generator=torch.Generator().manual_seed(3))
    batch["labels"] = {"expert_action": expert}
    cfg = PPOConfig(il_coef=0.5, critic_warmup_updates=1)
    il = ILConfig(inflection_weight=1.0)
    with torch.no_grad():
        out = policy.evaluate_sequence(batch["obs"], batch["states"], batch["prev_actions"], batch["masks"])
        plain, _ = PPO(policy, cfg).loss(out, batch)
        learner = ImitationPPO(policy, cfg, il)
        learner.set_progress(0.0, update=1)
        total, parts = learner.loss(out, batch)
        ce = F.cross_entropy(out["logits"].flatten(0, 1), expert.view(-1))  # weights 1: the plain mean
        assert parts["imitation"].item() == pytest.approx(ce.item(), rel=1e-5)
        assert total.item() == pytest.approx(plain.item() + 0.5 * ce.item(), rel=1e-5)
        learner.set_progress(0.0, update=0)  # the critic warm-up: the value loss alone
        warm, parts = learner.loss(out, batch)
        assert warm.item() == pytest.approx(cfg.value_loss_coef * parts["value_loss"].item(), rel=1e-6)


def test_negative_il_coef_is_an_error_naming_it():
    with pytest.raises(ConfigError, match="'ppo.il_coef' must be >= 0"):
        load_config(None, ["ppo.il_coef=-1"])


def test_make_learner_builds_what_the_config_names():
    from rfsg.rl.il import DAgger, ImitationPPO, make_learner

    policy = _switch_policy()
    kinds = {overrides: type(make_learner(policy, load_config(None, list(overrides))))
             for overrides in [("train.algo=il",), ("ppo.il_coef=0.5",), ()]}
    assert kinds == {("train.algo=il",): DAgger, ("ppo.il_coef=0.5",): ImitationPPO, (): PPO}


@pytest.mark.parametrize("frozen", [["encoder", "supervision"], []])
def test_frozen_modules_keep_their_weights_and_statistics_and_the_rest_learns(tmp_path, frozen):
    """train.frozen: with the encoder and the supervision head frozen the stop switch's inputs and weights stay
    bit-equal through PPO updates (the encoder's running input statistics too), while the actor learns; the
    control (nothing frozen) moves the encoder."""
    from rfsg.rl.trainer import Trainer

    cfg = load_config(None, [*TINY_RUN, f"train.run_dir={tmp_path}", "env.num_actions=4", "train.algo=ppo",
                             "model.fusion=film", "model.scene_graph=false", "model.supervision=true",
                             "model.stop_switch=true", "model.stop_threshold=0.95", "ppo.sample_moves=true",
                             "ppo.num_steps=8", "train.total_frames=32", f"train.frozen={frozen}"])
    trainer = Trainer(cfg)
    try:
        before = {k: v.clone() for k, v in trainer.policy.state_dict().items()}
        trainer.train()  # 2 updates
        after = trainer.policy.state_dict()
    finally:
        trainer.close()
    moved = {k for k in before if not torch.equal(before[k], after[k])}
    assert any(k.startswith("actor.") for k in moved)
    if frozen:
        assert not any(k.startswith(("encoder.", "supervision.")) for k in moved), sorted(moved)
    else:
        assert any(k.startswith("encoder.") and "normalizer" not in k for k in moved)
        assert any(k.startswith("encoder.") and "normalizer" in k for k in moved)  # its input statistics


def test_an_unknown_frozen_module_is_named(tmp_path):
    from rfsg.rl.trainer import Trainer

    cfg = load_config(None, [*TINY_RUN, f"train.run_dir={tmp_path}", "model.scene_graph=false", "train.frozen=[encodr]"])
    with pytest.raises(ConfigError, match=r"encodr.*encoder"):
        Trainer(cfg)


@pytest.mark.parametrize("scale", [0.1, 1.0])
def test_encoder_lr_scale_moves_the_encoder_by_that_fraction_of_the_rest(scale):
    """ppo.encoder_lr_scale: Adam's first step moves each parameter by lr x g / (|g| + eps), i.e. by lr
    where its gradient is not tiny, so the largest change is lr for the core and heads and scale x lr for
    the encoder; scale 1 is the control (one group)."""
    policy = _switch_policy()
    storage = _filled_storage(policy, 6, 2, 64)
    lr = 1e-3
    ppo = PPO(policy, PPOConfig(lr=lr, encoder_lr_scale=scale, num_mini_batch=1, ppo_epochs=1))
    ppo.set_progress(0.0, update=0)
    assert ppo.lr == lr and len(ppo.optimizer.param_groups) == (2 if scale < 1 else 1)
    before = {n: p.detach().clone() for n, p in policy.named_parameters()}
    assert ppo.update(storage)["skipped"] == 0.0
    moved = {n: float((p.detach() - before[n]).abs().max()) for n, p in policy.named_parameters()}
    encoder = max(v for n, v in moved.items() if n.startswith("encoder."))
    rest = max(v for n, v in moved.items() if not n.startswith("encoder."))
    assert rest == pytest.approx(lr, rel=1e-3)
    assert encoder == pytest.approx(scale * lr, rel=1e-2)  # its gradients are small: eps shows at 1e-3


@pytest.mark.parametrize("scale", [0.0, -0.5, 1.5])
def test_an_encoder_lr_scale_outside_0_1_is_named(scale):
    with pytest.raises(ConfigError, match=r"'ppo.encoder_lr_scale' must lie in \(0, 1\]"):
        load_config(None, [f"ppo.encoder_lr_scale={scale}"])


def test_stop_coef_weights_the_stop_term_alone_by_hand():
    """train.stop_coef: the STOP-success term of the supervision loss (a BCE over every step) times
    supervision_coef x stop_coef; the other parts keep supervision_coef (control: stop_coef 1)."""
    from rfsg.rl.ppo import supervision_terms

    g = torch.Generator().manual_seed(0)
    pred = torch.randn(5, 3, 6, generator=g)
    target = torch.cat([torch.rand(5, 3, 5, generator=g), (torch.rand(5, 3, 1, generator=g) > 0.7).float()], -1)
    out, batch = {"supervision": pred}, {"labels": {"goal_relative": target}}
    p, y = torch.sigmoid(pred[..., 5]), target[..., 5]
    bce = float(-(y * p.log() + (1 - y) * (1 - p).log()).mean())
    plain, weighted = supervision_terms(out, batch, 2.0), supervision_terms(out, batch, 2.0, stop_coef=5.0)
    assert plain["supervision_stop"].item() == pytest.approx(2.0 * bce, rel=1e-5)
    assert weighted["supervision_stop"].item() == pytest.approx(10.0 * bce, rel=1e-5)
    for k in ("distance", "position", "heading"):
        assert weighted[f"supervision_{k}"].item() == plain[f"supervision_{k}"].item() > 0


def test_a_negative_stop_coef_is_named():
    with pytest.raises(ConfigError, match="'train.stop_coef' must be >= 0"):
        load_config(None, ["train.stop_coef=-1"])
