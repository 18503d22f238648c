"""convert-checkpoint on synthetic official state dicts (key names and shapes of reference §1, §7)."""

import torch
import torch.nn.functional as F
import pytest

from rfsg.config import load_config
from rfsg.models import build_policy
from rfsg.models.convert import ConversionError, convert_checkpoint, convert_state_dict, target_config
from rfsg.rl.checkpoint import load_policy

ENC = "net.visual_encoder.encoder."
STAGES = [(32, 32), (32, 64), (64, 128), (128, 256)]


def stream_keys(p):
    keys = {p + "stem.1.weight": (32, 48, 1, 1), p + "stem.2.weight": (32,), p + "stem.2.bias": (32,)}
    for i, (cin, c) in enumerate(STAGES):
        b = f"{p}layers.{i}.0."
        keys.update({b + "convs.0.weight": (c, cin, 3, 3), b + "convs.1.weight": (c,), b + "convs.1.bias": (c,),
                     b + "convs.3.weight": (c, c, 3, 3), b + "convs.4.weight": (c,), b + "convs.4.bias": (c,)})
        if i:
            keys.update({b + "downsample.1.weight": (c, cin, 1, 1), b + "downsample.2.weight": (c,),
                         b + "downsample.2.bias": (c,)})
    return keys


def head_keys(num_actions=4):
    keys = {ENC + "0._mean": (1, 6, 1, 1), ENC + "0._var": (1, 6, 1, 1), ENC + "0._count": (),
            "net.visual_fc.1.weight": (128, 512), "net.visual_fc.1.bias": (128,),
            "net.prev_action_embedding.weight": (num_actions + 1, 32),
            "action_distribution.linear.weight": (num_actions, 128), "action_distribution.linear.bias": (num_actions,),
            "critic.fc.weight": (1, 128), "critic.fc.bias": (1,)}
    for layer, n_in in ((0, 160), (1, 128)):
        keys.update({f"net.state_encoder.rnn.weight_ih_l{layer}": (384, n_in),
                     f"net.state_encoder.rnn.weight_hh_l{layer}": (384, 128),
                     f"net.state_encoder.rnn.bias_ih_l{layer}": (384,), f"net.state_encoder.rnn.bias_hh_l{layer}": (384,)})
    keys.update(stream_keys(ENC + "1.stem_o."))
    keys.update(stream_keys(ENC + "1.stem_g."))
    return keys


def fgprompt_keys():
    keys = head_keys()
    for i, (_, c) in enumerate(STAGES):
        for f in "fh":
            keys.update({f"{ENC}1.stem_o.film.{f}.{i}.weight": (c, c, 1, 1), f"{ENC}1.stem_o.film.{f}.{i}.bias": (c,)})
    keys.update({ENC + "2.0.weight": (32, 256, 3, 3), ENC + "2.1.weight": (32,), ENC + "2.1.bias": (32,)})
    return keys


def sep_keys(p, c):
    keys = {}
    for branch, idx in (("gamma", (0, 1)), ("beta", (0, 1)), ("scale", (1, 3))):
        for j in idx:
            dw = branch != "scale" and j == 1
            keys[f"{p}{branch}.{j}.weight"] = (c, 1, 3, 3) if dw else (c, c, 1, 1)
            keys[f"{p}{branch}.{j}.bias"] = (c,)
    return keys


def rfsg_keys():
    keys = head_keys()
    for i, (_, c) in enumerate(STAGES):
        f = f"{ENC}1.stem_o.film.f.{i}."
        keys.update({f + "to_qk.weight": (2 * c, c, 1, 1), f + "to_qk.bias": (2 * c,),
                     f + "g_conv1.weight": (2 * c, c, 1, 1), f + "g_conv1.bias": (2 * c,),
                     f + "g_conv2.weight": (c, 2 * c, 1, 1), f + "g_conv2.bias": (c,), f + "conv_1d1.weight": (1, 1, 3)})
        keys.update(sep_keys(f + "conv1.", c))
        keys.update(sep_keys(f + "conv2.", c))
    for k, (a, b) in enumerate(((288, 128), (128, 64), (64, 32)), start=1):
        keys.update({f"{ENC}1.gcn.gc{k}.weight": (a, b), f"{ENC}1.gcn.gc{k}.bias": (b,)})
    keys.update({ENC + "1.global_conv.1.weight": (128, 256, 1, 1), ENC + "1.global_conv.1.bias": (128,),
                 ENC + "1.global_conv.3.weight": (32, 128, 1, 1), ENC + "1.global_conv.3.bias": (32,),
                 ENC + "1.conv_trans.weight": (32, 256, 1, 1), ENC + "1.conv_trans.bias": (32,),
                 ENC + "1.compression.0.weight": (32, 288, 3, 3), ENC + "1.compression.1.weight": (32,),
                 ENC + "1.compression.1.bias": (32,)})
    return keys


