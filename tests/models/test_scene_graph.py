"""The batched per-environment scene-graph memory against a plain per-environment reference."""

import pytest
import torch
import torch.nn.functional as F

from rfsg.models import build_policy
from rfsg.models.scene_graph import (GCN, InstanceEncoder, SceneGraphMemory, export_node_encoder,
                                     load_node_encoder, random_node_encoder)
from tests.models.helpers import make_cfg, random_obs


class ReferenceMemory:
    """One environment's memory as a Python list, written straight from the description (docs/model.md):
    with ``pin_goal`` node 0 is the goal and a full memory replaces the most similar of nodes 1..N-1."""

    def __init__(self, capacity, pin_goal=True):
        self.capacity, self.pin_goal, self.nodes = capacity, pin_goal, []

    def insert(self, f):
        if len(self.nodes) < self.capacity:
            self.nodes.append(f)
        else:
            first = 1 if self.pin_goal else 0
            sims = [F.cosine_similarity(f, n, dim=0).item() for n in self.nodes[first:]]
            self.nodes[first + max(range(len(sims)), key=sims.__getitem__)] = f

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


def run_sequence(B=5, T=30, cap=4, D=6, seed=0, pin_goal=True):
    gen = torch.Generator().manual_seed(seed)
    memory = SceneGraphMemory(cap, D, pin_goal)
    mem = memory.initial(B, "cpu")
    refs = [ReferenceMemory(cap, pin_goal) for _ in range(B)]
    for t in range(T):
        masks = (torch.rand(B, 1, generator=gen) > 0.15).float()
        if t == 0:
            masks.zero_()
        goal, obs = torch.randn(B, D, generator=gen), torch.randn(B, D, generator=gen)
        start = masks.view(-1) == 0
        mem = memory.reset(mem, masks)
        mem = memory.insert_goal(mem, goal, start)
        mem = memory.insert(mem, obs, torch.ones(B, dtype=torch.bool))
        for b, ref in enumerate(refs):
            if start[b]:
                ref.nodes = []
                ref.insert(goal[b])
            ref.insert(obs[b])
        yield mem, refs


@pytest.mark.parametrize("pin_goal", [True, False])
def test_batched_memory_equals_reference_loop(pin_goal):
    cap = 4
    for mem, refs in run_sequence(cap=cap, pin_goal=pin_goal):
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


def test_full_memory_replaces_the_most_similar_observation_never_the_goal():
    """Hand example, 3 slots, 2-d nodes: goal (1, 0), observations (0, 1), (1, 1), then (1, 0.1).
    Cosines of the newcomer: goal 0.995, (0, 1) 0.0995, (1, 1) 0.774."""
    goal, o1, o2, o3 = (torch.tensor([v]) for v in ([1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.1]))
    yes = torch.ones(1, dtype=torch.bool)
    for pin, replaced in ((True, 2), (False, 0)):
        memory = SceneGraphMemory(3, 2, pin_goal=pin)
        mem = memory.insert_goal(memory.initial(1, "cpu"), goal, yes)
        mem = memory.insert(memory.insert(mem, o1, yes), o2, yes)
        mem = memory.insert(mem, o3, yes)
        expected = [goal[0], o1[0], o2[0]]
        expected[replaced] = o3[0]
        torch.testing.assert_close(mem["graph_nodes"][0], torch.stack(expected))
        torch.testing.assert_close(mem["graph_adj"], SceneGraphMemory.full_adjacency(mem["graph_nodes"], mem["graph_valid"]))


def test_observations_never_take_slot_0_even_before_the_goal():
    memory = SceneGraphMemory(3, 2)
    mem = memory.insert(memory.initial(1, "cpu"), torch.tensor([[1.0, 2.0]]), torch.ones(1, dtype=torch.bool))
    assert mem["graph_valid"].tolist() == [[0.0, 1.0, 0.0]]
    with pytest.raises(ValueError, match="at least 2 slots"):
        SceneGraphMemory(1, 2)


