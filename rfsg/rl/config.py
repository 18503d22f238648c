"""PPO and training-run settings (owned by ``rfsg.rl``).

The defaults are the official configuration (habitat-baselines PPO as resolved by RFSG's yaml list,
see docs/training.md); sizes derived from them (minibatch size, number of updates) are computed in
``rfsg.rl.trainer`` only.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from rfsg.errors import ConfigError


@dataclass
class PPOConfig:
    lr: float = 2.5e-4
    """Adam learning rate."""
    eps: float = 1e-5
    """Adam epsilon."""
    clip: float = 0.2
    """PPO clip range of the probability ratio (also the value-clip range, as in habitat)."""
    value_loss_coef: float = 0.5
    """Weight of the value loss."""
    entropy_coef: float = 0.01
    """Weight of the entropy bonus."""
    max_grad_norm: float = 0.2
    """Global gradient-norm clip over the whole policy."""
    ppo_epochs: int = 2
    """Passes over each rollout."""
    num_mini_batch: int = 2
    """Minibatches per epoch, split by environment (whole 128-step sequences per minibatch)."""
    num_steps: int = 128
    """Rollout length per environment."""
    gamma: float = 0.99
    """Discount."""
    gae_lambda: float = 0.95
    """GAE lambda."""
    use_clipped_value_loss: bool = True
    """Habitat's clipped value loss: max of the plain and the clipped squared error."""
    normalize_advantage: bool = False
    """Normalise advantages to zero mean, unit variance per minibatch (off in the official config)."""
    linear_lr_decay: bool = False
    """Decay the learning rate linearly to 0 over the run."""
    linear_clip_decay: bool = False
    """Decay the clip range linearly to 0 over the run."""
    encoder_lr_scale: float = 1.0
    """The encoder's learning rate (the ResNet9 streams, the fusions, the scene graph, the compression and
    ``visual_fc``) as a fraction of the others' (core, heads): below 1, the updates move the features the
    STOP switch reads less than the moves' GRU and actor (the decay and warm-ups apply to both)."""
    bootstrap_truncation: bool = True
    """Bootstrap the value of the final observation at the step limit (habitat treats it as terminal: false)."""
    critic_warmup_updates: int = 0
    """PIRLNav fine-tuning: train only the critic (actor and encoder frozen) for this many updates."""
    lr_warmup_updates: int = 0
    """PIRLNav fine-tuning: after the critic warm-up, ramp the learning rate linearly from 0 over this many updates."""
    sample_moves: bool = False
    """Rollouts act as ``eval.sample_moves`` does: STOP is the greedy decision, each move is drawn from the
    softmax over the moves alone. PPO then trains the moves only: its ratio and entropy are those of that
    softmax, and a STOP, a deterministic decision, carries log-probability 0 (no policy gradient; with
    ``model.stop_switch`` the switch learns from the supervision loss alone)."""
    il_coef: float = 0.0
    """train.algo=ppo: add this weight x DAgger's imitation loss (``il.inflection_weight``,
    ``il.label_smoothing``) on the rollout's own states, labelled by the env's expert (rfsg.rl.il.ImitationPPO)."""

    def validate(self) -> None:
        for name in ("lr", "eps", "ppo_epochs", "num_mini_batch", "num_steps"):
            if getattr(self, name) <= 0:
                raise ConfigError(f"'ppo.{name}' must be positive, got {getattr(self, name)}")
        if not 0 <= self.gamma <= 1 or not 0 <= self.gae_lambda <= 1:
            raise ConfigError("'ppo.gamma' and 'ppo.gae_lambda' must lie in [0, 1]")
        if self.il_coef < 0:
            raise ConfigError(f"'ppo.il_coef' must be >= 0 (0 = plain PPO), got {self.il_coef}")
        if not 0 < self.encoder_lr_scale <= 1:
            raise ConfigError(f"'ppo.encoder_lr_scale' must lie in (0, 1], got {self.encoder_lr_scale} "
                              "(to freeze the encoder, list it in train.frozen)")
        if self.critic_warmup_updates < 0 or self.lr_warmup_updates < 0:
            raise ConfigError("'ppo.critic_warmup_updates' and 'ppo.lr_warmup_updates' must be >= 0")


