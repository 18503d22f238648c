"""Inference fast path of the policy: the goal side of every fusion is computed once per episode.

Eq. 1 fuses ``Y_i = W1_i(g_i) * u_i + W2_i(g_i) . g_i``: both weight maps, the whole goal stream
``g_1..g_4``, the goal gate ``Conv(F_goal)`` of Eq. 16 and the goal's scene-graph node depend on the
goal image (and its detections, for the node) alone, which is fixed for an episode. ``GoalEncoder``
computes them (the *goal cache*);
``StepCore`` runs what changes every step (the observation stream, the fusion products, the scene
graph, the GRU and the heads) from that cache. The arithmetic is the reference path's, op for op,
so fp32 outputs match ``RFSGPolicy.act`` to rounding.

``FastPolicy`` keeps the cache in the recurrent state (``goal_*`` keys, batch-first like the rest)
and re-encodes the goal of an environment where its episode starts (``masks == 0``) or where its
goal image differs from the cached one (a cheap byte comparison), so it needs nothing beyond the
policy contract of docs/architecture.md. Both modules take plain tensors, which is what
``rfsg.models.export`` turns into ONNX graphs.
"""

from __future__ import annotations

import copy
import warnings

import torch
from torch import nn
from torch.distributions import Categorical

from rfsg.models.encoder import check_images, images_to_float, scale_env
from rfsg.models.policy import RFSGPolicy
from rfsg.models.resnet import ResNet9
from rfsg.models.scene_graph import goal_detections

STEP_INPUTS = ("rgb", "detections", "num_detections", "prev_actions", "masks")
GOAL_INPUTS = ("imagegoal", "imagegoal_detections", "imagegoal_num_detections")
STEP_OUTPUTS = ("logits", "value")


def goal_cache_names(policy: RFSGPolicy) -> tuple[str, ...]:
    """The goal-cache tensors of ``policy``, in the order ``GoalEncoder`` returns them."""
    enc = policy.encoder
    names = []
    for i, fusion in enumerate(enc.fusions):
        if fusion.weight1 is not None:
            names.append(f"goal_w1_{i}")
        names.append(f"goal_t2_{i}")
    if enc.scene_graph is not None:
        names += ["goal_gate", "goal_node"]
        if enc.goal_residual is not None:
            names.append("goal_residual")
    return tuple(names)


def graph_state_names(policy: RFSGPolicy) -> tuple[str, ...]:
    return ("rnn",) + (() if policy.encoder.scene_graph is None else ("graph_nodes", "graph_valid", "graph_adj"))


class GoalEncoder(nn.Module):
    """uint8 goal images (B, H, W, 3) and their detections (B, K, 6), counts (B, 1) -> the goal cache
    (``goal_cache_names`` order)."""

    def __init__(self, policy: RFSGPolicy):
        super().__init__()
        self.policy = policy

    def forward(self, imagegoal: torch.Tensor, imagegoal_detections: torch.Tensor,
                imagegoal_num_detections: torch.Tensor) -> tuple[torch.Tensor, ...]:
        enc = self.policy.encoder
        norm = enc.normalizer
        x = images_to_float(imagegoal, enc.resolution, "imagegoal")
        g = enc.goal.stem((x - norm._mean[:, 3:]) * torch.rsqrt(norm._var[:, 3:].clamp_min(1e-2)))
        out = []
        for stage, fusion in zip(enc.goal.stages, enc.fusions):
            g = stage(g)
            if fusion.weight1 is not None:
                out.append(fusion.weight1(g if fusion.focus is None else fusion.focus(g)))
            out.append(g if fusion.term2 is None else fusion.term2(g))
        if enc.scene_graph is not None:
            out.append(enc.goal_gate(g).flatten(1))
            sg = enc.scene_graph
            out.append(sg.goal_node(sg.node_encoder(imagegoal), imagegoal_detections, imagegoal_num_detections))
            if enc.goal_residual is not None:
                out.append(enc.goal_residual(g))
        return tuple(out)


def _normalized_blocks(blocks: torch.Tensor, mean: torch.Tensor, var: torch.Tensor) -> torch.Tensor:
    """The per-colour normaliser ``(x - mean) * rsqrt(max(var, 1e-2))`` on space-to-depth blocks, whose
    channel k holds colour ``k % 3``: the same arithmetic per pixel as normalising before the blocks."""
    reps = blocks.shape[1] // 3
    return (blocks - mean.view(1, 3, 1, 1).repeat(1, reps, 1, 1)) * torch.rsqrt(
        var.view(1, 3, 1, 1).clamp_min(1e-2)).repeat(1, reps, 1, 1)


