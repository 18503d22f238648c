"""The goal-relative supervision loss against a hand computation, and the head's place in the policy."""

import torch
import torch.nn.functional as F

from rfsg.models import build_policy
from rfsg.models.supervision import DISTANCE_SCALE, supervision_loss
from tests.models.helpers import make_cfg


def test_loss_by_hand():
    pred = torch.tensor([[[0.5, 0.2, -0.1, 1.0, 0.0, 2.0]]])
    target = torch.tensor([[[5.0, 0.0, 10.0, 0.0, 1.0, 1.0]]])
    parts = supervision_loss(pred, target)
    # targets in metres (DISTANCE_SCALE 1): Huber(beta=1) of (0.5 - 5) = 4.0; of (0.2 - 0) = 0.02, of (-0.1 - 10) = 9.6
    assert parts["distance"].item() == 4.0
    assert abs(parts["position"].item() - (0.02 + 9.6) / 2) < 1e-6
    # cos: (1 - 0) -> 0.5; sin: (0 - 1) -> 0.5
    assert abs(parts["heading"].item() - 0.5) < 1e-6
    assert abs(parts["stop"].item() - F.softplus(torch.tensor(-2.0)).item()) < 1e-6
    assert DISTANCE_SCALE == 1.0


def test_the_head_is_off_by_default_and_act_never_uses_it():
    assert build_policy(make_cfg("film", scene_graph=False)).supervision is None
    policy = build_policy(make_cfg("film", scene_graph=False, distill=False, supervision=True)).eval()
    g = torch.Generator().manual_seed(0)
    obs = {"rgb": torch.randint(0, 256, (2, 64, 64, 3), dtype=torch.uint8, generator=g),
           "imagegoal": torch.randint(0, 256, (2, 64, 64, 3), dtype=torch.uint8, generator=g)}
    state = policy.initial_state(2, "cpu")
    before = policy.act(obs, state, torch.zeros(2, 1, dtype=torch.long), torch.zeros(2, 1), deterministic=True)
    with torch.no_grad():
        for p in policy.supervision.parameters():
            p.add_(1.0)
    after = policy.act(obs, state, torch.zeros(2, 1, dtype=torch.long), torch.zeros(2, 1), deterministic=True)
    assert torch.equal(before[0], after[0]) and torch.equal(before[2], after[2])


def test_stop_gate_is_a_product_of_experts_everywhere():
    import pytest

    from rfsg.config import ConfigError
    from rfsg.models.fast import FastPolicy
    from rfsg.models.supervision import STOP_SUCCESS

    with pytest.raises(ConfigError, match="set model.supervision=true"):
        make_cfg("film", scene_graph=False, stop_gate=True)
    torch.manual_seed(0)
    policy = build_policy(make_cfg("film", scene_graph=False, distill=False, supervision=True,
                                   stop_gate=True)).eval()
    g = torch.Generator().manual_seed(1)
    obs = {"rgb": torch.randint(0, 256, (3, 64, 64, 3), dtype=torch.uint8, generator=g),
           "imagegoal": torch.randint(0, 256, (3, 64, 64, 3), dtype=torch.uint8, generator=g),
           "detections": torch.zeros(3, 16, 6), "num_detections": torch.zeros(3, 1, dtype=torch.long),
           "imagegoal_detections": torch.zeros(3, 16, 6),
           "imagegoal_num_detections": torch.zeros(3, 1, dtype=torch.long)}
    state = policy.initial_state(3, "cpu")
    prev, masks = torch.zeros(3, 1, dtype=torch.long), torch.zeros(3, 1)
    with torch.no_grad():
        out, _, visual = policy._step(obs, state, prev, masks)
        gated = policy.action_logits(out, visual)
        plain = policy.actor(out)
        success = torch.sigmoid(policy.supervision(visual)[:, STOP_SUCCESS])
        # pi_gated(a) is proportional to pi(a) * (success if a == STOP else 1)
        expected = torch.softmax(plain, -1) * torch.stack([success, *[torch.ones(3)] * 3], -1)
        torch.testing.assert_close(torch.softmax(gated, -1), expected / expected.sum(-1, keepdim=True))
        # the fast path and the sequence evaluation use the same gated logits
        fast_logits, _, _ = FastPolicy(policy).forward_step(obs, FastPolicy(policy).initial_state(3, "cpu"), prev, masks)
        torch.testing.assert_close(fast_logits, gated, rtol=1e-5, atol=1e-5)
        seq = policy.evaluate_sequence({k: v.unsqueeze(0) for k, v in obs.items()},
                                       {k: v.unsqueeze(0) for k, v in state.items()}, prev.unsqueeze(0),
                                       masks.unsqueeze(0))
        torch.testing.assert_close(seq["logits"][0], gated, rtol=1e-5, atol=1e-5)