@dataclass
class ILConfig:
    beta_start: float = 1.0
    """Probability of executing the expert's action at frame 0."""
    beta_end: float = 0.0
    """... and from ``beta_frames`` on (linear in between)."""
    beta_frames: int = 200_000
    """Frames over which beta goes from beta_start to beta_end."""
    inflection_weight: float = 3.0
    """Loss weight of the steps where the expert's action changes (1 = off). Wijmans et al. use
    about 1 / (fraction of inflection steps); with 30-degree turns that fraction is about 0.3."""
    label_smoothing: float = 0.0
    """Cross-entropy label smoothing."""
    continue_after_wrong_stop: bool = True
    """Where the policy's own action is STOP and the expert's is not, execute the expert's action
    instead (the step is still trained on the expert's label): a premature STOP does not end the
    episode, so the rollout keeps visiting the states beyond it. false = plain DAgger."""
    value_loss_coef: float = 0.5
    """Weight of the critic's regression on the GAE returns (0 leaves the critic untrained)."""
    buffer_episodes: int = 0
    """Keep the last this many finished episodes of the rollouts (rfsg.rl.aggregate; 0: no buffer,
    plain DAgger). Emptied at every checkpoint, so that resume stays exact."""
    buffer_passes: int = 0
    """Extra minibatches per update drawn from the buffer, each ``ppo.num_steps`` x (num_envs /
    ppo.num_mini_batch) steps of whole episodes from a zero state: more gradient passes per rendered frame."""
    near_goal_weight: float = 1.0
    """Extra weight of the imitation term's steps within ``near_goal_distance`` of the goal (multiplies the
    inflection weight; 1 = off): where the expert turns to the goal view and STOPs."""
    near_goal_distance: float = 1.0
    """Geodesic distance (m) within which ``near_goal_weight`` and ``near_goal_moves_coef`` apply."""
    near_goal_moves_coef: float = 0.0
    """Weight of the moves-only cross-entropy on the steps within ``near_goal_distance`` where the expert moves
    (rfsg.rl.il.near_goal_moves_loss; 0 = none): the turn toward the goal view, no gradient to the STOP logit."""
    teacher: str = ""
    """A checkpoint whose frozen policy labels the imitation term instead of the env's expert (rfsg.rl.teacher,
    kickstarting): the term becomes KL(pi_teacher || pi_student) on the rollout's own states. "" = the expert."""

    def validate(self) -> None:
        for name in ("beta_start", "beta_end"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ConfigError(f"'il.{name}' is a probability and must lie in [0, 1], got {value}")
        if self.beta_frames < 0:
            raise ConfigError(f"'il.beta_frames' must be >= 0, got {self.beta_frames}")
        if self.inflection_weight <= 0:
            raise ConfigError(f"'il.inflection_weight' must be positive (1 turns it off), got {self.inflection_weight}")
        if self.near_goal_weight <= 0 or self.near_goal_distance <= 0:
            raise ConfigError(f"'il.near_goal_weight' ({self.near_goal_weight}) and 'il.near_goal_distance' "
                              f"({self.near_goal_distance}) must be positive (weight 1 turns it off)")
        if self.near_goal_moves_coef < 0:
            raise ConfigError(f"'il.near_goal_moves_coef' must be >= 0 (0 = none), got {self.near_goal_moves_coef}")
        if (self.near_goal_weight != 1.0 or self.near_goal_moves_coef) and self.teacher:
            raise ConfigError(f"'il.near_goal_weight' ({self.near_goal_weight}) and 'il.near_goal_moves_coef' "
                              f"({self.near_goal_moves_coef}) weight the expert's imitation term; with il.teacher "
                              f"({self.teacher}) the term is the teacher's KL: set one")
        if self.buffer_episodes < 0 or self.buffer_passes < 0:
            raise ConfigError("'il.buffer_episodes' and 'il.buffer_passes' must be >= 0")
        if self.buffer_passes and not self.buffer_episodes:
            raise ConfigError("'il.buffer_passes' draws from the episode buffer: set il.buffer_episodes > 0 too")
        if not 0.0 <= self.label_smoothing < 1.0:
            raise ConfigError(f"'il.label_smoothing' must lie in [0, 1), got {self.label_smoothing}")


@dataclass
class PretrainConfig:
    """``rfsg pretrain``: the encoder and goal-relative head on rendered view pairs (rfsg.rl.pretrain)."""

    scenes: int = 600
    """Train-split scenes rendered (the first ones with an allowed room count)."""
    val_scenes: int = 40
    """Val-split scenes rendered for the held-out metrics."""
    goals_per_scene: int = 8
    """Goal views per scene, drawn as the episode sampler draws goals."""
    near_per_goal: int = 4
    """Observation views near each goal: half within env.success_distance, half out to ``near_radius`` (geodesic)."""
    near_radius: float = 1.5
    """Metres."""
    far_per_scene: int = 32
    """Observation views uniform over the scene's free space."""
    landmark_per_goal: int = 0
    """Observation views per goal 2-4 m away (geodesic) facing the goal position: its landmark seen from
    afar, in view but not a STOP, the switch's hard negatives (issue 22 item 4)."""
    visible_fraction: float = 0.0
    """Share of the non-STOP pairs of a batch drawn among those that share a view (``shared_view_yaw``),
    where "which way" can be seen at all."""
    mask_direction: bool = False
    """Train the position and heading targets only on pairs that share a view (``shared_view_yaw``)."""
    shared_view_yaw: float = 180.0
    """Degrees: a pair shares a view where the goal position is in view of the observation and the two
    cameras' headings differ by at most this; it applies to ``visible_fraction`` and ``mask_direction``.
    180: the goal position in view is enough (what every run before session 10 used). On v1, 62% of
    those pairs have the goal camera turned more than 90 degrees from the observer's, showing nothing
    the observation shows (benchmarks/direction_by_view.py)."""
    augment_shift: int = 0
    """Training observations (not goals) shifted by up to this many pixels (replicated edges)."""
    augment_jitter: float = 0.0
    """Training observations (not goals): brightness and per-channel gain drawn from 1 +- this."""
    covis_coef: float = 0.0
    """Weight of the dense co-visibility target (0: off): a 1x1 conv on the goal-guided map of the third
    stage predicts, per 16 x 16 px cell of the observation, whether it shows an object that is also in
    view in the goal image (binary cross-entropy over the cells), so that the fusion learns where in
    the view the goal's contents lie. The head is training-only: the policy's weights keep their shape."""
    inview_coef: float = 0.0
    """Weight of the in-view target (0: off): a linear layer on the fused embedding (what the supervision
    head and the STOP switch read) predicts whether the goal position is in view from the observation
    (binary cross-entropy; rfsg.envs.visibility), reported as the held-out in-view AUC. Training-only."""
    depth_coef: float = 0.0
    """Weight of the coarse depth target (0: off): a 1x1 conv on the same goal-guided map as the
    co-visibility head predicts the log of each 16 x 16 px cell's mean depth in the observation (L1),
    geometry from the renderer's depth buffer. Training-only."""
    max_distance: float = 8.0
    """Pairs farther apart than this (geodesic metres) are not drawn."""
    stop_fraction: float = 0.35
    """Fraction of the drawn pairs whose observation is within env.success_distance of the goal."""
    batch_goals: int = 16
    """Goals per batch."""
    obs_per_goal: int = 8
    """Observations per goal in a batch (batch size = batch_goals * obs_per_goal)."""
    steps: int = 4000
    """Optimizer steps."""
    lr: float = 1.0e-3
    """Peak Adam learning rate (linear warm-up, then cosine decay to 10%); grad clip is ppo.max_grad_norm."""
    action_coef: float = 1.0
    """Weight of the cross-entropy of the policy's first action (zero GRU state) against the expert's
    (0: train the encoder and supervision head only, the GRU and actor stay at their initialisation)."""
    warmup_steps: int = 100
    eval_interval: int = 250
    eval_batches: int = 16
    """Fixed held-out batches of val pairs evaluated every ``eval_interval`` steps."""
    checkpoint_interval: int = 250
    render_workers: int = 2
    """Processes rendering the views (the result does not depend on it)."""
    trainable: Literal["all", "supervision", "fusion"] = "all"
    """all: the encoder, the supervision head, the GRU and the actor learn. supervision: only the
    supervision head learns, and the rest of the loaded policy stays as it is (eval mode: its input
    statistics too). With ``model.stop_switch`` that head's STOP logit is the switch, so this recalibrates
    a trained agent's STOP to another label (``env.stop_label_distance``, ``env.stop_label_angle``)
    without moving its policy. fusion: only the goal-guided fusions learn, to reproduce the fused maps
    and visual embedding of the model ``train.init_from`` loads (or ``fusion_teacher``; rfsg.rl.fusion_fit), which is how an
    RFSG agent takes over a trained FiLM agent's navigation; the pair targets are not used, so their
    coefficients (``action_coef``, ``covis_coef``, ``inview_coef``, ``depth_coef``) must be 0."""
    fusion_teacher: str = ""
    """``trainable: fusion``: the checkpoint whose fused maps the fusions learn (empty: the one
    ``train.init_from`` loads). Set it to go on from an earlier fit: ``train.init_from`` the fit's
    checkpoint, this the teacher."""
    fusion_also: list[str] = field(default_factory=list)
    """``trainable: fusion``: submodules of the policy that learn beside the fusions (e.g.
    ``[encoder.compression, encoder.visual_fc]``, the layers between the last fused map and the visual
    embedding), so that they can make up for what the fusions leave unfitted; empty: the fusions alone."""
    fusion_switch_coef: float = 0.0
    """``trainable: fusion``: weight of the STOP switch's own term, KL between the teacher's and the student's STOP
    probabilities (rfsg.rl.fusion_fit.switch_kl), beside the head's normalized MSE; 0: none."""
    rollout_policy: str = ""
    """``trainable: fusion``: a checkpoint whose own training episodes (greedy STOP, sampled moves) give
    the training pairs instead of the rendered views (rfsg.rl.rollout_pairs; empty: the rendered views).
    The held-out metrics stay on the rendered val views."""
    rollout_frames: int = 40000
    """Observations recorded with ``rollout_policy``."""
    rollout_envs: int = 8
    """Training envs stepped together while recording (env i seeded seed + i)."""
    cache_dir: str = ""
    """Where the rendered views are kept (empty: train.run_dir); a second run with the same scenes,
    version, resolution and seed reuses them."""

    def validate(self) -> None:
        for name in ("scenes", "val_scenes", "goals_per_scene", "far_per_scene", "batch_goals", "obs_per_goal",
                     "steps", "eval_interval", "eval_batches", "checkpoint_interval"):
            if getattr(self, name) < 1:
                raise ConfigError(f"'pretrain.{name}' must be at least 1, got {getattr(self, name)}")
        if not 0.0 < self.shared_view_yaw <= 180.0:
            raise ConfigError(f"'pretrain.shared_view_yaw' is an angle in degrees in (0, 180], got {self.shared_view_yaw}")
        if not 0.0 <= self.visible_fraction <= 1.0:
            raise ConfigError(f"'pretrain.visible_fraction' must lie in [0, 1], got {self.visible_fraction}")
        if self.augment_shift < 0 or not 0.0 <= self.augment_jitter < 1.0 or self.landmark_per_goal < 0:
            raise ConfigError("'pretrain.augment_shift' and 'landmark_per_goal' must be >= 0 and "
                              f"'pretrain.augment_jitter' in [0, 1), got {self.augment_shift}, "
                              f"{self.landmark_per_goal}, {self.augment_jitter}")
        if self.trainable not in ("all", "supervision", "fusion"):
            raise ConfigError(f"'pretrain.trainable' must be all, supervision or fusion, got {self.trainable!r}")
        used = {k: getattr(self, k) for k in ("action_coef", "covis_coef", "inview_coef", "depth_coef") if getattr(self, k)}
        if self.trainable == "fusion" and used:
            raise ConfigError(f"pretrain.trainable=fusion trains on the teacher's fused maps alone, but {used} would "
                              "add targets that nothing trains: set them to 0")
        if self.rollout_policy and (self.trainable != "fusion" or self.visible_fraction or self.mask_direction):
            raise ConfigError(f"pretrain.rollout_policy ({self.rollout_policy}) records frames without the expert's "
                              "labels or visibility, which only the fusion fit does without: set pretrain.trainable=fusion, "
                              f"visible_fraction=0 and mask_direction=false (got {self.trainable!r}, "
                              f"{self.visible_fraction}, {self.mask_direction})")
        if self.fusion_switch_coef < 0 or (self.fusion_switch_coef and self.trainable != "fusion"):
            raise ConfigError(f"pretrain.fusion_switch_coef ({self.fusion_switch_coef}) weights a term of the fusion fit: "
                              f"it must be >= 0, and > 0 only with pretrain.trainable=fusion (got {self.trainable!r})")
        if self.fusion_also and self.trainable != "fusion":
            raise ConfigError(f"pretrain.fusion_also ({self.fusion_also}) trains modules beside the fusions of "
                              f"pretrain.trainable=fusion, got trainable={self.trainable!r}")
        if self.rollout_policy and min(self.rollout_frames, self.rollout_envs) < 1:
            raise ConfigError(f"'pretrain.rollout_frames' and 'rollout_envs' must be at least 1, got "
                              f"{self.rollout_frames} and {self.rollout_envs}")
        if not 0.0 <= self.stop_fraction <= 1.0:
            raise ConfigError(f"'pretrain.stop_fraction' must lie in [0, 1], got {self.stop_fraction}")
        if min(self.covis_coef, self.inview_coef, self.depth_coef) < 0:
            raise ConfigError(f"'pretrain.covis_coef', 'inview_coef' and 'depth_coef' must be >= 0, got "
                              f"{self.covis_coef}, {self.inview_coef} and {self.depth_coef}")


@dataclass
class TrainConfig:
    algo: str = "ppo"
    """ppo: reinforcement learning (the paper); il: DAgger imitation of the env's shortest-path
    expert (rfsg.rl.il, settings in the il section). Both share storage, checkpoints, resume, DD-PPO
    and the optimisation settings of the ppo section (lr, eps, max_grad_norm, num_steps,
    ppo_epochs, num_mini_batch, gamma, gae_lambda)."""
    supervision_coef: float = 1.0
    """Weight of the goal-relative supervision losses when model.supervision is on (either algo)."""
    stop_coef: float = 1.0
    """Extra weight of the supervision loss's STOP-success term (with ``model.stop_switch``, the switch's only
    training signal under ``ppo.sample_moves``), on top of ``supervision_coef``: the term is a mean over every
    step, of which few stand at the goal's view, so it is small beside the others (0.05 against 0.3-0.7)."""
    num_envs: int = 10
    """Environments per process (per DD-PPO worker)."""
    total_frames: int = 1_000_000
    """Stop after this many environment steps, summed over all workers."""
    run_dir: str = "runs/default"
    """Where checkpoints (ckpt/), TensorBoard events (tb/), metrics.jsonl and config.yaml go."""
    checkpoint_interval: int = 100
    """Write a checkpoint every this many updates (and always at the end). Environments are reset with
    fresh seeds at every checkpoint, so that a resumed run continues exactly like an uninterrupted one."""
    keep_checkpoints: int = 3
    """Keep the last K numbered checkpoints, plus latest.pt."""
    log_interval: int = 10
    """Write TensorBoard/JSONL metrics every this many updates."""
    window: int = 50
    """Episodes in the rolling SR/SPL/reward window."""
    progress: bool = True
    """Show a tqdm progress bar on rank 0."""
    bf16: bool = False
    """bf16 autocast for the PPO update (and rollouts) — 1.4-1.8x on CPUs with AMX, see docs/training.md."""
    num_threads: int = 0
    """torch intra-op threads of the learner's update (0: leave torch's default)."""
    rollout_threads: int = 1
    """torch intra-op threads while collecting a rollout, when the env workers share the cores with
    the batched ``act`` (0: as num_threads). OpenMP threads spin-wait: on a 2-core machine a batch-1
    act measured 13 ms with 1 thread and ~700 ms with 2 while another process was busy."""
    sync_frac: float = 1.0
    """DD-PPO straggler preemption: a worker ends its rollout early once this fraction of workers have
    finished theirs (after at least 25% of the steps). 1.0 turns it off; the official value is 0.6."""
    dist_backend: str = "auto"
    """torch.distributed backend: auto (nccl on CUDA, else gloo), gloo or nccl."""
    init_from: str = ""
    """Fine-tune from this checkpoint (the CLI's --init-from). Keys whose name contains 'action'
    are skipped and the critic re-initialised, as in the official RFSG pipeline."""
    init_reset_critic: bool = True
    """With init_from: re-initialise the critic after loading."""
    init_keep_actions: bool = False
    """With init_from: also load the action-dependent tensors (previous-action embedding, actor), to
    continue a run of the same action space (an IL snapshot) rather than fine-tune across action spaces."""
    frozen: list[str] = field(default_factory=list)
    """Submodules of the policy (dotted names: ``encoder``, ``supervision``, ``encoder.fusions``) that do not
    learn: no gradient reaches their parameters, and they stay in eval mode, so their running input
    statistics stay as loaded. With ``encoder`` and ``supervision`` frozen, the stop switch (the head's STOP
    logit on the visual embedding) computes what it did at the start, and PPO trains the recurrent core,
    the actor and the critic on it."""

    def validate(self) -> None:
        if self.num_envs <= 0 or self.total_frames <= 0:
            raise ConfigError("'train.num_envs' and 'train.total_frames' must be positive")
        if self.checkpoint_interval <= 0 or self.keep_checkpoints <= 0 or self.log_interval <= 0:
            raise ConfigError("'train.checkpoint_interval', 'keep_checkpoints' and 'log_interval' must be positive")
        if not 0 < self.sync_frac <= 1:
            raise ConfigError(f"'train.sync_frac' must lie in (0, 1], got {self.sync_frac}")
        if self.algo not in ("ppo", "il"):
            raise ConfigError(f"'train.algo' must be ppo or il, got {self.algo!r}")
        if self.num_threads < 0 or self.rollout_threads < 0:
            raise ConfigError("'train.num_threads' and 'train.rollout_threads' must be >= 0")
        if self.stop_coef < 0:
            raise ConfigError(f"'train.stop_coef' must be >= 0 (1: the STOP term weighted as the others), got {self.stop_coef}")
        if self.dist_backend not in ("auto", "gloo", "nccl"):
            raise ConfigError(f"'train.dist_backend' must be auto, gloo or nccl, got {self.dist_backend!r}")
