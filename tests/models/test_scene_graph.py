"""The batched per-environment scene-graph memory against a plain per-environment reference."""

import pytest
import torch
import torch.nn.functional as F

from rfsg.models import build_policy
from rfsg.models.scene_graph import (GCN, InstanceEncoder, SceneGraphMemory, export_node_encoder,
                                     load_node_encoder, random_node_encoder)
from tests.models.helpers import make_cfg, random_obs


class ReferenceMemory:
    """One environment's memory as a Python list, written straight from the description."""

    def __init__(self, capacity):
        self.capacity, self.nodes = capacity, []

    def insert(self, f):
        if len(self.nodes) < self.capacity:
            self.nodes.append(f)
        else:
            sims = [F.cosine_similarity(f, n, dim=0).item() for n in self.nodes]
            self.nodes[max(range(len(sims)), key=sims.__getitem__)] = f

    def adjacency(self):
        n = len(self.nodes)
        return torch.tensor([[1.0 if i == j else F.cosine_similarity(self.nodes[i], self.nodes[j], dim=0).item()
                              for j in range(n)] for i in range(n)])


def naive_gcn(gcn, nodes, adj):
    """Eq. 14 for one graph with the symmetric normalisation, layer by layer."""
    deg = adj.abs().sum(1)
    a = adj / torch.sqrt(deg[:, None] * deg[None, :])
    h = nodes
    for layer in gcn.layers:
        h = torch.relu(a @ h @ layer.weight + layer.bias)
    return h.mean(0)


def run_sequence(B=5, T=30, cap=4, D=6, seed=0):
    gen = torch.Generator().manual_seed(seed)
    memory = SceneGraphMemory(cap, D)
    mem = memory.initial(B, "cpu")
    refs = [ReferenceMemory(cap) for _ in range(B)]
    for t in range(T):
        masks = (torch.rand(B, 1, generator=gen) > 0.15).float()
        if t == 0:
            masks.zero_()
        goal, obs = torch.randn(B, D, generator=gen), torch.randn(B, D, generator=gen)
        start = masks.view(-1) == 0
        mem = memory.reset(mem, masks)
        mem = memory.insert(mem, goal, start)
        mem = memory.insert(mem, obs, torch.ones(B, dtype=torch.bool))
        for b, ref in enumerate(refs):
            if start[b]:
                ref.nodes = []
                ref.insert(goal[b])
            ref.insert(obs[b])
        yield mem, refs


def test_batched_memory_equals_reference_loop():
    cap = 4
    for mem, refs in run_sequence(cap=cap):
        for b, ref in enumerate(refs):
            n = len(ref.nodes)
            assert mem["graph_valid"][b].tolist() == [1.0] * n + [0.0] * (cap - n)
            torch.testing.assert_close(mem["graph_nodes"][b, :n], torch.stack(ref.nodes))
            assert mem["graph_nodes"][b, n:].abs().sum() == 0
            torch.testing.assert_close(mem["graph_adj"][b, :n, :n], ref.adjacency(), atol=1e-6, rtol=1e-5)
            assert mem["graph_adj"][b, n:].abs().sum() == 0 and mem["graph_adj"][b, :, n:].abs().sum() == 0


def test_incremental_adjacency_equals_full_recompute():
    for mem, _ in run_sequence(B=3, T=25, cap=5, D=8, seed=1):
        full = SceneGraphMemory.full_adjacency(mem["graph_nodes"], mem["graph_valid"])
        torch.testing.assert_close(mem["graph_adj"], full, atol=1e-6, rtol=1e-5)


def test_gcn_matches_naive_and_ignores_invalid_nodes():
    gcn = GCN(6, 32)
    for layer in gcn.layers:  # the official init (gain 0.02) is too small for a meaningful comparison
        torch.nn.init.normal_(layer.weight)
        torch.nn.init.normal_(layer.bias)
    mem = list(run_sequence(B=3, T=4, cap=5, D=6, seed=2))[-1][0]
    out = gcn(mem["graph_nodes"], mem["graph_adj"], mem["graph_valid"])
    for b in range(3):
        n = int(mem["graph_valid"][b].sum())
        expected = naive_gcn(gcn, mem["graph_nodes"][b, :n], mem["graph_adj"][b, :n, :n])
        torch.testing.assert_close(out[b], expected, atol=1e-4, rtol=1e-4)


