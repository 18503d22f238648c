"""Policy network settings (owned by ``rfsg.models``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from rfsg.errors import ConfigError

FUSIONS = (
    # Tab. "feature fusion architecture": FiLM (the FGPrompt baseline) and its ablations.
    "film",
    "film_wo_w1",
    "film_wo_w2",
    "film_wo_w1_w2",
    # Tab. "ablation of SCA": a feature-focus module on the goal feature in front of FiLM's W1.
    "cam",
    "sam",
    "sca_serial",
    "sca_parallel_add",
    "sca_wo_channel",
    "sca_wo_spatial",
    "sca",
    # Tab. "ablation of WDM": WDM in place of FiLM's 1x1 convolutions.
    "wdm",
    "wdm_wo_a",
    "wdm_wo_x",
    "wdm_wo_b",
    # The full method: SCA feeding WDM (Eqs. 1-7).
    "rfsg",
)


@dataclass
class ModelConfig:
    fusion: str = "rfsg"
    """Goal-guided fusion at the end of each ResNet9 stage (Eq. 1): film (FGPrompt), rfsg (SCA + WDM),
    or an ablation row: film_wo_w1, film_wo_w2, film_wo_w1_w2, cam, sam, sca_serial, sca_parallel_add,
    sca_wo_channel, sca_wo_spatial, sca, wdm, wdm_wo_a, wdm_wo_x, wdm_wo_b (see docs/model.md)."""
    sca_scale: Literal["width", "channels"] = "width"
    """SCA temperature sqrt(d_k): width = the token length W the dot product runs over (official code);
    channels = the number of channels, as the paper's text defines d_k."""
    distill: bool = True
    """Self-distillation auxiliary loss (Eqs. 8-10); computed in evaluate_actions only."""
    distill_loss: Literal["cosine", "mse"] = "cosine"
    """cosine: 1 - cos between the SimAM 3D weights (the paper, Eq. 10); mse: MSE between the
    channel-averaged SimAM maps (the official code)."""
    distill_coef: float = 1.0
    """Weight of the distillation loss in the PPO loss (the official code adds it with weight 1)."""
    simam_lambda: float = 1e-4
    """SimAM regulariser lambda (Eq. 9)."""
    scene_graph: bool = True
    """Image scene graph branch F_env (Eqs. 11-15)."""
    graph_nodes: int = 16
    """N: nodes per environment's memory; when full, a new node replaces the most similar one."""
    graph_adjacency_norm: Literal["symmetric", "none"] = "symmetric"
    """symmetric: D^-1/2 (G + I) D^-1/2 (the G-hat of Eq. 14, degrees of |G + I|); none: G + I (official)."""
    graph_last_relu: bool = True
    """ReLU after the third GCN layer too, as Eq. 14 writes it; false = the official code (linear last layer)."""
    graph_goal_residual: bool = False
    """Add Conv1x1(F_goal) to F_env as the official code does; false = Eq. 15 exactly."""
    graph_init_gain: float = 0.5
    """Xavier-normal gain of the three GCN weight matrices (zero bias). 0.5 puts H_graph at about 5e-2 at
    init with the normalised adjacency, and the GCN weight gradients within 10x of the fusion blocks'
    (docs/model.md); 0.02 = the official init, under which H_graph is about 3e-6."""
    graph_scale: Literal["backbone", "none"] = "backbone"
    """backbone: F_env is rescaled, per sample, to the root-mean-square of u_4 beside it (the scale is
    taken without gradient through u_4), so that the compression conv sees both at one size; none: F_env
    as Eq. 15 gives it (the paper and the official code), under which a trained RFSG had F_env at 0.001
    of u_4 by RMS and zeroing the graph changed no episode (docs/model.md). Checkpoints saved before this
    option read as none."""
    graph_pin_goal: bool = True
    """Keep the goal node in slot 0 for the whole episode: a full memory replaces the most similar of the
    other nodes. false = the goal is a node like any other and can be replaced (docs/model.md)."""
    graph_dropout: float = 0.0
    """Dropout between GCN layers (official 0.1). Non-zero breaks the act / evaluate_actions equality in train mode."""
    node_encoder: str | None = None
    """Frozen ResNet9 of the scene-graph nodes: a file made by `rfsg encoder export --from-checkpoint C`.
    null = a frozen random-init ResNet9 seeded by node_encoder_seed (a quick-start setting)."""
    node_encoder_seed: int = 0
    """Seed of the random node encoder used when node_encoder is null."""
    node_center: bool = True
    """Standardise F_Image by the node-encoder file's feature_mean and feature_scale before Eqs. 13-14 (a
    deviation, docs/model.md); false = raw features, as the paper writes Eq. 13 and the official code does.
    A file without these statistics (and the random encoder) is raw either way."""
    class_log_offset: float = 2.0
    """O_class = log(class_id + offset) (the official code uses 2, so class 0 stays finite)."""
    instance_dim: int = 32
    """Width of the instance feature F_Instance (Eq. 11)."""
    instance_mlp_frozen: bool = False
    """Freeze the instance MLP at its seeded init, like the official random, never trained position_emb."""
    supervision: bool = False
    """Goal-relative supervision head (rfsg.models.supervision), a training-only auxiliary task
    added to the paper; its loss weight is train.supervision_coef."""
    graph_zero: bool = False
    """H_graph replaced by zeros (the memory is still built): the graph branch switched off in a trained
    policy, to measure what it contributes (``rfsg eval ... model.graph_zero=true``)."""
    stop_gate: bool = False
    """Gate STOP by the supervision head's STOP-success classifier (needs model.supervision): the STOP
    logit gets log sigmoid(success logit) added, in act, evaluation and training alike. An addition
    to the paper (docs/model.md)."""
    stop_switch: bool = False
    """STOP decided by a switch that reads only the fused (observation, goal) embedding, never the GRU:
    the supervision head's STOP-success classifier (needs model.supervision). pi(STOP) = s and
    pi(move) = (1 - s) * actor's softmax over the moves, with s = sigmoid(switch logit -
    logit(stop_threshold)); the actor's own STOP logit is unused, so STOP cannot be timed by the
    recurrent state (issue 22). An addition to the paper (docs/model.md)."""
    stop_threshold: float = 0.5
    """The switch's operating point: s = 0.5 where the classifier's probability equals this (tuned on val;
    train at 0.5). Greedy STOP wins where s beats the best move's (1 - s) * pi(move)."""
    hidden_size: int = 128
    """GRU hidden size and visual fc output."""
    num_recurrent_layers: int = 2
    """GRU layers."""
    prev_action_dim: int = 32
    """Size of the previous-action embedding (Embedding(num_actions + 1, d); index 0 = episode start)."""

    def validate(self) -> None:
        if self.fusion not in FUSIONS:
            raise ConfigError(f"'model.fusion' must be one of {list(FUSIONS)}, got {self.fusion!r}")
        for name in ("graph_nodes", "instance_dim", "hidden_size", "num_recurrent_layers", "prev_action_dim"):
            if getattr(self, name) <= 0:
                raise ConfigError(f"'model.{name}' must be positive, got {getattr(self, name)}")
        if self.scene_graph and self.graph_pin_goal and self.graph_nodes < 2:
            raise ConfigError(f"'model.graph_nodes' must be at least 2 with model.graph_pin_goal=true (slot 0 holds "
                              f"the goal), got {self.graph_nodes}")
        if self.graph_init_gain <= 0:
            raise ConfigError(f"'model.graph_init_gain' must be positive, got {self.graph_init_gain}")
        if self.stop_gate and not self.supervision:
            raise ConfigError("'model.stop_gate' reads the supervision head's STOP-success classifier: "
                              "set model.supervision=true as well")
        if self.stop_switch and not self.supervision:
            raise ConfigError("'model.stop_switch' is the supervision head's STOP-success classifier: "
                              "set model.supervision=true as well")
        if self.stop_switch and self.stop_gate:
            raise ConfigError("'model.stop_switch' and 'model.stop_gate' both decide STOP: choose one")
        if not 0.0 < self.stop_threshold < 1.0:
            raise ConfigError(f"'model.stop_threshold' is a probability in (0, 1), got {self.stop_threshold}")
        if not 0.0 <= self.graph_dropout < 1.0:
            raise ConfigError(f"'model.graph_dropout' must lie in [0, 1), got {self.graph_dropout}")
        if self.class_log_offset <= 0:
            raise ConfigError(f"'model.class_log_offset' must be positive (log of class 0), got {self.class_log_offset}")
