"""The encoder of the policy: observation and goal ResNet9 streams fused after every stage, the
self-distillation loss, the scene-graph feature F_env and the compression to the visual embedding.

Shapes at 128 x 128: each stream 32x32x32 -> 64x16x16 -> 128x8x8 -> 256x4x4; ``[u_4 ; F_env]``
(256 + 32) -> Conv3x3 -> 32x4x4 = 512 -> Linear -> 128. Without the scene graph the compression sees
u_4 alone (256 channels), which is FGPrompt's mid-fusion encoder.
"""

from __future__ import annotations

from contextlib import contextmanager

import torch
from torch import nn

from rfsg.models.config import ModelConfig
from rfsg.models.distill import SelfDistillation
from rfsg.models.fusion import make_fusion
from rfsg.models.resnet import STAGE_CHANNELS, ResNet9, RunningMeanAndVar
from rfsg.models.scene_graph import NodeEncoder, SceneGraph

COMPRESSED_CHANNELS = 32
GRAPH_DIM = 32


def check_images(images: torch.Tensor, resolution: int, key: str) -> None:
    """Raise unless ``images`` is (B, resolution, resolution, 3)."""
    if images.dim() != 4 or tuple(images.shape[1:]) != (resolution, resolution, 3):
        raise ValueError(f"observation '{key}' must be (B, {resolution}, {resolution}, 3) as set by "
                         f"env.resolution, got {tuple(images.shape)}")


def images_to_float(images: torch.Tensor, resolution: int, key: str) -> torch.Tensor:
    """uint8 (B, H, W, 3) -> float (B, 3, H, W) in [0, 1]."""
    check_images(images, resolution, key)
    return images.permute(0, 3, 1, 2).float() / 255.0


def scale_env(f_env: torch.Tensor, u: torch.Tensor) -> torch.Tensor:
    """``model.graph_scale=backbone``: F_env (B, C, H, W) rescaled per sample to the RMS of u_4 (B, C', H, W).

    Adam moves every weight by about the learning rate whatever its input's size, so a feature three
    orders of magnitude below its neighbours stays invisible to the conv that reads both. The target
    size is detached so that the graph cannot pull the backbone's scale; the division is not, so the
    gradient is that of a normalisation. F_env = 0 (``model.graph_zero``) stays 0."""
    target = u.detach().pow(2).mean((1, 2, 3), keepdim=True).sqrt()
    return f_env * (target / f_env.pow(2).mean((1, 2, 3), keepdim=True).sqrt().clamp_min(1e-12))


