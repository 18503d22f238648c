"""Image scene graph (paper §III-B, Eqs. 11-15): one node memory per environment and a 3-layer GCN.

Node (Eq. 12): ``F_Node = [F_Image ; F_Instance]``, where F_Image is the global-average-pooled last
stage (256) of a frozen, pre-trained ResNet9 on the raw image, and F_Instance (Eq. 11) is
``MLP([O_loc, log(c + offset), O_conf])`` averaged over the frame's valid detections (zeros if none).

Memory (part of the recurrent state, so PPO's evaluate_actions sees what act saw): up to N nodes per
environment, emptied where ``masks == 0``; the goal is inserted at the start of an episode and the
observation at every step. With ``pin_goal`` (the default) the goal node sits in slot 0 for the whole
episode and observations only ever go to slots 1..N-1: the first free one while there is room, else the
one holding the most similar observation node (highest cosine; the lowest slot on a tie). Without it the
goal is a node like any other, as in the official code, and can be replaced. The adjacency G (Eq. 13:
cosine similarity, 1 on the diagonal = the self-loops) is kept up to date incrementally: an insertion
computes only the new node's row.

The goal node has the same two parts as every other node: F_Image of the goal image and the instance
feature of its detections (the env's ``imagegoal_detections`` / ``imagegoal_num_detections``).

Everything is batched over environments with validity masks; stored nodes are constants (the
detached memory), the node inserted in this step carries the instance MLP's gradient.
"""

from __future__ import annotations

from pathlib import Path

import torch
import torch.nn.functional as F
from torch import nn

from rfsg.models.resnet import STAGE_CHANNELS, ResNet9

NODE_ENCODER_FORMAT = "rfsg-node-encoder-v1"
IMAGE_FEATURE_DIM = STAGE_CHANNELS[-1]


def image_features(resnet: ResNet9, images: torch.Tensor, mean: torch.Tensor, var: torch.Tensor) -> torch.Tensor:
    """F_Image of uint8 (B, H, W, 3) images: scaled to [0, 1], normalised by ``mean`` / ``var``
    (1, 3, 1, 1), the GAP of ``resnet``'s last stage -> (B, 256). Differentiable (rfsg encoder train)."""
    x = images.permute(0, 3, 1, 2).float() / 255.0
    x = (x - mean) * torch.rsqrt(var.clamp_min(1e-2))
    return resnet(x)[-1].mean((2, 3))


class NodeEncoder(nn.Module):
    """Frozen ResNet9 -> GAP of the last stage (F_Image, 256) on uint8 (B, H, W, 3) images.

    Inputs are scaled to [0, 1] and normalised with the statistics the encoder was trained with
    (``mean``, ``var``), not the policy's own normaliser. It stays in eval mode and never takes gradients.

    ``feature_mean`` and ``feature_scale`` are the mean F_Image over benchmark frames and the RMS per
    element of F_Image minus that mean (``rfsg encoder export`` stores them; 0 and 1 when unknown).
    With ``center`` F_Image is standardised, ``(f - mean) / scale``. A trained encoder's features
    share one large component, so raw cosines of any two views round to 1.000 and the adjacency of
    Eq. 13 would be a constant matrix; what is left after the mean is small (a norm of about 0.1 for
    the shipped encoder's goal stream), several times smaller than the instance part of the node
    (0.4-0.9), so the scale puts the image part back in charge of the node (docs/model.md, "Node
    features are standardised"). ``center=False`` is Eq. 13 on raw features, as the official code.
    """

    def __init__(self, mean: torch.Tensor, var: torch.Tensor, feature_mean: torch.Tensor | None = None,
                 feature_scale: torch.Tensor | float | None = None, center: bool = True):
        super().__init__()
        self.resnet = ResNet9(3)
        self.register_buffer("mean", torch.as_tensor(mean, dtype=torch.float32).view(1, 3, 1, 1).clone())
        self.register_buffer("var", torch.as_tensor(var, dtype=torch.float32).view(1, 3, 1, 1).clone())
        fm = torch.zeros(IMAGE_FEATURE_DIM) if feature_mean is None else torch.as_tensor(feature_mean, dtype=torch.float32)
        self.register_buffer("feature_mean", fm.view(IMAGE_FEATURE_DIM).clone())
        scale = torch.ones(1) if feature_scale is None else torch.as_tensor(feature_scale, dtype=torch.float32)
        self.register_buffer("feature_scale", scale.view(1).clone())
        self.center = center
        self.requires_grad_(False)
        self.eval()

    def train(self, mode: bool = True) -> "NodeEncoder":
        return super().train(False)

    @torch.no_grad()
    def raw_features(self, images: torch.Tensor) -> torch.Tensor:
        """GAP of the last stage, uncentred -> (B, 256)."""
        return image_features(self.resnet, images, self.mean, self.var)

    def centred(self, feats: torch.Tensor) -> torch.Tensor:
        """F_Image from raw features: standardised by ``feature_mean`` and ``feature_scale`` with ``center``."""
        return (feats - self.feature_mean) / self.feature_scale if self.center else feats

    @torch.no_grad()
    def forward(self, images: torch.Tensor) -> torch.Tensor:
        return self.centred(self.raw_features(images))