def test_instance_feature_is_mean_of_mlp_over_valid_detections():
    enc = InstanceEncoder(8, class_log_offset=2.0)
    det = torch.rand(3, 5, 6)
    det[..., 5] = torch.randint(0, 80, (3, 5)).float()
    num = torch.tensor([[0], [2], [5]])
    out = enc(det, num)
    assert out[0].abs().sum() == 0
    for b in (1, 2):
        rows = [torch.cat([d[:4], torch.log(d[5:6] + 2.0), d[4:5]]) for d in det[b, : num[b, 0]]]
        torch.testing.assert_close(out[b], torch.stack([enc.mlp(r) for r in rows]).mean(0))


def test_node_encoder_file_round_trip(tmp_path):
    policy = build_policy(make_cfg("film", 64, scene_graph=False, distill=False), device="cpu").train()
    policy.encoder.normalizer(torch.rand(4, 6, 64, 64))  # non-trivial statistics
    path = tmp_path / "enc.pt"
    export_node_encoder(policy, path, source="test")
    enc = load_node_encoder(path)
    images = torch.randint(0, 256, (2, 64, 64, 3), dtype=torch.uint8)
    x = images.permute(0, 3, 1, 2).float() / 255
    norm = policy.encoder.normalizer
    x = (x - norm._mean[:, 3:]) / norm._var[:, 3:].clamp_min(1e-2).sqrt()
    with torch.no_grad():
        expected = policy.encoder.goal(x)[-1].mean((2, 3))
    torch.testing.assert_close(enc(images), expected, atol=1e-5, rtol=1e-5)
    assert not any(p.requires_grad for p in enc.parameters())
    built = build_policy(make_cfg("rfsg", 64, node_encoder=str(path)), device="cpu")
    torch.testing.assert_close(built.encoder.scene_graph.node_encoder(images), expected, atol=1e-5, rtol=1e-5)


def test_missing_or_wrong_node_encoder_file_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="rfsg encoder export --from-checkpoint"):
        load_node_encoder(tmp_path / "absent.pt")
    torch.save({"model": {}}, tmp_path / "ckpt.pt")
    with pytest.raises(ValueError, match="not a node-encoder file"):
        load_node_encoder(tmp_path / "ckpt.pt")


def test_random_node_encoder_is_seeded():
    torch.manual_seed(123)
    a = random_node_encoder(7)
    torch.manual_seed(456)
    b, c = random_node_encoder(7), random_node_encoder(8)
    assert all(torch.equal(p, q) for p, q in zip(a.parameters(), b.parameters()))
    assert not torch.equal(a.resnet.stem[1].weight, c.resnet.stem[1].weight)


def test_gradients_reach_instance_mlp_and_gcn_but_not_the_frozen_encoder():
    policy = build_policy(make_cfg("rfsg", 64, distill=False), device="cpu").train()
    T, N = 3, 2
    obs = random_obs((T, N), 64, torch.Generator().manual_seed(4))
    obs["num_detections"].fill_(3)
    states = {k: v.expand(T, *v.shape).clone() for k, v in policy.initial_state(N, "cpu").items()}
    masks, prev = torch.zeros(T, N, 1), torch.zeros(T, N, 1, dtype=torch.long)
    values, log_probs, *_ = policy.evaluate_actions(obs, states, prev, masks, prev)
    (values.sum() + log_probs.sum()).backward()
    sg = policy.encoder.scene_graph
    assert sg.instance.mlp[0].weight.grad.abs().sum() > 0
    assert all(layer.weight.grad.abs().sum() > 0 for layer in sg.gcn.layers)
    assert all(p.grad is None for p in sg.node_encoder.parameters())


def test_missing_detections_name_the_key():
    policy = build_policy(make_cfg("rfsg", 64), device="cpu").eval()
    obs = random_obs((1,), 64, torch.Generator().manual_seed(0))
    del obs["detections"]
    with pytest.raises(KeyError, match="detections"):
        policy.act(obs, policy.initial_state(1, "cpu"), torch.zeros(1, 1, dtype=torch.long), torch.zeros(1, 1))