def synthetic(keys, seed=0):
    g = torch.Generator().manual_seed(seed)
    sd = {}
    for k, shape in keys.items():
        if k.endswith("_var"):
            t = torch.rand(shape, generator=g) + 0.5
        elif k.endswith("_count"):
            t = torch.tensor(1000.0)
        else:
            t = torch.randn(shape, generator=g) * 0.1
        sd[k] = t
    return sd


def params(keys):
    return sum(torch.Size(s).numel() for k, s in keys.items() if not k.split(".")[-1].startswith("_"))


def test_key_lists_match_reference_parameter_counts():
    # reference §7: FGPrompt mid-fusion 2,979,877; RFSG trainable 4,150,641 (both with 4 actions)
    assert params(fgprompt_keys()) == 2_979_877
    assert params(rfsg_keys()) == 4_150_641


def _gn(x, w, b, groups):
    return F.group_norm(x, groups, w, b, eps=1e-5)


def official_fgprompt_act(sd, rgb, goal, prev_action, mask, hidden):
    """FGPrompt's NavNetPolicy forward written out from reference §1 on the official key names."""
    x = torch.cat([rgb, goal], -1).permute(0, 3, 1, 2).float() / 255.0
    x = (x - sd[ENC + "0._mean"]) * torch.rsqrt(sd[ENC + "0._var"].clamp_min(1e-2))

    def s2d(t):
        n, c, h, w = t.shape
        return t.view(n, c, h // 4, 4, w // 4, 4).permute(0, 3, 5, 1, 2, 4).reshape(n, 16 * c, h // 4, w // 4)

    def stream(p, t, conds=None):
        t = F.relu(_gn(F.conv2d(s2d(t), sd[p + "stem.1.weight"]), sd[p + "stem.2.weight"], sd[p + "stem.2.bias"], 16))
        outs = []
        for i in range(4):
            b, stride = f"{p}layers.{i}.0.", 1 if i == 0 else 2
            y = F.relu(_gn(F.conv2d(t, sd[b + "convs.0.weight"], stride=stride, padding=1),
                           sd[b + "convs.1.weight"], sd[b + "convs.1.bias"], 16))
            y = _gn(F.conv2d(y, sd[b + "convs.3.weight"], padding=1), sd[b + "convs.4.weight"], sd[b + "convs.4.bias"], 16)
            idt = t if i == 0 else _gn(F.conv2d(F.avg_pool2d(t, 3, stride, 1), sd[b + "downsample.1.weight"]),
                                       sd[b + "downsample.2.weight"], sd[b + "downsample.2.bias"], 16)
            t = F.relu(y + idt)
            if conds is not None:
                f, h = f"{ENC}1.stem_o.film.f.{i}.", f"{ENC}1.stem_o.film.h.{i}."
                t = F.conv2d(conds[i], sd[f + "weight"], sd[f + "bias"]) * t + F.conv2d(conds[i], sd[h + "weight"], sd[h + "bias"])
            outs.append(t)
        return t, outs

    _, g = stream(ENC + "1.stem_g.", x[:, 3:])
    u, _ = stream(ENC + "1.stem_o.", x[:, :3], g)
    z = F.relu(_gn(F.conv2d(u, sd[ENC + "2.0.weight"], padding=1), sd[ENC + "2.1.weight"], sd[ENC + "2.1.bias"], 1))
    v = F.relu(F.linear(z.flatten(1), sd["net.visual_fc.1.weight"], sd["net.visual_fc.1.bias"]))
    a = F.embedding(((prev_action.float() + 1) * mask).long().squeeze(-1), sd["net.prev_action_embedding.weight"])
    inp = torch.cat([v, a], 1)
    for layer in range(2):  # GRU cell, PyTorch gate order r, z, n; hidden zeroed where mask = 0
        h = hidden[:, layer] * mask
        p = "net.state_encoder.rnn."
        gi = F.linear(inp, sd[f"{p}weight_ih_l{layer}"], sd[f"{p}bias_ih_l{layer}"])
        gh = F.linear(h, sd[f"{p}weight_hh_l{layer}"], sd[f"{p}bias_hh_l{layer}"])
        r = torch.sigmoid(gi[:, :128] + gh[:, :128])
        zz = torch.sigmoid(gi[:, 128:256] + gh[:, 128:256])
        n = torch.tanh(gi[:, 256:] + r * gh[:, 256:])
        inp = (1 - zz) * n + zz * h
    logits = F.linear(inp, sd["action_distribution.linear.weight"], sd["action_distribution.linear.bias"])
    value = F.linear(inp, sd["critic.fc.weight"], sd["critic.fc.bias"])
    return logits, value


def test_fgprompt_into_film_reproduces_the_official_forward(tmp_path):
    torch.manual_seed(0)
    sd = synthetic(fgprompt_keys())
    path = tmp_path / "mid-fusion-r9.pth"
    torch.save({"state_dict": {"actor_critic." + k: v for k, v in sd.items()}, "config": None,
                "extra_state": {"step": 0}}, path)
    base = load_config(overrides=["env.resolution=128", "device=cpu"])
    summary = convert_checkpoint(path, tmp_path / "film.pt", "fgprompt", base)
    assert summary["fusion"] == "film" and summary["num_actions"] == 4 and summary["tensors"] == len(sd)
    policy, cfg = load_policy(tmp_path / "film.pt", "cpu")
    assert cfg.model.fusion == "film" and not cfg.model.scene_graph and cfg.env.num_actions == 4
    B = 3
    rgb = torch.randint(0, 256, (B, 128, 128, 3), dtype=torch.uint8)
    goal = torch.randint(0, 256, (B, 128, 128, 3), dtype=torch.uint8)
    obs = {"rgb": rgb, "imagegoal": goal, "detections": torch.zeros(B, 16, 6),
           "num_detections": torch.zeros(B, 1, dtype=torch.long)}
    state = policy.initial_state(B, "cpu")
    state["rnn"] = torch.randn_like(state["rnn"])
    prev = torch.tensor([[0], [2], [3]])
    masks = torch.tensor([[1.0], [0.0], [1.0]])
    with torch.no_grad():
        value, action, log_prob, _ = policy.act(obs, state, prev, masks, deterministic=True)
        logits, ref_value = official_fgprompt_act(sd, rgb, goal, prev, masks, state["rnn"])
    torch.testing.assert_close(value, ref_value, rtol=1e-4, atol=1e-5)
    assert action.view(-1).tolist() == logits.argmax(-1).tolist()
    torch.testing.assert_close(log_prob.view(-1), torch.log_softmax(logits, -1).gather(1, action).view(-1),
                               rtol=1e-4, atol=1e-5)


def test_rfsg_official_into_official_options():
    sd = synthetic(rfsg_keys(), seed=1)
    cfg = target_config(load_config(overrides=["device=cpu"]), "rfsg", 4)
    assert cfg.model.graph_goal_residual and cfg.model.distill_loss == "mse" and cfg.model.graph_adjacency_norm == "none"
    model = build_policy(cfg, device="cpu")
    state = convert_state_dict(sd, model, "rfsg")
    model.load_state_dict(state)
    own = model.state_dict()
    torch.testing.assert_close(own["encoder.fusions.2.focus.qk.weight"], sd[ENC + "1.stem_o.film.f.2.to_qk.weight"])
    torch.testing.assert_close(own["encoder.fusions.1.term2.weight.channel.2.bias"],
                               sd[ENC + "1.stem_o.film.f.1.conv2.scale.3.bias"])
    torch.testing.assert_close(own["encoder.scene_graph.gcn.layers.2.weight"], sd[ENC + "1.gcn.gc3.weight"])
    torch.testing.assert_close(own["encoder.goal_residual.weight"], sd[ENC + "1.conv_trans.weight"])
    torch.testing.assert_close(own["actor.weight"], sd["action_distribution.linear.weight"])


def test_mismatch_lists_the_keys(tmp_path):
    sd = synthetic(fgprompt_keys())
    sd.pop(ENC + "2.1.bias")
    sd[ENC + "1.stem_o.film.f.3.weight"] = torch.zeros(256, 128, 1, 1)
    sd["net.extra.weight"] = torch.zeros(2)
    model = build_policy(target_config(load_config(overrides=["device=cpu"]), "fgprompt", 4), device="cpu")
    with pytest.raises(ConversionError) as e:
        convert_state_dict(sd, model, "fgprompt")
    msg = str(e.value)
    assert "(4 keys)" in msg  # the mis-shaped tensor also leaves its target unfilled
    assert "model key encoder.compression.1.bias (32,): nothing in the official checkpoint maps to it" in msg
    assert "actor_critic.net.visual_encoder.encoder.1.stem_o.film.f.3.weight (256, 128, 1, 1)" in msg and "shape differs" in msg
    assert "no rule for official key actor_critic.net.extra.weight" in msg
    with pytest.raises(ConversionError, match="expected a 'state_dict'"):
        torch.save({"model": {}}, tmp_path / "x.pt")
        convert_checkpoint(tmp_path / "x.pt", tmp_path / "y.pt", "fgprompt", load_config())