def _goal_node(policy, obs, b):
    """[F_Image ; F_Instance] of env b's goal, written out: the encoder's GAP feature and the mean of the
    instance MLP over the goal's valid detection rows (Eq. 11, 12)."""
    sg = policy.encoder.scene_graph
    rows = obs["imagegoal_detections"][b, : int(obs["imagegoal_num_detections"][b, 0])]
    inst = torch.stack([sg.instance.mlp(torch.cat([r[:4], torch.log(r[5:6] + 2.0), r[4:5]])) for r in rows]).mean(0)
    return torch.cat([sg.node_encoder(obs["imagegoal"][b : b + 1])[0], inst])


def test_goal_node_has_the_instance_features_of_the_goal_detections():
    policy = build_policy(make_cfg("rfsg", 64), device="cpu").eval()
    obs = random_obs((2,), 64, torch.Generator().manual_seed(3))
    masks, prev = torch.zeros(2, 1), torch.zeros(2, 1, dtype=torch.long)
    with torch.no_grad():
        state = policy.act(obs, policy.initial_state(2, "cpu"), prev, masks)[3]
        for b in range(2):
            expected = _goal_node(policy, obs, b)
            assert expected[256:].abs().sum() > 0
            torch.testing.assert_close(state["graph_nodes"][b, 0], expected, atol=1e-5, rtol=1e-5)
        # A caller without the goal keys gets the empty-set instance feature, zeros.
        bare = {k: v for k, v in obs.items() if not k.startswith("imagegoal_")}
        state = policy.act(bare, policy.initial_state(2, "cpu"), prev, masks)[3]
    assert state["graph_nodes"][:, 0, 256:].abs().sum() == 0


@pytest.mark.parametrize("pin_goal", [True, False])
def test_goal_stays_in_slot_0_over_100_steps_with_a_full_memory(pin_goal):
    """16 slots, 100 steps, env 1 restarts at step 50. Pinned: slot 0 holds the goal node at every step,
    and from step 16 on each step overwrites exactly the slot of 1..15 most similar to the new node.
    Not pinned (the official rule): some env loses its goal node."""
    policy = build_policy(make_cfg("rfsg", 64, graph_pin_goal=pin_goal), device="cpu").eval()
    sg = policy.encoder.scene_graph
    gen = torch.Generator().manual_seed(5)
    B, N = 3, 16
    goal = random_obs((B,), 64, gen)
    state, prev = policy.initial_state(B, "cpu"), torch.zeros(B, 1, dtype=torch.long)
    lost = torch.zeros(B, dtype=torch.bool)
    for t in range(100):
        masks = torch.ones(B, 1)
        if t == 0:
            masks[:] = 0
        if t == 50:
            masks[1] = 0
            fresh = random_obs((1,), 64, gen)
            for k in ("imagegoal", "imagegoal_detections", "imagegoal_num_detections"):
                goal[k][1] = fresh[k][0]
        obs = random_obs((B,), 64, gen)
        obs.update({k: goal[k].clone() for k in ("imagegoal", "imagegoal_detections", "imagegoal_num_detections")})
        before = state["graph_nodes"]
        with torch.no_grad():
            state = policy.act(obs, state, prev, masks)[3]
            image = sg.node_encoder(obs["rgb"])
            new = torch.cat([image, sg.instance(obs["detections"], obs["num_detections"])], -1)
            goals = torch.stack([_goal_node(policy, obs, b) for b in range(B)])
        nodes = state["graph_nodes"]
        kept = torch.isclose(nodes[:, 0], goals, atol=1e-5, rtol=1e-5).all(-1)
        lost |= ~kept
        if not pin_goal:
            continue
        assert kept.all(), t
        for b in range(B):
            steps_in = t - (50 if t >= 50 and b == 1 else 0)
            filled = min(steps_in + 2, N)
            assert state["graph_valid"][b].tolist() == [1.0] * filled + [0.0] * (N - filled)
            changed = (nodes[b] != before[b]).any(-1).nonzero().view(-1).tolist()
            if steps_in == 0:  # a fresh memory: the goal, then the first observation
                slot = 1
                assert not nodes[b, 2:].any()
            elif steps_in < N - 1:
                slot = steps_in + 1  # the first free slot
                assert changed == [slot]
            else:
                slot = 1 + int(F.cosine_similarity(before[b, 1:], new[b][None], dim=-1).argmax())
                assert changed == [slot], (t, b)
            torch.testing.assert_close(nodes[b, slot], new[b], atol=1e-5, rtol=1e-5)
    assert not lost.any() if pin_goal else lost.any()