def _paired(a: nn.Module, b: nn.Module) -> nn.Module:
    """One module computing ``a`` on channels [0, C) and ``b`` on [C, 2C): convolutions with twice the
    groups, GroupNorm with twice the groups (the same channel sets per group), other layers as they are."""
    if isinstance(a, nn.Conv2d):
        c = nn.Conv2d(2 * a.in_channels, 2 * a.out_channels, a.kernel_size, a.stride, a.padding,
                      groups=2 * a.groups, bias=a.bias is not None)
        c.weight.data = torch.cat([a.weight.data, b.weight.data])
        if a.bias is not None:
            c.bias.data = torch.cat([a.bias.data, b.bias.data])
        return c
    if isinstance(a, nn.GroupNorm):
        g = nn.GroupNorm(2 * a.num_groups, 2 * a.num_channels, a.eps)
        g.weight.data, g.bias.data = torch.cat([a.weight.data, b.weight.data]), torch.cat([a.bias.data, b.bias.data])
        return g
    if isinstance(a, nn.Sequential):
        return nn.Sequential(*[_paired(x, y) for x, y in zip(a, b)])
    return copy.deepcopy(a)


class PairedStreams(nn.Module):
    """The observation stream and the scene graph's node encoder as one ResNet9 of twice the width
    (batched encoders: one call per layer instead of two). A copy of the weights at construction."""

    def __init__(self, obs: ResNet9, node: ResNet9):
        super().__init__()
        self.stem = _paired(nn.Sequential(*obs.stem[1:]), nn.Sequential(*node.stem[1:]))
        self.stages = nn.ModuleList()
        for a, b in zip(obs.stages, node.stages):
            block = copy.deepcopy(a)
            block.convs = _paired(a.convs, b.convs)
            if a.downsample is not None:
                block.downsample = _paired(a.downsample, b.downsample)
            self.stages.append(block)


