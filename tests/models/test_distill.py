"""SimAM (Eq. 9), the pair loss (Eqs. 8-10) and the direction of the distillation gradient."""

import pytest
import torch

from rfsg.models import build_policy
from rfsg.models.distill import SelfDistillation, simam
from tests.models.helpers import make_cfg, random_obs


def simam_by_hand(x, lam=1e-4):
    out = torch.empty_like(x)
    b, c, h, w = x.shape
    for n in range(b):
        for ch in range(c):
            z = x[n, ch]
            mu = z.sum() / (h * w)
            d = (z - mu) ** 2
            norm = 4 * (d.sum() / (h * w - 1) + lam)  # N_c
            out[n, ch] = 1 / (1 + torch.exp(-(d / norm + 0.5)))
    return out


def test_simam_matches_hand_computation():
    x = torch.randn(2, 3, 4, 5)
    torch.testing.assert_close(simam(x), simam_by_hand(x))
    assert (simam(x) >= torch.sigmoid(torch.tensor(0.5)) - 1e-6).all()


def split_by_hand(shallow):
    """Eq. 8 then the channel split: the first half holds even rows, the second odd rows."""
    halves = []
    for dy in range(2):
        halves.append(torch.cat([shallow[:, :, dy::2, dx::2] for dx in range(2)], dim=1))
    return halves


@pytest.mark.parametrize("loss", ["cosine", "mse"])
def test_pair_loss_matches_hand_computation(loss):
    shallow, deep = torch.randn(3, 4, 8, 8), torch.randn(3, 8, 4, 4)
    teacher = simam_by_hand(deep)
    total = 0.0
    for half in split_by_hand(shallow):
        student = simam_by_hand(half)
        if loss == "cosine":  # Eq. 10 per sample, averaged over the batch
            s, t = student.flatten(1), teacher.flatten(1)
            total += (1 - (s * t).sum(1) / (s.norm(dim=1) * t.norm(dim=1))).mean()
        else:  # official: MSE of channel-mean maps
            total += ((student.mean(1) - teacher.mean(1)) ** 2).mean()
    torch.testing.assert_close(SelfDistillation(loss).pair(shallow, deep), 0.2 * total)


def test_gradient_reaches_only_the_shallow_side():
    shallow = torch.randn(2, 4, 8, 8, requires_grad=True)
    deep = torch.randn(2, 8, 4, 4, requires_grad=True)
    SelfDistillation().pair(shallow, deep).backward()
    assert deep.grad is None
    assert shallow.grad.abs().sum() > 0


def test_policy_distillation_leaves_last_stages_and_heads_untouched():
    policy = build_policy(make_cfg("rfsg", 64, scene_graph=False), device="cpu").train()
    T, N = 2, 2
    obs = random_obs((T, N), 64, torch.Generator().manual_seed(0))
    states = {k: v.expand(T, *v.shape).clone() for k, v in policy.initial_state(N, "cpu").items()}
    masks, prev = torch.zeros(T, N, 1), torch.zeros(T, N, 1, dtype=torch.long)
    *_, aux = policy.evaluate_actions(obs, states, prev, masks, prev)
    aux["distill"].backward()
    for stream in (policy.encoder.obs, policy.encoder.goal):
        assert stream.stages[0].convs[0].weight.grad.abs().sum() > 0
        assert all(p.grad is None for p in stream.stages[3].parameters())  # stage 4 is only a teacher
    assert all(p.grad is None for p in policy.encoder.fusions[3].parameters())
    assert policy.actor.weight.grad is None