def random_node_encoder(seed: int) -> NodeEncoder:
    """A frozen random-init ResNet9, identical for a given seed whatever the global RNG state.

    Statistics of uniform [0, 1] pixels (mean 1/2, variance 1/12) stand in for trained ones.
    """
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        return NodeEncoder(torch.full((3,), 0.5), torch.full((3,), 1.0 / 12.0))


def load_node_encoder(path: str | Path) -> NodeEncoder:
    """Read a node-encoder file (docs/architecture.md, "Node encoder file"). A relative path that is
    not a file here is looked up beside the package too, so ``rfsg/data/encoders/...`` (the shipped
    encoder) works from any directory."""
    path = Path(path)
    beside_package = Path(__file__).resolve().parents[2] / path
    if not path.is_file() and not path.is_absolute() and beside_package.is_file():
        path = beside_package
    if not path.is_file():
        raise FileNotFoundError(
            f"node encoder file not found: {path}. Make one from a trained policy with "
            f"`rfsg encoder export --from-checkpoint C --out {path}`, or set model.node_encoder=null "
            f"for a frozen random-init encoder (quick start)."
        )
    data = torch.load(path, map_location="cpu", weights_only=True)
    if not isinstance(data, dict) or data.get("format") != NODE_ENCODER_FORMAT:
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise ValueError(f"{path} is not a node-encoder file (format {found!r}, expected {NODE_ENCODER_FORMAT!r}); "
                         f"make one with `rfsg encoder export --from-checkpoint C --out {path}`")
    encoder = NodeEncoder(data["mean"], data["var"], data.get("feature_mean"), data.get("feature_scale"))
    encoder.resnet.load_state_dict(data["state_dict"])
    return encoder


def export_node_encoder(policy: nn.Module, path: str | Path, source: str = "",
                        frames: torch.Tensor | None = None) -> NodeEncoder:
    """Write the goal stream of ``policy`` (and its normaliser statistics) as a node-encoder file
    (:func:`save_node_encoder`). Returns the encoder as the file will load."""
    enc = policy.encoder
    goal = slice(3, 6)  # the normaliser runs over [rgb ; imagegoal]
    return save_node_encoder(enc.goal.state_dict(), enc.normalizer._mean.view(-1)[goal],
                             enc.normalizer._var.view(-1)[goal], path, source=source, frames=frames)


def save_node_encoder(state_dict: dict, mean: torch.Tensor, var: torch.Tensor, path: str | Path,
                      source: str = "", frames: torch.Tensor | None = None) -> NodeEncoder:
    """Write a ResNet9's ``state_dict`` and its input statistics as a node-encoder file, atomically;
    with ``frames`` (uint8 (B, H, W, 3) benchmark views) also their mean feature ``feature_mean`` and
    the RMS per element of the features minus it, ``feature_scale``.
    Returns the encoder as the file will load."""
    data = {
        "format": NODE_ENCODER_FORMAT,
        "state_dict": {k: v.detach().cpu().clone() for k, v in state_dict.items()},
        "mean": torch.as_tensor(mean).detach().cpu().view(-1).clone(),
        "var": torch.as_tensor(var).detach().cpu().view(-1).clone(),
        "source": source,
    }
    encoder = NodeEncoder(data["mean"], data["var"])
    encoder.resnet.load_state_dict(data["state_dict"])
    if frames is not None:
        feats = torch.cat([encoder.raw_features(frames[i:i + 256]) for i in range(0, len(frames), 256)])
        data["feature_mean"] = feats.mean(0)
        data["feature_scale"] = (feats - data["feature_mean"]).pow(2).mean().sqrt().view(1)
        encoder.feature_mean.copy_(data["feature_mean"])
        encoder.feature_scale.copy_(data["feature_scale"])
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    torch.save(data, tmp)
    tmp.replace(path)
    return encoder