class StepCore(nn.Module):
    """One step from the goal cache: ``(*STEP_INPUTS, *state, *goal cache)`` -> ``(logits, value, *new state)``,
    with the state in ``graph_state_names`` order.

    ``paired``: run the observation stream and the node encoder as one double-width network
    (``PairedStreams``); measured within noise of two networks in the full step (docs/performance.md).
    """

    def __init__(self, policy: RFSGPolicy, paired: bool = False):
        super().__init__()
        self.policy = policy
        self.state_names = graph_state_names(policy)
        self.cache_names = goal_cache_names(policy)
        sg = policy.encoder.scene_graph
        self.paired = PairedStreams(policy.encoder.obs, sg.node_encoder.resnet) if paired and sg is not None else None

    def forward(self, rgb, detections, num_detections, prev_actions, masks, *tensors):
        p, enc = self.policy, self.policy.encoder
        k = len(self.state_names)
        state = dict(zip(self.state_names, tensors[:k]))
        cache = dict(zip(self.cache_names, tensors[k:]))
        norm = enc.normalizer
        blocks = self._frame_blocks(rgb)
        x = _normalized_blocks(blocks, norm._mean[:, :3], norm._var[:, :3])
        if self.paired is not None:
            u, image = self._paired_streams(x, blocks, cache)
        else:
            u = self._obs_stream(x, cache)
            image = None if enc.scene_graph is None else self._node_stream(blocks)
        new_graph = ()
        if enc.scene_graph is not None:
            h_graph, mem = self._graph(image, detections, num_detections, masks, state, cache["goal_node"])
            f_env = (cache["goal_gate"] * h_graph)[:, :, None, None].expand(-1, -1, *u.shape[2:])  # Eq. 16
            if "goal_residual" in cache:
                f_env = f_env + cache["goal_residual"]
            if enc.scale_env:
                f_env = scale_env(f_env, u)
            u = torch.cat([u, f_env], dim=1)
            new_graph = (mem["graph_nodes"], mem["graph_valid"], mem["graph_adj"])
        visual = enc.visual_fc(enc.compression(u))
        x = torch.cat([visual, p.embed_prev_actions(prev_actions, masks)], dim=-1)
        out, rnn = p.core.step(x, state["rnn"], masks)
        return (p.action_logits(out, visual), p.critic(out), rnn, *new_graph)

    @staticmethod
    def _fuse(u, cache, i):
        w1 = cache.get(f"goal_w1_{i}")
        return (u if w1 is None else w1 * u) + cache[f"goal_t2_{i}"]  # Eq. 1 with the cached goal terms

    def _frame_blocks(self, rgb):
        """uint8 (B, H, W, 3) -> float space-to-depth(4) blocks (B, 48, H/4, W/4) in [0, 1], straight from
        NHWC in one transpose (shared by the observation stream and the node encoder). Channel
        ``dy * 12 + dx * 3 + c`` holds pixel ``(4i + dy, 4j + dx)`` of colour c, as ``space_to_depth``."""
        check_images(rgb, self.policy.encoder.resolution, "rgb")
        b, h, w, c = rgb.shape
        blocks = rgb.view(b, h // 4, 4, w // 4, 4, c).permute(0, 2, 4, 5, 1, 3).reshape(b, 16 * c, h // 4, w // 4)
        return blocks.float() / 255.0

    def _obs_stream(self, x, cache):
        obs = self.policy.encoder.obs
        u = obs.stem[1:](x)  # stem without its SpaceToDepth: x is already in blocks
        for i, stage in enumerate(obs.stages):
            u = self._fuse(stage(u), cache, i)
        return u

    def _node_stream(self, blocks):
        """F_Image (Eq. 12): the frozen node encoder's last stage, average-pooled."""
        node = self.policy.encoder.scene_graph.node_encoder
        z = node.resnet.stem[1:](_normalized_blocks(blocks, node.mean, node.var))
        for stage in node.resnet.stages:
            z = stage(z)
        return node.centred(z.mean((2, 3)))

    def _paired_streams(self, x, blocks, cache):
        """-> (fused observation features, F_Image of the node encoder)."""
        node = self.policy.encoder.scene_graph.node_encoder
        z = self.paired.stem(torch.cat([x, _normalized_blocks(blocks, node.mean, node.var)], dim=1))
        for i, stage in enumerate(self.paired.stages):
            u, n = stage(z).chunk(2, dim=1)
            z = torch.cat([self._fuse(u, cache, i), n], dim=1)
        u, n = z.chunk(2, dim=1)
        return u, node.centred(n.mean((2, 3)))

    def _graph(self, image, detections, num_detections, masks, state, goal_node):
        """SceneGraph.update with the goal node taken from the cache and F_Image computed by the caller."""
        mem = {k: v for k, v in state.items() if k != "rnn"}
        return self.policy.encoder.scene_graph.update(image, detections, num_detections, mem, masks, goal_node)


class CachedGoalPolicy:
    """The policy API (``initial_state``, ``act``, ``get_value``) over an encode-goal / step pair.

    Subclasses provide ``_encode_goal(imagegoal, imagegoal_detections, imagegoal_num_detections) -> tuple``
    and ``_run_step(tensors) -> tuple`` on torch tensors; this class keeps the goal cache (and the goal
    image it came from) in the state.
    """

    state_names: tuple[str, ...]
    cache_names: tuple[str, ...]
    template: dict[str, torch.Tensor]  # batch-1 zeros of every cache tensor

    def _encode_goal(self, imagegoal, imagegoal_detections, imagegoal_num_detections):
        raise NotImplementedError

    def _run_step(self, tensors):
        raise NotImplementedError

    def initial_state(self, batch_size: int, device) -> dict[str, torch.Tensor]:
        state = self.base_initial_state(batch_size, device)
        for name, t in self.template.items():
            state[name] = t.to(device).expand(batch_size, *t.shape[1:]).clone()
        return state

    def _refresh_goal(self, obs, state, masks):
        """The goal cache for ``obs``: re-encoded (image and detections) where an episode starts or the
        goal image changed."""
        imagegoal = obs["imagegoal"]
        cached = state.get("goal_image")
        stale = masks.view(-1) < 0.5
        if cached is None or cached.shape != imagegoal.shape:
            stale = torch.ones_like(stale)
            cached = torch.zeros_like(imagegoal)
        else:
            stale = stale | (cached != imagegoal).flatten(1).any(1)
        cache = {k: state[k] for k in self.cache_names}
        idx = stale.nonzero().view(-1)
        if idx.numel():
            every = idx.numel() == imagegoal.shape[0]
            inputs = (imagegoal, *goal_detections(obs))
            fresh = self._encode_goal(*(inputs if every else [t[idx] for t in inputs]))
            for k, v in zip(self.cache_names, fresh):
                cache[k] = v if every else cache[k].index_copy(0, idx, v.to(cache[k].dtype))
            cached = imagegoal.clone() if every else cached.index_copy(0, idx, imagegoal[idx])
        return cache, cached

    def forward_step(self, obs, state, prev_actions, masks):
        """-> (logits, value, new_state)."""
        cache, goal_image = self._refresh_goal(obs, state, masks)
        tensors = [obs["rgb"], obs["detections"], obs["num_detections"], prev_actions, masks]
        tensors += [state[k] for k in self.state_names] + [cache[k] for k in self.cache_names]
        logits, value, *new = self._run_step(tensors)
        return logits, value, {**dict(zip(self.state_names, new)), **cache, "goal_image": goal_image}

    def act(self, obs, state, prev_actions, masks, deterministic: bool = False):
        """-> (value (B, 1), action (B, 1), log_prob (B, 1), new_state), as ``RFSGPolicy.act``."""
        logits, value, new_state = self.forward_step(obs, state, prev_actions, masks)
        dist = Categorical(logits=logits.float())
        action = dist.probs.argmax(-1) if deterministic else dist.sample()
        return value, action.unsqueeze(-1), dist.log_prob(action).unsqueeze(-1), new_state

    def get_value(self, obs, state, prev_actions, masks) -> torch.Tensor:
        return self.forward_step(obs, state, prev_actions, masks)[1]


class FastPolicy(CachedGoalPolicy):
    """Torch fast path for inference (eval mode, ``torch.inference_mode``).

    ``channels_last``: NHWC convolutions. ``bf16``: CPU/GPU autocast to bfloat16 for the networks
    (the graph memory stays float32; outputs then differ from fp32 by ~1e-2 relative). ``compile``:
    ``torch.compile`` the step (and goal encoder); on a compile error it warns and stays eager.
    ``paired``: ``StepCore(paired=True)`` (a copy of the weights: rebuild after changing the policy).
    """

    def __init__(self, policy: RFSGPolicy, *, channels_last: bool = False, bf16: bool = False,
                 compile: bool = False, freezing: bool = True, paired: bool = False):
        self.policy = policy.eval()
        self.goal_encoder, self.step_core = GoalEncoder(policy).eval(), StepCore(policy, paired).eval()
        self.state_names, self.cache_names = self.step_core.state_names, self.step_core.cache_names
        self.channels_last, self.bf16 = channels_last, bf16
        if channels_last:
            policy.to(memory_format=torch.channels_last)
        device = next(policy.parameters()).device
        self.device = device
        res = policy.encoder.resolution
        with torch.inference_mode():
            zero = self._encode_eager(torch.zeros(1, res, res, 3, dtype=torch.uint8, device=device),
                                      torch.zeros(1, 1, 6, device=device), torch.zeros(1, 1, dtype=torch.long, device=device))
        self.template = {k: torch.zeros_like(v) for k, v in zip(self.cache_names, zero)}
        self.template["goal_image"] = torch.zeros(1, res, res, 3, dtype=torch.uint8, device=device)
        self._goal_fn, self._step_fn = self.goal_encoder, self.step_core
        self.compiled = False
        if compile:
            self._try_compile(freezing)

    def base_initial_state(self, batch_size, device):
        return self.policy.initial_state(batch_size, device)

    def _autocast(self):
        return torch.autocast(self.device.type, dtype=torch.bfloat16, enabled=self.bf16)

    def _encode_eager(self, *goal):
        with self._autocast():
            return self.goal_encoder(*goal)

    def _encode_goal(self, *goal):
        with torch.inference_mode(), self._autocast():
            return tuple(t.float() for t in self._goal_fn(*goal))

    def _run_step(self, tensors):
        with torch.inference_mode(), self._autocast():
            return tuple(t.float() for t in self._step_fn(*tensors))

    def _try_compile(self, freezing: bool) -> None:
        """Compile both modules and run them once; any failure (e.g. the torch 2.13 freezing bug) -> eager."""
        import torch._inductor.config as inductor_config

        inductor_config.freezing = freezing
        goal_fn, step_fn = torch.compile(self.goal_encoder, dynamic=False), torch.compile(self.step_core, dynamic=False)
        res = self.policy.encoder.resolution
        state = self.initial_state(1, self.device)
        obs = {"rgb": torch.zeros(1, res, res, 3, dtype=torch.uint8, device=self.device),
               "imagegoal": torch.zeros(1, res, res, 3, dtype=torch.uint8, device=self.device),
               "detections": torch.zeros(1, 1, 6, device=self.device),
               "num_detections": torch.zeros(1, 1, dtype=torch.long, device=self.device)}
        try:
            self._goal_fn, self._step_fn = goal_fn, step_fn
            self.act(obs, state, torch.zeros(1, 1, dtype=torch.long, device=self.device),
                     torch.zeros(1, 1, device=self.device))
            self.compiled = True
        except Exception as e:  # inductor errors have no common base class
            warnings.warn(f"torch.compile failed ({type(e).__name__}: {str(e)[:200]}); using the eager fast path. "
                          f"freezing=False avoids the known torch 2.13 freezing bug.", RuntimeWarning)
            self._goal_fn, self._step_fn = self.goal_encoder, self.step_core
