"""Environment and task settings (owned by ``rfsg.envs``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from rfsg.envs.habitat.config import HabitatConfig
from rfsg.errors import ConfigError


@dataclass
class EnvConfig:
    backend: Literal["miniworld", "habitat"] = "miniworld"
    """Simulator: the embedded MiniWorld apartments, or habitat-lab (Gibson/HM3D, see docs/habitat.md)."""
    version: Literal["v0", "v1"] = "v1"
    """MiniWorld benchmark: v1 (``rfsg/ImageNav-v1``: per-room looks, paintings, furniture, goals that show
    a landmark; docs/envs.md) or v0 (``-v0``, kept unchanged so that v0 results reproduce). Picks the
    scenes, the shipped episode sets and the shipped YOLO weights."""
    split: str = "train"
    """Scene split: train, val, test or test_unseen (held-out textures, larger layouts)."""
    resolution: int = 128
    """Square RGB and goal image size in pixels (64 for fast runs)."""
    hfov: float = 90.0
    """Horizontal field of view in degrees."""
    num_actions: Literal[4, 5] = 5
    """5: STOP, FORWARD, LEFT, RIGHT, BACKWARD (the paper); 4: Habitat parity without BACKWARD."""
    forward_step: float = 0.25
    """Metres per FORWARD/BACKWARD."""
    turn_angle: float = 30.0
    """Degrees per TURN_LEFT/TURN_RIGHT."""
    success_distance: float = 1.0
    """STOP at a geodesic distance below this (m) from the goal is a success."""
    max_steps: int = 500
    """Episode step limit (the paper trains with 1000 and evaluates with 500)."""
    reward: Literal["habitat", "distance_to_view"] = "distance_to_view"
    """habitat: slack + decrease in geodesic distance + success bonus; distance_to_view: FGPrompt/ZER."""
    slack_reward: float = -0.01
    """Reward added every step (negative: a time penalty)."""
    success_reward: float = 2.5
    """Bonus paid on a successful STOP (times the view-match score for distance_to_view)."""
    view_match_weight: float = 0.5
    """distance_to_view: share of the success bonus paid only when the heading is within view_match_angle of the goal's."""
    view_match_angle: float = 25.0
    """distance_to_view: heading tolerance in degrees for the view-match part of the bonus."""
    official_view_match_bug: bool = False
    """Reproduce the official ViewMatch bug (success radius read as 0 m), so the success bonus is never paid."""
    max_detections: int = 16
    """K: the detections observation is a K x 6 array (x1, y1, x2, y2, confidence, class id)."""
    detections: bool = True
    """Read ground-truth detections each step; false leaves the detections observation all zeros."""
    supervision: bool = False
    """Add the privileged training signals to every reset/step info: ``expert_action`` (the
    shortest-path expert's action for the returned observation) and ``goal_relative`` (see
    ``rfsg.envs.supervision``). Set by the trainer for ``train.algo=il`` and the supervision head;
    the policy never reads them."""
    expert_stop_distance: float = 0.0
    """The expert of ``expert_action`` calls STOP closer than this to the goal (m); 0 = half the
    success distance (rfsg.envs.imagenav.ImageNavEnv.oracle_action's default)."""
    expert: Literal["shortest", "search"] = "shortest"
    """The expert of ``expert_action`` and the oracle agent: shortest (the shortest path to the goal,
    which it knows from the start) or search (rfsg.envs.search: explores rooms and frontiers until the
    goal position has been in view, then the shortest path; issue 22 item 3)."""
    search_view_yaw: float = 180.0
    """Degrees. The searching expert counts the goal as seen once its position has been in view with the
    heading within this of the goal view's. 180: the position in view is enough (issue 22's rule). But the
    position in view says where the goal camera stands, not what it shows: turned away, the goal image
    shows nothing the frame does, and the shortest path that follows cannot be learned from the frames.
    60: the frame shares the goal image's view (docs/results.md, "What the direction target asks")."""
    search_seen_within: float = 0.0
    """Metres. The searching expert also counts the goal as seen from closer than this to it (geodesic),
    at a heading within ``search_view_yaw``; 0: never. Near the goal its position is beside or behind the
    camera: on the val traces of the view-rule agent, 922 of the 1,003 steps within 1 m and 60 deg had the
    goal position out of view, so the view rule alone kept the expert exploring where the frame already
    shows the goal image, and the student learned to leave it (docs/results.md). 1.0 (the success
    distance) ends the search there."""
    expert_stop_heading: float = 0.0
    """Degrees. Inside its stop distance the expert (``expert_action`` and the oracle agent) first
    turns in place until its heading is within this of the goal view's, then STOPs, so that the frame
    at STOP is close to the goal image (issue 22). 0 = STOP at any heading (the behaviour before).
    Otherwise at least half of env.turn_angle, the error of the nearest reachable heading."""
    stop_label_angle: float = 30.0
    """Degrees. The ``stop_success`` bit of ``goal_relative`` (the supervision head's STOP label) is a
    view match: within env.success_distance and with the heading within this of the goal view's.
    180 = heading-free (the label before issue 22); NRNS's stop switch uses 60."""
    stop_label_distance: float = 0.0
    """Metres. The ``stop_success`` bit's distance: within this (and ``stop_label_angle``). 0 = the
    success distance (the label before session 10). The expert STOPs inside half of it, but a label
    positive out to the success radius puts the switch's errors on the radius: FiLM v2's wrong STOPs on
    val include 10 at 1.04-1.28 m. 0.5 matches the expert's own STOP distance."""
    near_start_fraction: float = 0.0
    """Sampled episodes only: this share starts inside the success distance at a random heading, so
    the expert turns before it STOPs and a STOP cannot be timed by counting FORWARDs (issue 22)."""
    det_min_pixels: int = 2
    """Objects covering fewer pixels of the observation than this are not detected."""
    det_box_jitter: float = 0.0
    """Noise: std of each box edge as a fraction of the box width/height."""
    det_miss_rate: float = 0.0
    """Noise: probability that a visible object is not reported."""
    det_false_positives: float = 0.0
    """Noise: mean number (Poisson) of spurious boxes per frame, with random class, place and size."""
    det_confidence_noise: float = 0.0
    """Noise: confidence of true boxes is 1 - |N(0, this)| (clipped to [0.01, 1]); false positives draw U(0.25, 1)."""
    min_rooms: int = 2
    """Use only scenes with at least this many rooms (2-8; test_unseen has 6-8)."""
    max_rooms: int = 8
    """Use only scenes with at most this many rooms (2 with near goals makes a tiny learning task)."""
    min_goal_distance: float = 1.5
    """Sampled episodes: smallest start-to-goal geodesic distance (m)."""
    max_goal_distance: float = 10.0
    """Sampled episodes: largest start-to-goal geodesic distance (m); lower it for a curriculum."""
    num_scenes: int = 0
    """Draw sampled episodes from the first N scenes of the split (0: all; train 5000, val/test/test_unseen 100)."""
    scene_repeat: int = 8
    """Sampled episodes per scene before switching scene (a new scene costs ~70 ms to build)."""
    agent_radius: float = 0.2
    """Collision radius of the agent (m)."""
    camera_height: float = 1.25
    """Camera height above the floor (m), as Habitat's RGB sensor."""
    goal_min_landmark: float = 0.01
    """v1: a sampled goal view must show a painting or object covering at least this share of the image."""
    msaa: int = 0
    """Samples per pixel of the colour target: 1 (none), 2 or 4; 0 takes the version's own, 4 for v0 (as
    always) and 1 for v1 (4x MSAA cost v1 a third of its speed; docs/envs.md, Throughput)."""
    goal_view_min_depth: float = 1.5
    """A goal heading is kept only if the median free distance across its view is at least this (m): no wall-facing goals."""
    geodesic_cell_size: float = 0.1
    """Cell size (m) of the occupancy grid for geodesic distances."""
    geodesic_open_necks: bool = True
    """Bridge the passages the grid closes though the agent fits (issue 15, section 4; docs/envs.md); false
    gives the grid the shipped v0 episodes were sampled on."""
    habitat: HabitatConfig = field(default_factory=HabitatConfig)
    """env.backend=habitat only: datasets, agent body, sliding, goal heading (rfsg.envs.habitat.config)."""

    @property
    def stop_label_radius(self) -> float:
        """The ``stop_success`` bit's distance (m): ``stop_label_distance``, or the success distance."""
        return self.stop_label_distance or self.success_distance

    def validate(self) -> None:
        from rfsg.envs.scenes import SPLITS

        if self.backend == "miniworld" and self.split not in SPLITS:
            raise ConfigError(f"unknown split 'env.split={self.split}'. Valid splits: {', '.join(SPLITS)}")
        if self.version not in ("v0", "v1"):
            raise ConfigError(f"unknown benchmark 'env.version={self.version}'. Valid versions: v0, v1")
        if self.msaa not in (0, 1, 2, 4):
            raise ConfigError(f"env.msaa must be 0 (the version's default), 1, 2 or 4 (llvmpipe's limit), got {self.msaa}")
        if self.resolution < 16:
            raise ConfigError(f"env.resolution must be >= 16, got {self.resolution}")
        if not 2 <= self.min_rooms <= self.max_rooms <= 8:
            raise ConfigError(f"need 2 <= env.min_rooms <= env.max_rooms <= 8, got {self.min_rooms}, {self.max_rooms}")
        if not 0 < self.min_goal_distance <= self.max_goal_distance:
            raise ConfigError(
                f"need 0 < env.min_goal_distance <= env.max_goal_distance, got {self.min_goal_distance}, {self.max_goal_distance}")
        if self.max_steps < 1 or self.scene_repeat < 1 or self.max_detections < 1:
            raise ConfigError("env.max_steps, env.scene_repeat and env.max_detections must be >= 1")
        if self.expert not in ("shortest", "search"):
            raise ConfigError(f"unknown expert 'env.expert={self.expert}'. Valid experts: shortest, search")
        if self.expert_stop_heading != 0 and self.expert_stop_heading < self.turn_angle / 2:
            raise ConfigError(f"env.expert_stop_heading={self.expert_stop_heading} is below half the turn angle "
                              f"({self.turn_angle / 2}): the expert could turn forever. Use 0 (STOP at any "
                              f"heading) or at least {self.turn_angle / 2}")
        if not 0.0 < self.search_view_yaw <= 180.0:
            raise ConfigError(f"env.search_view_yaw must lie in (0, 180] degrees, got {self.search_view_yaw}")
        if self.search_seen_within < 0:
            raise ConfigError(f"env.search_seen_within must be >= 0 metres (0: off), got {self.search_seen_within}")
        if self.stop_label_distance < 0:
            raise ConfigError(f"env.stop_label_distance must be >= 0 (0: the success distance), got {self.stop_label_distance}")
        if not 0.0 < self.stop_label_angle <= 180.0:
            raise ConfigError(f"env.stop_label_angle must lie in (0, 180] degrees, got {self.stop_label_angle}")
        if not 0.0 <= self.near_start_fraction <= 1.0:
            raise ConfigError(f"env.near_start_fraction must lie in [0, 1], got {self.near_start_fraction}")
        if not 0.0 <= self.det_miss_rate <= 1.0:
            raise ConfigError(f"env.det_miss_rate must be in [0, 1], got {self.det_miss_rate}")
