import pytest
import torch

from rfsg.models.core import MaskedGRU


def step_by_step(gru, x, hidden, masks):
    outs = []
    for t in range(x.shape[0]):
        out, hidden = gru.step(x[t], hidden, masks[t])
        outs.append(out)
    return torch.stack(outs), hidden


@pytest.mark.parametrize("T,N,resets", [(1, 3, []), (7, 4, []), (7, 4, [(0, 1), (3, 0), (3, 2), (6, 3)]),
                                         (5, 1, [(1, 0), (2, 0)])])
def test_sequence_fast_path_equals_step_by_step(T, N, resets):
    gru = MaskedGRU(5, 8, 2)
    x, h0 = torch.randn(T, N, 5), torch.randn(N, 2, 8)
    masks = torch.ones(T, N, 1)
    for t, n in resets:
        masks[t, n] = 0
    fast, h_fast = gru.sequence(x, h0, masks)
    ref, h_ref = step_by_step(gru, x, h0, masks)
    torch.testing.assert_close(fast, ref, atol=1e-6, rtol=1e-5)
    torch.testing.assert_close(h_fast, h_ref, atol=1e-6, rtol=1e-5)


def test_mask_zero_resets_hidden():
    gru = MaskedGRU(3, 4, 2)
    x = torch.randn(2, 3)
    a, _ = gru.step(x, torch.randn(2, 2, 4), torch.zeros(2, 1))
    b, _ = gru.step(x, torch.zeros(2, 2, 4), torch.ones(2, 1))
    torch.testing.assert_close(a, b)


def test_init_is_orthogonal_with_zero_bias():
    gru = MaskedGRU(160, 128, 2)
    w = gru.rnn.weight_hh_l0  # (3H, H): orthonormal columns
    torch.testing.assert_close(w.T @ w, torch.eye(128), atol=1e-5, rtol=0)
    assert all(p.abs().sum() == 0 for n, p in gru.rnn.named_parameters() if "bias" in n)