class GoalFusionEncoder(nn.Module):
    def __init__(self, cfg: ModelConfig, resolution: int, node_encoder: NodeEncoder | None = None):
        super().__init__()
        self.resolution = resolution
        self.normalizer = RunningMeanAndVar(6)
        self.obs = ResNet9(3)
        self.goal = ResNet9(3)
        self.fusions = nn.ModuleList(make_fusion(cfg.fusion, c, cfg.sca_scale) for c in STAGE_CHANNELS)
        self.distill = SelfDistillation(cfg.distill_loss, cfg.simam_lambda) if cfg.distill else None
        self.distill_coef = cfg.distill_coef
        self._captured: list[torch.Tensor] | None = None
        self.scene_graph = None
        in_channels = STAGE_CHANNELS[-1]
        if cfg.scene_graph:
            if node_encoder is None:
                raise ValueError("the scene graph needs a node encoder (see rfsg.models.scene_graph)")
            self.scene_graph = SceneGraph(node_encoder, cfg.graph_nodes, cfg.instance_dim, cfg.class_log_offset,
                                          cfg.graph_adjacency_norm, cfg.graph_last_relu, cfg.graph_dropout, GRAPH_DIM,
                                          init_gain=cfg.graph_init_gain, pin_goal=cfg.graph_pin_goal)
            if cfg.instance_mlp_frozen:
                self.scene_graph.instance.requires_grad_(False)
            c = STAGE_CHANNELS[-1]
            # Conv(F_goal) of Eq. 15: a sigmoid channel gate from the goal's last stage.
            self.goal_gate = nn.Sequential(nn.AdaptiveAvgPool2d(1), nn.Conv2d(c, 128, 1), nn.ReLU(inplace=True),
                                           nn.Conv2d(128, GRAPH_DIM, 1), nn.Sigmoid())
            self.goal_residual = nn.Conv2d(c, GRAPH_DIM, 1) if cfg.graph_goal_residual else None
            self.scale_env = cfg.graph_scale == "backbone"
            in_channels += GRAPH_DIM
        self.compression = nn.Sequential(
            nn.Conv2d(in_channels, COMPRESSED_CHANNELS, 3, padding=1, bias=False),
            nn.GroupNorm(1, COMPRESSED_CHANNELS),
            nn.ReLU(inplace=True),
        )
        spatial = resolution // 32
        self.visual_fc = nn.Sequential(nn.Flatten(), nn.Linear(COMPRESSED_CHANNELS * spatial * spatial, cfg.hidden_size),
                                       nn.ReLU(inplace=True))

    def initial_state(self, batch_size: int, device) -> dict[str, torch.Tensor]:
        return {} if self.scene_graph is None else self.scene_graph.initial_state(batch_size, device)

    @contextmanager
    def capture_stages(self):
        """Inside the block every forward appends the goal-guided observation map of each stage (u_1..u_4,
        after its fusion, Eq. 1) to the yielded list, with its graph: what a dense auxiliary head reads
        (rfsg pretrain's co-visibility target) without a second forward."""
        outer, self._captured = self._captured, []
        try:
            yield self._captured
        finally:
            self._captured = outer

    def forward(self, obs: dict[str, torch.Tensor], graph_state: dict[str, torch.Tensor], masks: torch.Tensor,
                with_aux: bool = False, goal_index: torch.Tensor | None = None):
        """-> (visual embedding (B, hidden), distillation loss or None, new graph state).

        ``goal_index`` (B,): ``obs["imagegoal"]`` then holds M distinct goal images and row b of the
        batch uses goal ``goal_index[b]``. The goal stream and the goal side of every fusion run on the
        M goals only and are gathered to the B rows: the same numbers as the B-row computation
        (GroupNorm is per sample), and its gradients add up in the gather.
        """
        rgb = images_to_float(obs["rgb"], self.resolution, "rgb")
        goal = images_to_float(obs["imagegoal"], self.resolution, "imagegoal")
        spread = (lambda t: t) if goal_index is None else (lambda t: t.index_select(0, goal_index))
        if self.training:  # the running statistics see every row, as the B-row computation does
            self.normalizer.update(torch.cat([rgb, spread(goal)], dim=1))
        u = self.obs.stem(self.normalizer.normalize(rgb, slice(0, 3)))
        g = self.goal.stem(self.normalizer.normalize(goal, slice(3, 6)))
        pre_u, gs = [], []
        for obs_stage, goal_stage, fusion in zip(self.obs.stages, self.goal.stages, self.fusions):
            u, g = obs_stage(u), goal_stage(g)
            pre_u.append(u)
            gs.append(g)
            w1, t2 = fusion.goal_terms(g)
            u = fusion.apply_terms(u, None if w1 is None else spread(w1), spread(t2))
            if self._captured is not None:
                self._captured.append(u)
        aux = None
        if with_aux and self.distill is not None:
            aux = self.distill_coef * self.distill(pre_u, [spread(x) for x in gs])
        new_graph = {}
        if self.scene_graph is not None:
            graph_obs = obs if goal_index is None else {**obs, "imagegoal": obs["imagegoal"].index_select(0, goal_index)}
            h_graph, new_graph = self.scene_graph.step(graph_obs, graph_state, masks)
            f_env = spread(self.goal_gate(g)) * h_graph[:, :, None, None]  # Eq. 15
            f_env = f_env.expand(-1, -1, *u.shape[2:])
            if self.goal_residual is not None:
                f_env = f_env + spread(self.goal_residual(g))
            if self.scale_env:
                f_env = scale_env(f_env, u)
            u = torch.cat([u, f_env], dim=1)
        return self.visual_fc(self.compression(u)), aux, new_graph
