"""Eq. 1 / SCA (Eqs. 2-4) / WDM (Eqs. 5-7) against naive computations on tiny tensors."""

import math

import pytest
import torch

from rfsg.models.config import FUSIONS
from rfsg.models.fusion import SpatialChannelAttention, WeightDecoupling, make_fusion


def conv1x1(conv, x):
    """Naive 1x1 convolution: out[b, o, h, w] = sum_i W[o, i] x[b, i, h, w] + bias[o]."""
    w = conv.weight[:, :, 0, 0]
    out = torch.zeros(x.shape[0], w.shape[0], *x.shape[2:])
    for o in range(w.shape[0]):
        for i in range(w.shape[1]):
            out[:, o] += w[o, i] * x[:, i]
        out[:, o] += conv.bias[o]
    return out


def dwconv3x3(conv, x):
    """Naive depthwise 3x3 convolution with zero padding 1."""
    h, w = x.shape[2:]
    pad = torch.zeros(x.shape[0], x.shape[1], h + 2, w + 2)
    pad[:, :, 1:-1, 1:-1] = x
    out = torch.zeros_like(x)
    for c in range(x.shape[1]):
        for dy in range(3):
            for dx in range(3):
                out[:, c] += conv.weight[c, 0, dy, dx] * pad[:, c, dy:dy + h, dx:dx + w]
        out[:, c] += conv.bias[c]
    return out


def naive_spatial(sca, x):
    qk = conv1x1(sca.qk, x)
    c = x.shape[1]
    q, k = qk[:, :c], qk[:, c:]
    b, _, h, w = x.shape
    out = torch.zeros_like(x)
    for n in range(b):
        for ch in range(c):
            scores = torch.zeros(h, h)
            for i in range(h):
                for j in range(h):
                    scores[i, j] = sum(q[n, ch, i, t] * k[n, ch, j, t] for t in range(w)) / math.sqrt(w)
            attn = torch.softmax(scores, dim=1)
            for i in range(h):
                out[n, ch, i] = sum(attn[i, j] * x[n, ch, j] for j in range(h))
    return out


def naive_channel(sca, x):
    gap = x.mean((2, 3), keepdim=True)
    z = conv1x1(sca.channel_in, gap)[:, :, 0, 0]  # (B, 2C)
    taps = sca.local.weight[0, 0]
    y = torch.zeros_like(z)
    for k in range(z.shape[1]):
        for t in range(3):
            if 0 <= k + t - 1 < z.shape[1]:
                y[:, k] += taps[t] * z[:, k + t - 1]
    return conv1x1(sca.channel_out, y[:, :, None, None])


def naive_wdm(wdm, z):
    a = conv1x1(wdm.channel[2], torch.relu(conv1x1(wdm.channel[0], z.mean((2, 3), keepdim=True))))
    x = torch.sigmoid(dwconv3x3(wdm.spatial[1], conv1x1(wdm.spatial[0], z)))
    b = dwconv3x3(wdm.bias[1], conv1x1(wdm.bias[0], z))
    return a, x, b


def test_sca_matches_naive():
    sca = SpatialChannelAttention(4, "sca")
    x = torch.randn(2, 4, 3, 5)  # H != W, so a swapped axis would show
    with torch.no_grad():
        spatial, channel = naive_spatial(sca, x), naive_channel(sca, x)
        torch.testing.assert_close(sca.spatial(x), spatial, atol=1e-5, rtol=1e-5)
        torch.testing.assert_close(sca.channel(x), channel, atol=1e-5, rtol=1e-5)
        torch.testing.assert_close(sca(x), channel * spatial, atol=1e-5, rtol=1e-5)  # Eq. 4


@pytest.mark.parametrize("mode", ["serial", "parallel_add", "wo_channel", "wo_spatial"])
def test_sca_ablation_modes(mode):
    sca = SpatialChannelAttention(4, mode)
    x = torch.randn(2, 4, 3, 3)
    with torch.no_grad():
        if mode == "serial":
            expected = naive_spatial(sca, naive_channel(sca, x) * x)
        elif mode == "parallel_add":
            expected = naive_spatial(sca, x) + naive_channel(sca, x) * x
        elif mode == "wo_channel":
            expected = naive_spatial(sca, x)
        else:
            expected = naive_channel(sca, x) * x
        torch.testing.assert_close(sca(x), expected, atol=1e-5, rtol=1e-5)


@pytest.mark.parametrize("drop", [None, "A", "x", "b"])
def test_wdm_matches_naive(drop):
    full = WeightDecoupling(3)
    wdm = WeightDecoupling(3, drop)
    wdm.load_state_dict({k: v for k, v in full.state_dict().items() if k in wdm.state_dict()})
    z = torch.randn(2, 3, 4, 4)
    with torch.no_grad():
        a, x, b = naive_wdm(full, z)
        expected = {None: a * x + b, "A": x + b, "x": a + b, "b": a * x}[drop]  # Eq. 7 and its ablations
        torch.testing.assert_close(wdm(z), expected, atol=1e-5, rtol=1e-5)


def test_film_is_eq1():
    fusion = make_fusion("film", 3)
    u, g = torch.randn(2, 3, 4, 4), torch.randn(2, 3, 4, 4)
    with torch.no_grad():
        expected = conv1x1(fusion.weight1, g) * u + conv1x1(fusion.term2, g)
        torch.testing.assert_close(fusion(u, g), expected, atol=1e-5, rtol=1e-5)
    with torch.no_grad():
        torch.testing.assert_close(make_fusion("film_wo_w1_w2", 3)(u, g), u + g)


def test_rfsg_fusion_is_wdm_of_sca_times_obs_plus_wdm_of_goal():
    fusion = make_fusion("rfsg", 3)
    u, g = torch.randn(2, 3, 4, 4), torch.randn(2, 3, 4, 4)
    with torch.no_grad():
        s = naive_channel(fusion.focus, g) * naive_spatial(fusion.focus, g)
        a1, x1, b1 = naive_wdm(fusion.weight1, s)
        a2, x2, b2 = naive_wdm(fusion.term2.weight, g)
        expected = (a1 * x1 + b1) * u + (a2 * x2 + b2) * g
        torch.testing.assert_close(fusion(u, g), expected, atol=1e-5, rtol=1e-5)


def test_official_per_stage_parameter_counts():
    counts = [sum(p.numel() for p in make_fusion("rfsg", c).parameters()) for c in (32, 64, 128, 256)]
    assert counts == [16_035, 60_739, 236_163, 931_075]  # GFAttention incl. its two SEPAtten
    wdm = [sum(p.numel() for p in WeightDecoupling(c).parameters()) for c in (32, 64, 128, 256)]
    assert wdm == [4_864, 17_920, 68_608, 268_288]


@pytest.mark.parametrize("name", FUSIONS)
def test_every_fusion_keeps_shape_and_backpropagates(name):
    fusion = make_fusion(name, 32)
    u, g = torch.randn(2, 32, 4, 4, requires_grad=True), torch.randn(2, 32, 4, 4, requires_grad=True)
    y = fusion(u, g)
    assert y.shape == u.shape
    y.square().sum().backward()
    assert u.grad is not None and g.grad is not None