def goal_detections(obs: dict[str, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
    """``(imagegoal_detections, imagegoal_num_detections)`` of ``obs``; no detections (one zero row,
    count 0) when the keys are absent."""
    if "imagegoal_detections" in obs:
        return obs["imagegoal_detections"], obs["imagegoal_num_detections"]
    b, device = obs["imagegoal"].shape[0], obs["imagegoal"].device
    return torch.zeros(b, 1, 6, device=device), torch.zeros(b, 1, dtype=torch.long, device=device)


class InstanceEncoder(nn.Module):
    """F_Instance (Eq. 11): ``MLP([x1, y1, x2, y2, log(c + offset), conf])`` averaged over valid detections."""

    def __init__(self, dim: int = 32, class_log_offset: float = 2.0):
        super().__init__()
        self.offset = class_log_offset
        self.mlp = nn.Sequential(nn.Linear(6, dim), nn.ReLU(inplace=True), nn.Linear(dim, dim))

    def forward(self, detections: torch.Tensor, num_detections: torch.Tensor) -> torch.Tensor:
        """``detections`` (B, K, 6) rows ``(x1, y1, x2, y2, conf, class)`` with boxes in [0, 1]; ``num_detections`` (B, 1)."""
        det = detections.float()
        inp = torch.cat([det[..., :4], torch.log(det[..., 5:6].clamp_min(0) + self.offset), det[..., 4:5]], dim=-1)
        valid = torch.arange(det.shape[1], device=det.device) < num_detections.view(-1, 1)  # (B, K)
        out = self.mlp(inp) * valid.unsqueeze(-1)
        return out.sum(1) / valid.sum(1, keepdim=True).clamp_min(1)


class SceneGraphMemory:
    """Batched per-environment node memory: ``nodes`` (B, N, D), ``valid`` (B, N) in {0, 1}, ``adj`` (B, N, N).

    Slots are only overwritten, never freed, until the episode ends. ``pin_goal``: slot 0 is the goal's
    (``insert_goal``), and ``insert`` chooses among slots 1..N-1 only, so the goal is never replaced.
    """

    def __init__(self, capacity: int, dim: int, pin_goal: bool = True):
        if pin_goal and capacity < 2:
            raise ValueError(f"a memory with a pinned goal needs at least 2 slots, got {capacity}")
        self.capacity, self.dim, self.pin_goal = capacity, dim, pin_goal

    def initial(self, batch_size: int, device) -> dict[str, torch.Tensor]:
        n, d = self.capacity, self.dim
        return {
            "graph_nodes": torch.zeros(batch_size, n, d, device=device),
            "graph_valid": torch.zeros(batch_size, n, device=device),
            "graph_adj": torch.zeros(batch_size, n, n, device=device),
        }

    @staticmethod
    def reset(mem: dict[str, torch.Tensor], masks: torch.Tensor) -> dict[str, torch.Tensor]:
        """Empty the memories of environments whose episode starts (``masks`` (B, 1) == 0)."""
        m = masks.view(-1).to(mem["graph_nodes"].dtype)
        return {
            "graph_nodes": mem["graph_nodes"] * m[:, None, None],
            "graph_valid": mem["graph_valid"] * m[:, None],
            "graph_adj": mem["graph_adj"] * m[:, None, None],
        }

    def insert_goal(self, mem: dict[str, torch.Tensor], feature: torch.Tensor, where: torch.Tensor) -> dict[str, torch.Tensor]:
        """Insert the goal node ``feature`` (B, D) where ``where`` (B,) is True: into slot 0 with ``pin_goal``,
        else like any node."""
        if not self.pin_goal:
            return self.insert(mem, feature, where)
        slot = torch.zeros(feature.shape[0], dtype=torch.long, device=feature.device)
        return self._put(mem, feature, where, slot, self._similarity(mem, feature))

    def insert(self, mem: dict[str, torch.Tensor], feature: torch.Tensor, where: torch.Tensor) -> dict[str, torch.Tensor]:
        """Insert ``feature`` (B, D) into the memories where ``where`` (B,) is True: the first free slot, or
        when there is none the valid slot whose node is most similar (cosine); never slot 0 with ``pin_goal``."""
        valid = mem["graph_valid"] > 0.5
        sim = self._similarity(mem, feature)
        allowed = torch.arange(self.capacity, device=valid.device) >= int(self.pin_goal)  # (N,)
        free = allowed & ~valid
        first_free = free.float().argmax(1)  # the first maximum: the lowest free slot
        most_similar = sim.masked_fill(~(allowed & valid), float("-inf")).argmax(1)
        slot = torch.where(free.any(1), first_free, most_similar)
        return self._put(mem, feature, where, slot, sim)

    @staticmethod
    def _similarity(mem: dict[str, torch.Tensor], feature: torch.Tensor) -> torch.Tensor:
        """Cosine of ``feature`` (B, D) with every stored node -> (B, N)."""
        return torch.einsum("bnd,bd->bn", F.normalize(mem["graph_nodes"], dim=-1), F.normalize(feature, dim=-1))

    def _put(self, mem, feature, where, slot, sim):
        """Write ``feature`` into ``slot`` (B,) where ``where``, with its adjacency row and column."""
        nodes, valid, adj = mem["graph_nodes"], mem["graph_valid"] > 0.5, mem["graph_adj"]
        put = F.one_hot(slot, self.capacity).bool() & where.view(-1, 1)  # (B, N)
        new_valid = valid | put
        # The new node's row: cosine to every other (unchanged) node, 1 to itself (the self-loop).
        row = torch.where(put, torch.ones_like(sim), sim) * new_valid
        new_adj = torch.where(put[:, :, None], row[:, None, :], adj)
        new_adj = torch.where(put[:, None, :], row[:, :, None], new_adj)
        return {
            "graph_nodes": torch.where(put[:, :, None], feature[:, None, :], nodes),
            "graph_valid": new_valid.to(mem["graph_valid"].dtype),
            "graph_adj": new_adj,
        }

    @staticmethod
    def full_adjacency(nodes: torch.Tensor, valid: torch.Tensor) -> torch.Tensor:
        """Eq. 13 recomputed from scratch (the reference for the incremental update)."""
        v = (valid > 0.5).to(nodes.dtype)
        unit = F.normalize(nodes, dim=-1)
        adj = unit @ unit.transpose(1, 2)
        eye = torch.eye(nodes.shape[1], dtype=torch.bool, device=nodes.device)
        adj = torch.where(eye, torch.ones_like(adj), adj)
        return adj * v[:, :, None] * v[:, None, :]


class GraphConv(nn.Module):
    """``G_hat H W + b`` (one layer of Eq. 14); xavier-normal weights with ``gain`` and zero bias
    (the official code uses gain 0.02)."""

    def __init__(self, in_dim: int, out_dim: int, gain: float = 0.5):
        super().__init__()
        self.weight = nn.Parameter(torch.empty(in_dim, out_dim))
        self.bias = nn.Parameter(torch.zeros(out_dim))
        nn.init.xavier_normal_(self.weight, gain=gain)

    def forward(self, adj: torch.Tensor, h: torch.Tensor) -> torch.Tensor:
        return adj @ (h @ self.weight) + self.bias


class GCN(nn.Module):
    """Three graph convolutions 288 -> 128 -> 64 -> 32 with ReLU, averaged over the valid nodes: H_graph (Eq. 14)."""

    def __init__(self, in_dim: int, out_dim: int = 32, norm: str = "symmetric", last_relu: bool = True,
                 dropout: float = 0.0, init_gain: float = 0.5):
        super().__init__()
        dims = (in_dim, 128, 64, out_dim)
        self.layers = nn.ModuleList(GraphConv(dims[i], dims[i + 1], init_gain) for i in range(3))
        self.norm, self.last_relu = norm, last_relu
        self.dropout = nn.Dropout(dropout)

    def normalized(self, adj: torch.Tensor) -> torch.Tensor:
        if self.norm == "none":
            return adj
        # Degrees of |G|: cosines can be negative, and a signed degree can vanish.
        d = adj.abs().sum(-1).clamp_min(1e-6).rsqrt()
        return adj * d[:, :, None] * d[:, None, :]

    def forward(self, nodes: torch.Tensor, adj: torch.Tensor, valid: torch.Tensor) -> torch.Tensor:
        a = self.normalized(adj)
        h = nodes
        for i, layer in enumerate(self.layers):
            h = layer(a, h)
            if i < 2 or self.last_relu:
                h = torch.relu(h)
            if i < 2:
                h = self.dropout(h)
        v = valid.to(h.dtype).unsqueeze(-1)
        return (h * v).sum(1) / v.sum(1).clamp_min(1)


class SceneGraph(nn.Module):
    """Per-step memory update and GCN read-out: ``step`` returns H_graph (B, 32) and the new memory."""

    def __init__(self, node_encoder: NodeEncoder, capacity: int = 16, instance_dim: int = 32,
                 class_log_offset: float = 2.0, norm: str = "symmetric", last_relu: bool = True,
                 dropout: float = 0.0, out_dim: int = 32, init_gain: float = 0.5, pin_goal: bool = True):
        super().__init__()
        self.node_encoder = node_encoder
        self.instance = InstanceEncoder(instance_dim, class_log_offset)
        self.node_dim = IMAGE_FEATURE_DIM + instance_dim
        self.memory = SceneGraphMemory(capacity, self.node_dim, pin_goal)
        self.gcn = GCN(self.node_dim, out_dim, norm, last_relu, dropout, init_gain)
        self.zero_output = False  # model.graph_zero: the branch's measured effect (docs/results.md)

    def initial_state(self, batch_size: int, device) -> dict[str, torch.Tensor]:
        return self.memory.initial(batch_size, device)

    def goal_node(self, image: torch.Tensor, detections: torch.Tensor, num_detections: torch.Tensor) -> torch.Tensor:
        """``[F_Image ; F_Instance]`` of goal images (Eq. 12), float32 whatever the autocast: the same
        node the observation gets, from the goal view's F_Image (B, 256) and detections."""
        with torch.autocast(image.device.type, enabled=False):
            return torch.cat([image.float(), self.instance(detections, num_detections)], dim=-1)

    def _goal_nodes(self, obs: dict[str, torch.Tensor], start: torch.Tensor) -> torch.Tensor:
        """Node features of the goal images of starting episodes (zeros elsewhere, never read).

        Only those goals are encoded. Their detections are ``obs["imagegoal_detections"]`` /
        ``obs["imagegoal_num_detections"]``; without those keys (a caller that has none) the instance
        part is the empty-set feature, zeros.
        """
        goal = obs["imagegoal"]
        nodes = torch.zeros(goal.shape[0], self.node_dim, device=goal.device)
        idx = start.nonzero().squeeze(1)
        if idx.numel():
            det, num = goal_detections(obs)
            nodes = nodes.index_copy(0, idx, self.goal_node(self.node_encoder(goal[idx]), det[idx], num[idx]))
        return nodes

    def step(self, obs: dict[str, torch.Tensor], mem: dict[str, torch.Tensor], masks: torch.Tensor):
        missing = [k for k in ("detections", "num_detections") if k not in obs]
        if missing:
            raise KeyError(f"the scene graph needs the observation keys {missing} (the env's detector output, "
                           f"see docs/architecture.md); set model.scene_graph=false to run without them")
        goal_nodes = self._goal_nodes(obs, masks.view(-1) < 0.5)
        image = self.node_encoder(obs["rgb"])
        h_graph, mem = self.update(image, obs["detections"], obs["num_detections"], mem, masks, goal_nodes)
        return h_graph, {k: v.detach() for k, v in mem.items()}

    def update(self, image: torch.Tensor, detections: torch.Tensor, num_detections: torch.Tensor,
               mem: dict[str, torch.Tensor], masks: torch.Tensor, goal_nodes: torch.Tensor):
        """Reset, insert the goal node (where an episode starts) and the observation node, read out the GCN.

        ``image`` is F_Image of the observation (B, 256); -> (H_graph, new memory, not detached).
        """
        start = masks.view(-1) < 0.5
        image = image.float()
        # The memory and its argmax decisions stay float32 under autocast, so a bf16 update sees the
        # same graph a float32 rollout built.
        with torch.autocast(image.device.type, enabled=False):
            obs_node = torch.cat([image, self.instance(detections, num_detections)], dim=-1)
            mem = self.memory.reset(mem, masks)
            mem = self.memory.insert_goal(mem, goal_nodes.float(), start)
            mem = self.memory.insert(mem, obs_node, torch.ones_like(start))
            h_graph = self.gcn(mem["graph_nodes"], mem["graph_adj"], mem["graph_valid"])
            return (torch.zeros_like(h_graph) if self.zero_output else h_graph), mem
