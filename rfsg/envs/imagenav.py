"""``rfsg/ImageNav-v0`` and ``-v1``: Habitat-style image-goal navigation in procedural MiniWorld apartments.

``env.version`` picks the benchmark: v0's apartments, or v1's furnished ones with per-room looks and
paintings (``rfsg.envs.scenes_v1``), whose sampled goals must show a landmark (``goal_informative``).

Observations: ``rgb`` and ``imagegoal`` (uint8 H x W x 3), ``detections`` (float32 K x 6) and
``num_detections`` (int64 (1,)), and the goal view's ``imagegoal_detections`` /
``imagegoal_num_detections`` (same format, computed once per episode when the goal is rendered,
through the same noise model). Actions in Habitat numbering: 0 STOP, 1 MOVE_FORWARD, 2 TURN_LEFT,
3 TURN_RIGHT, 4 MOVE_BACKWARD (``num_actions=4`` drops the last). Each scene is compiled into display
lists 1.., shared by all envs of a process; an env recompiles them (5 ms) when another env has
overwritten them, so several envs in one process are correct but slow: use one per process.
"""

from __future__ import annotations

import contextlib
import ctypes
import dataclasses
import difflib
import io
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from rfsg.envs import task
from rfsg.envs._gl import Framebuffer, import_miniworld, renderer_error
from rfsg.envs.config import EnvConfig
from rfsg.envs.culling import bounding_sphere, frustum_planes, spheres_in_view
from rfsg.envs.detections import apply_noise, boxes_from_ids, pack
from rfsg.envs.episodes import Episode, episode_set_path, load_episodes, sample_episode, scene_indices, yaw_quaternion
from rfsg.envs.geodesic import FreeSpace
from rfsg.envs.supervision import goal_relative
from rfsg.envs.search import SearchMemory
from rfsg.envs.visibility import sees
from rfsg.envs.scenes import DOOR_HEIGHT, WALL_HEIGHT, Scene, classes_of, get_scene, scene_of

import_miniworld()
from miniworld.entity import Agent, Box, ImageFrame, MeshEnt  # noqa: E402
from miniworld.opengl import Texture  # noqa: E402
from pyglet import gl  # noqa: E402
from miniworld.miniworld import MiniWorldEnv  # noqa: E402
from miniworld.params import DEFAULT_PARAMS  # noqa: E402

_NEAR = 0.04
"""Near clipping plane (m), MiniWorld's."""
_FAR = 100.0
"""Far clipping plane (m), MiniWorld's."""


class _StaticBox(Box):
    """A Box compiled into the static display list (MiniWorld's Box is drawn every frame)."""

    @property
    def is_static(self):
        return True


class _TextureVariants:
    """Stands in for the rng that ``Room._gen_static_data`` passes to ``Texture.get`` (wall, floor,
    ceiling in that order), so each room gets the texture variant its scene names."""

    def __init__(self, *stems: str):
        self._picks = [int(s.rsplit("_", 1)[1]) - 1 for s in stems]

    def integers(self, low, high):
        return self._picks.pop(0)


def _base(stem: str) -> str:
    return stem.rsplit("_", 1)[0]


def _texture_file(name: str) -> str:
    """The PNG of a texture named without a variant suffix (v1's ``portraits/<stem>``)."""
    from miniworld.utils import get_file_path

    return get_file_path("textures", name, "png")


def make_config(config: EnvConfig | None = None, **overrides) -> EnvConfig:
    """``config`` (default EnvConfig()) with ``overrides`` applied; unknown keys list the valid ones."""
    from rfsg.config import ConfigError

    cfg = config if config is not None else EnvConfig()
    names = [f.name for f in dataclasses.fields(EnvConfig)]
    for key in overrides:
        if key not in names:
            close = difflib.get_close_matches(key, names, n=1)
            hint = f" Did you mean '{close[0]}'?" if close else ""
            raise ConfigError(f"unknown ImageNavEnv option '{key}'.{hint} Valid options: {', '.join(names)}")
    cfg = dataclasses.replace(cfg, **overrides)
    cfg.validate()
    return cfg


class ImageNavEnv(MiniWorldEnv):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, split: str | None = None, resolution: int | None = None, seed: int | None = None, *,
                 config: EnvConfig | None = None, episodes: list[Episode] | str | Path | None = None,
                 render_mode: str | None = None, **overrides):
        if split is not None:
            overrides["split"] = split
        if resolution is not None:
            overrides["resolution"] = resolution
        self.cfg = cfg = make_config(config, **overrides)
        if isinstance(episodes, (str, Path)):  # a file, or a shipped set name such as "test_hard"
            episodes = load_episodes(episode_set_path(episodes))
        self._episode_list = list(episodes) if episodes is not None else None
        if self._episode_list is not None and not self._episode_list:
            raise ValueError("ImageNavEnv got an empty episode list")
        self._init_seed = seed
        self._cursor = 0
        self._scene: Scene | None = None
        self._scene_left = 0
        self._scene_pool: list[int] | None = None
        self._in_init = True
        params = DEFAULT_PARAMS.no_random()
        params.set("forward_step", cfg.forward_step)
        params.set("turn_step", cfg.turn_angle)
        params.set("cam_fov_y", cfg.hfov)  # square images: vertical FOV = horizontal FOV
        params.set("cam_height", cfg.camera_height)
        # MiniWorld's own framebuffers go unused (see Framebuffer): keep them tiny, and quiet about
        # "Falling back to num_samples=4" (llvmpipe's MSAA limit).
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                super().__init__(max_episode_steps=cfg.max_steps, obs_width=8, obs_height=8, window_width=8,
                                 window_height=8, params=params, domain_rand=False, render_mode=render_mode)
            self.obs_fb = Framebuffer(cfg.resolution, cfg.resolution, samples=cfg.msaa or (1 if cfg.version == "v1" else 4))
        except Exception as e:  # the GL context is made here: name the packages if that is what failed
            err = renderer_error(e)
            if err is None:
                raise
            raise err from e
        self._in_init = False
        self.action_space = spaces.Discrete(cfg.num_actions)
        img = spaces.Box(0, 255, (cfg.resolution, cfg.resolution, 3), np.uint8)
        self.classes = classes_of(cfg.version)
        det = spaces.Box(0.0, np.tile(np.array([1, 1, 1, 1, 1, len(self.classes) - 1], np.float32), (cfg.max_detections, 1)),
                         (cfg.max_detections, 6), np.float32)
        count = spaces.Box(0, cfg.max_detections, (1,), np.int64)
        self.observation_space = spaces.Dict({
            "rgb": img,
            "imagegoal": img,
            "detections": det,
            "num_detections": count,
            "imagegoal_detections": det,
            "imagegoal_num_detections": count,
        })
        self._noise_rng = np.random.default_rng(0)
        self._walls = None  # (scene, its wall segments): _scene_walls
        self._search: SearchMemory | None = None  # env.expert=search

    # ------------------------------------------------------------------ scenes
    def _load_scene(self, scene: Scene) -> None:
        """Build the MiniWorld world of ``scene`` (what MiniWorldEnv.reset does, minus the random layout)."""
        self._scene = scene
        self.agent = Agent()
        self.agent.radius = self.cfg.agent_radius
        self.entities, self.rooms, self.wall_segs = [], [], []
        for r in scene.rooms:
            self.add_rect_room(r.min_x, r.max_x, r.min_z, r.max_z, wall_height=WALL_HEIGHT,
                               wall_tex=_base(r.wall_tex), floor_tex=_base(r.floor_tex), ceil_tex=_base(r.ceil_tex))
        for d in scene.doors:
            extent = {"min_z": d.lo, "max_z": d.hi} if d.axis == "x" else {"min_x": d.lo, "max_x": d.hi}
            self.connect_rooms(self.rooms[d.a], self.rooms[d.b], max_y=DOOR_HEIGHT, **extent)
        self._gen_static_data()
        self._objects = []
        for o in scene.objects:
            if o.kind == "box":
                ent = _StaticBox(o.color, size=o.height)
            else:
                mesh = f"{o.kind}_{o.color}" if o.kind in ("key", "ball") else o.kind
                ent = MeshEnt(mesh, height=o.height, static=True)
            self.place_entity(ent, pos=np.array([o.x, 0.0, o.z]), dir=o.dir)
            ent.randomize(self.params, None)
            self._objects.append((ent, o.class_id))
        for p in scene.paintings:  # static, so they join the display list; radius 0: they never collide
            Texture.tex_paths.setdefault(p.texture, [_texture_file(p.texture)])
            ent = ImageFrame(pos=np.array([p.x, p.y, p.z]), dir=p.dir, tex_name=p.texture, width=p.width)
            self.entities.append(ent)
            self._objects.append((ent, p.class_id))
        self._class_ids = np.array([c for _, c in self._objects], np.float64)
        # The entities are static: their collision discs are gathered once per scene for _collides.
        others = [e for e in self.entities if e is not self.agent]
        self._discs = (np.array([[e.pos[0], 0.0, e.pos[2]] for e in others]).reshape(-1, 3),
                       np.array([e.radius for e in others]))
        self.params.sample_many(None, self, ["sky_color", "light_pos", "light_color", "light_ambient"])
        min_x, max_x, min_z, max_z = scene.bounds
        self.light_pos = [(min_x + max_x) / 2, 2.5, (min_z + max_z) / 2]
        self.max_forward_step = self.params.get_max("forward_step")
        self.min_x, self.max_x, self.min_z, self.max_z = min_x, max_x, min_z, max_z
        self.agent.randomize(self.params, None)
        self._render_static()
        self._space = FreeSpace(scene, self.cfg.agent_radius, self.cfg.geodesic_cell_size, self.cfg.geodesic_open_necks)

    def _gen_static_data(self):
        specs = self._scene.rooms
        for room, spec in zip(self.rooms, list(specs) + [None] * (len(self.rooms) - len(specs))):
            variants = _TextureVariants(spec.wall_tex, spec.floor_tex, spec.ceil_tex) if spec else None
            room._gen_static_data(self.params, variants)
        self.wall_segs = np.concatenate([r.wall_segs for r in self.rooms])
        self.room_probs = np.array([r.area for r in self.rooms], dtype=float)
        self.room_probs /= self.room_probs.sum()

    def _next_episode(self, options: dict) -> tuple[Episode, object]:
        cfg = self.cfg
        if options.get("episode") is not None:
            return options["episode"], None
        if self._episode_list is not None:
            ep = self._episode_list[self._cursor % len(self._episode_list)]
            self._cursor += 1
            return ep, None
        if self._scene_pool is None:
            self._scene_pool = scene_indices(cfg.split, cfg.num_scenes, cfg.min_rooms, cfg.max_rooms)
        for _ in range(100):
            if self._scene_left <= 0 or self._scene is None:
                index = self._scene_pool[int(self.np_random.integers(len(self._scene_pool)))]
                self._load_scene(scene_of(cfg.version, cfg.split, index))
                self._scene_left = cfg.scene_repeat
            self._scene_left -= 1
            got = sample_episode(self._scene, self._space, self.np_random, f"{self._scene.scene_id}_{self._cursor}",
                                 min_distance=cfg.min_goal_distance, max_distance=cfg.max_goal_distance,
                                 hfov=cfg.hfov, min_view_depth=cfg.goal_view_min_depth,
                                 goal_ok=self.goal_informative if cfg.version == "v1" else None)
            if got is not None:
                self._cursor += 1
                if cfg.near_start_fraction > 0 and self.np_random.random() < cfg.near_start_fraction:
                    return self._near_start(*got)
                return got
            self._scene_left = 0
        raise RuntimeError(f"could not sample an episode with geodesic distance {cfg.min_goal_distance}-"
                           f"{cfg.max_goal_distance} m in 100 scenes of split {cfg.split}")

    def _near_start(self, ep: Episode, field_) -> tuple[Episode, object]:
        """``ep`` restarted inside the success distance at a random heading (``env.near_start_fraction``)."""
        cells = field_.cells_within(0.0, self.cfg.success_distance * 0.999)
        sx, sz = cells[int(self.np_random.integers(len(cells)))]
        info = dict(ep.info, geodesic_distance=round(field_.lookup(sx, sz), 4), near_start=True)
        return dataclasses.replace(ep, start_position=[round(float(sx), 4), 0.0, round(float(sz), 4)],
                                   start_rotation=yaw_quaternion(float(self.np_random.uniform(-math.pi, math.pi))),
                                   info=info), field_

    # --------------------------------------------------------------- gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if self._in_init:  # MiniWorldEnv.__init__ calls reset(); the first real reset comes from the user
            return None, {}
        # The constructor seed stands in for the first reset's seed, and only for the first one.
        seed = self._init_seed if seed is None else seed
        self._init_seed = None
        gym.Env.reset(self, seed=seed)
        if seed is not None:
            self._cursor, self._scene_left = 0, 0
            self._noise_rng = np.random.default_rng(self.np_random.integers(2**63))
        ep, field_ = self._next_episode(options or {})
        if ep.scene_id.startswith("v1/") != (self.cfg.version == "v1"):
            raise ValueError(f"episode {ep.episode_id} is in scene {ep.scene_id!r}, not a {self.cfg.version} scene: "
                             f"play it with env.version={'v1' if ep.scene_id.startswith('v1/') else 'v0'}")
        if self._scene is None or self._scene.scene_id != ep.scene_id:
            self._load_scene(get_scene(ep.scene_id))
        self.episode = ep
        self._field = field_ if field_ is not None else self._space.distance_field(*ep.goal_xz)
        self._goal_dir = ep.goal_dir
        self.agent.pos = np.array([ep.goal_xz[0], 0.0, ep.goal_xz[1]])
        self.agent.dir = self._goal_dir
        self._goal_image = self.render_obs()
        self._goal_detections = self._detections()  # the id pass of the goal view just rendered
        self.agent.pos = np.array([ep.start_xz[0], 0.0, ep.start_xz[1]])
        self.agent.dir = ep.start_dir
        self.step_count = 0
        self._path_length = 0.0
        self._collisions = 0
        self._visits: dict[tuple[int, int], int] = {}  # grid cell -> steps ended there (the oracle avoids loops)
        self._distance = self._field.lookup(*ep.start_xz)
        self._shortest = float(ep.info.get("geodesic_distance", self._distance))
        self._dtv = self._distance_to_view()
        self._search = SearchMemory(self._space, self._scene_walls(), self.cfg.hfov,
                                    self.cfg.turn_angle) if self.cfg.expert == "search" else None
        self._remember()
        return self._observe(), self._supervise({"distance_to_goal": self._distance})

    def step(self, action):
        cfg = self.cfg
        action = int(action)
        if not 0 <= action < cfg.num_actions:
            raise ValueError(f"action {action} is outside Discrete({cfg.num_actions}): {task.ACTION_NAMES[:cfg.num_actions]}")
        self.step_count += 1
        before = self.agent.pos.copy()
        if action in (task.MOVE_FORWARD, task.MOVE_BACKWARD):
            sign = 1.0 if action == task.MOVE_FORWARD else -1.0
            if not self.move_agent(sign * cfg.forward_step, 0.0):
                self._collisions += 1  # MiniWorld leaves a blocked agent exactly in place (no sliding)
        elif action == task.TURN_LEFT:
            self.turn_agent(cfg.turn_angle)
        elif action == task.TURN_RIGHT:
            self.turn_agent(-cfg.turn_angle)
        self._path_length += float(np.linalg.norm(self.agent.pos - before))
        x, z = float(self.agent.pos[0]), float(self.agent.pos[2])
        cell = self._space.cell_of(x, z)
        self._visits[cell] = self._visits.get(cell, 0) + 1
        distance = self._field.lookup(x, z)
        if not math.isfinite(distance):
            distance = self._distance
        stop = action == task.STOP
        success = task.is_success(stop, distance, cfg.success_distance)
        if cfg.reward == "habitat":
            reward = task.habitat_reward(self._distance, distance, success, cfg.slack_reward, cfg.success_reward)
        else:
            self._distance = distance
            dtv = self._distance_to_view()
            radius = 0.0 if cfg.official_view_match_bug else cfg.success_distance
            match = task.view_match(success, distance, self._angle(), radius, cfg.view_match_weight,
                                    math.radians(cfg.view_match_angle))
            reward = task.distance_to_view_reward(self._dtv, dtv, match, cfg.slack_reward, cfg.success_reward)
            self._dtv = dtv
        self._distance = distance
        self._remember()
        terminated = stop
        truncated = not stop and self.step_count >= cfg.max_steps
        info = {"distance_to_goal": distance}
        if terminated or truncated:
            info.update(self.episode_metrics(success))
        return self._observe(), float(reward), terminated, truncated, self._supervise(info)

    def _supervise(self, info: dict) -> dict:
        """``info`` plus the privileged signals of rfsg.envs.supervision, with ``env.supervision``."""
        if self.cfg.supervision:
            info["expert_action"] = self.oracle_action(self.cfg.expert_stop_distance or None)
            info["goal_relative"] = goal_relative((self.agent.pos[0], self.agent.pos[2]), self.agent.dir,
                                                  self.episode.goal_xz, self._goal_dir, self._distance,
                                                  self.cfg.stop_label_radius, math.radians(self.cfg.stop_label_angle))
        return info

    def episode_metrics(self, success: bool) -> dict:
        ep = self.episode
        return {
            "success": float(success),
            "spl": task.spl(success, self._shortest, self._path_length),
            "soft_spl": task.soft_spl(self._distance, self._shortest, self._path_length),
            "path_length": self._path_length,
            "collisions": self._collisions,
            "steps": self.step_count,
            "episode_id": ep.episode_id,
            "scene_id": ep.scene_id,
            "difficulty": ep.info.get("difficulty", "none"),
            "geodesic_distance": self._shortest,
        }

    def render(self):
        return self.render_obs()

    _list_owner = None  # the env whose scene is in display lists 1.. (shared by all contexts of a process)
    _list_count = 0  # how many display lists (from 1) that scene holds

    def _render_static(self):
        """The scene's display lists: 2 holds the lights and rooms, 3 + k the k-th static entity with
        its object id (index + 1 in ``self._objects``) written to the stencil buffer, and 1 calls them
        all (MiniWorld's static list, which its own top view draws). Each entity gets a bounding
        sphere for view-frustum culling (``rfsg.envs.culling``)."""
        stencil_id = {id(ent): k + 1 for k, (ent, _) in enumerate(self._objects)}
        if ImageNavEnv._list_count:
            gl.glDeleteLists(1, ImageNavEnv._list_count)
        gl.glNewList(2, gl.GL_COMPILE)
        gl.glLightfv(gl.GL_LIGHT0, gl.GL_POSITION, (gl.GLfloat * 4)(*self.light_pos, 1))
        gl.glLightfv(gl.GL_LIGHT0, gl.GL_AMBIENT, (gl.GLfloat * 4)(*self.light_ambient))
        gl.glLightfv(gl.GL_LIGHT0, gl.GL_DIFFUSE, (gl.GLfloat * 4)(*self.light_color))
        gl.glEnable(gl.GL_LIGHTING)
        gl.glEnable(gl.GL_LIGHT0)
        gl.glShadeModel(gl.GL_SMOOTH)
        gl.glEnable(gl.GL_COLOR_MATERIAL)
        gl.glColorMaterial(gl.GL_FRONT_AND_BACK, gl.GL_AMBIENT_AND_DIFFUSE)
        gl.glEnable(gl.GL_TEXTURE_2D)
        gl.glStencilFunc(gl.GL_ALWAYS, 0, 0xFF)
        for room in self.rooms:
            room._render()
        gl.glEndList()
        spheres = []
        for k, ent in enumerate(self.entities):
            gl.glNewList(3 + k, gl.GL_COMPILE)
            gl.glStencilFunc(gl.GL_ALWAYS, stencil_id.get(id(ent), 0), 0xFF)
            ent.render()
            gl.glStencilFunc(gl.GL_ALWAYS, 0, 0xFF)
            gl.glEndList()
            spheres.append(bounding_sphere(ent))
        n = len(self.entities)
        self._entity_lists = np.arange(3, 3 + n, dtype=np.uint32)
        self._sphere_centres = np.array([c for c, _ in spheres]).reshape(n, 3)
        self._sphere_radii = np.array([r for _, r in spheres], np.float64)
        gl.glNewList(1, gl.GL_COMPILE)
        gl.glCallList(2)
        self._call_lists(self._entity_lists)
        gl.glEndList()
        ImageNavEnv._list_owner, ImageNavEnv._list_count = self, 2 + n

    @staticmethod
    def _call_lists(ids: np.ndarray) -> None:
        if len(ids):
            ids = np.ascontiguousarray(ids, np.uint32)
            gl.glCallLists(len(ids), gl.GL_UNSIGNED_INT, ids.ctypes.data_as(ctypes.c_void_p))

    def render_obs(self, frame_buffer=None, cull: bool = True):
        """Render the agent's view (MiniWorld's render_obs, plus object ids in the stencil buffer).
        ``cull=False`` draws every entity, the reference the culled image is tested against."""
        fb = frame_buffer if frame_buffer is not None else self.obs_fb
        if ImageNavEnv._list_owner is not self:  # another env in this process compiled its scene over ours
            self._render_static()
        self.shadow_window.switch_to()
        fb.bind()
        gl.glClearColor(*self.sky_color, 1.0)
        gl.glClearDepth(1.0)
        gl.glClearStencil(0)
        gl.glEnable(gl.GL_STENCIL_TEST)
        gl.glStencilOp(gl.GL_KEEP, gl.GL_KEEP, gl.GL_REPLACE)
        gl.glStencilMask(0xFF)
        gl.glClear(gl.GL_COLOR_BUFFER_BIT | gl.GL_DEPTH_BUFFER_BIT | gl.GL_STENCIL_BUFFER_BIT)
        gl.glMatrixMode(gl.GL_PROJECTION)
        gl.glLoadIdentity()
        gl.gluPerspective(self.agent.cam_fov_y, fb.width / float(fb.height), _NEAR, _FAR)
        gl.glMatrixMode(gl.GL_MODELVIEW)
        gl.glLoadIdentity()
        eye, forward = self.agent.cam_pos, self.agent.cam_dir
        gl.gluLookAt(*eye, *(eye + forward), 0, 1.0, 0.0)
        gl.glCallList(2)
        drawn = self._entity_lists
        if cull and len(drawn):
            planes = frustum_planes(eye, forward, self.agent.cam_fov_y, fb.width / float(fb.height), _NEAR)
            drawn = drawn[spheres_in_view(self._sphere_centres, self._sphere_radii, planes)]
        self._call_lists(drawn)
        return fb.resolve()

    def view_depth(self) -> np.ndarray:
        """Depth (m along the view axis) of each pixel of the last ``render_obs``, (H, W) float32."""
        return self.obs_fb.read_depth(_NEAR, _FAR)

    def view_instance_pixels(self, x: float, z: float, direction: float) -> np.ndarray:
        """Visible pixels of each object and painting (``self._objects`` order) from pose (x, z, direction);
        the agent's pose is restored."""
        pos, heading = self.agent.pos, self.agent.dir
        self.agent.pos, self.agent.dir = np.array([x, 0.0, z]), direction
        self.render_obs()
        self.agent.pos, self.agent.dir = pos, heading
        return np.bincount(self.obs_fb.read_ids().ravel(), minlength=len(self._objects) + 1)[1:len(self._objects) + 1]

    def goal_informative(self, x: float, z: float, direction: float) -> bool:
        """v1's goal rule: some painting or object covers at least ``goal_min_landmark`` of the view."""
        px = self.view_instance_pixels(x, z, direction)
        return bool(len(px)) and px.max() >= self.cfg.goal_min_landmark * self.cfg.resolution ** 2

    def goal_checker(self, scene: Scene):
        """``goal_informative`` on ``scene`` (loaded now), for ``generate_episodes(goal_ok_for=...)``."""
        if self._scene is not scene:
            self._load_scene(scene)
        return self.goal_informative

    def ground_truth_boxes(self, render: bool = True) -> np.ndarray:
        """Ground-truth rows (x1, y1, x2, y2, 1.0, class_id, pixels) of the current view, largest first,
        before the noise model; ``render=False`` reuses the last rendered frame."""
        if render:
            self.render_obs()
        return self._boxes()

    # --------------------------------------------------------------- helpers
    def _boxes(self) -> np.ndarray:
        if not self._objects:
            return np.zeros((0, 7), np.float32)
        return boxes_from_ids(self.obs_fb.read_ids(), self._class_ids, self.cfg.det_min_pixels)

    def _angle(self) -> float:
        return task.heading_error(self.agent.dir, self._goal_dir)

    def _distance_to_view(self) -> float:
        return task.distance_to_view(self._distance, self._angle(), self.cfg.success_distance)

    def _detections(self) -> tuple[np.ndarray, np.ndarray]:
        """The packed (K, 6) detections and (1,) count of the frame last rendered, through the noise model."""
        cfg = self.cfg
        rows = self._boxes() if cfg.detections else np.zeros((0, 7), np.float32)
        if cfg.det_box_jitter or cfg.det_miss_rate or cfg.det_false_positives or cfg.det_confidence_noise:
            rows = apply_noise(rows, self._noise_rng, num_classes=len(self.classes), jitter=cfg.det_box_jitter, miss_rate=cfg.det_miss_rate,
                               false_positives=cfg.det_false_positives, confidence_noise=cfg.det_confidence_noise)
        return pack(rows, cfg.max_detections)

    def _observe(self) -> dict:
        rgb = self.render_obs()
        det, n = self._detections()
        goal_det, goal_n = self._goal_detections
        return {"rgb": rgb, "imagegoal": self._goal_image.copy(), "detections": det, "num_detections": n,
                "imagegoal_detections": goal_det.copy(), "imagegoal_num_detections": goal_n.copy()}

    @property
    def scene(self) -> Scene:
        return self._scene

    @property
    def distance_field(self):
        return self._field

    def geodesic_distance(self) -> float:
        """Current geodesic distance to the goal (m)."""
        return self._distance

    def goal_in_view(self) -> bool:
        """The goal position is inside the field of view with a clear line of sight past the walls
        (rfsg.envs.visibility; objects do not occlude)."""
        return bool(sees(self._scene_walls(), (self.agent.pos[0], self.agent.pos[2]), self.agent.dir,
                         np.array([self.episode.goal_xz]), self.cfg.hfov)[0])

    def _scene_walls(self) -> np.ndarray:
        """The current scene's wall segments (Scene.wall_segments), computed once per scene."""
        if self._walls is None or self._walls[0] is not self._scene:
            self._walls = (self._scene, self._scene.wall_segments())
        return self._walls[1]

    def place_agent(self, x: float, z: float, direction: float) -> dict:
        """Move the agent to a pose of the current episode (a probe, not a step: no step is counted
        and no path walked) and return the observation there."""
        self.agent.pos = np.array([x, 0.0, z])
        self.agent.dir = direction
        distance = self._field.lookup(x, z)
        self._distance = distance if math.isfinite(distance) else self._distance
        self._remember()
        return self._observe()

    def _remember(self) -> None:
        """The searching expert's memory takes in the current view (env.expert=search)."""
        if self._search is not None:
            cfg = self.cfg
            view = self._angle() <= math.radians(cfg.search_view_yaw) + 1e-9
            near = self._distance < cfg.search_seen_within
            self._search.observe(float(self.agent.pos[0]), float(self.agent.pos[2]), float(self.agent.dir),
                                 view and (near or self.goal_in_view()))

    def intersect(self, ent, pos, radius):
        """MiniWorld's collision test; for the agent, ``_collides`` (tested equal to MiniWorld's loop over
        every entity, which a furnished v1 apartment makes a per-step cost)."""
        if ent is self.agent and radius == self.agent.radius and not self._in_init:
            return bool(self._collides(np.asarray(pos, np.float64)[None])[0])
        return super().intersect(ent, pos, radius)

    def _collides(self, points: np.ndarray) -> np.ndarray:
        """MiniWorld's ``intersect(agent, p, agent.radius)`` for each of the (K, 3) points at once, as a
        bool (K,): a wall segment closer than the radius, or an entity closer than the sum of radii."""
        r = self.agent.radius
        p = points * np.array([1.0, 0.0, 1.0])
        a = self.wall_segs[:, 0, :]
        ab = self.wall_segs[:, 1, :] - a
        ap = p[:, None, :] - a[None]
        t = np.clip(np.sum(ap * ab, axis=-1) / np.sum(ab * ab, axis=-1), 0, 1)
        closest = a[None] + t[..., None] * ab[None]
        hit = np.any(np.linalg.norm(closest - p[:, None, :], axis=-1) < r, axis=1)
        centres, radii = self._discs
        if len(radii):
            hit |= np.any(np.linalg.norm(centres[None] - p[:, None, :], axis=-1) < r + radii[None], axis=1)
        return hit

    def oracle_action(self, stop_distance: float | None = None) -> int:
        """Next action of a shortest-path follower on the distance field.

        Of the 12 headings reachable by turning, it picks the one whose forward step lowers the
        geodesic distance most without a collision, turns towards it the short way, and stops once
        within ``stop_distance`` (default half the success distance) or when no step gets closer
        inside the success radius. Cells it has already stood on cost 0.5 m per visit, which breaks
        the loops a one-step greedy falls into at gaps narrower than its 30-degree headings can thread.
        With ``env.expert_stop_heading`` it turns to the goal view's heading before it STOPs; with
        ``env.expert=search`` it explores until the goal position has been in view (rfsg.envs.search)."""
        cfg = self.cfg
        if self._search is not None and not self._search.goal_seen:
            explored = self._explore_action()
            if explored is not None:
                return explored
        stop_distance = cfg.success_distance / 2 if stop_distance is None else stop_distance
        here = self._distance
        if here < stop_distance:
            return self._align_or_stop()
        best_k, best_d = self._descend(self._field)
        if best_d >= here and here < cfg.success_distance:
            return self._align_or_stop()
        return self._towards(best_k)

    def _descend(self, field) -> tuple[int, float]:
        """Of the headings reachable by turning, the turn count ``k`` (left positive) whose forward step
        is free and lowest on ``field`` (plus 0.5 m per earlier visit of its cell), and that value."""
        cfg = self.cfg
        n = int(round(360 / cfg.turn_angle))
        ks = sorted(range(-(n // 2) + 1, n // 2 + 1), key=abs)  # 0, 1, -1, 2, ... prefers fewer turns on ties
        headings = self.agent.dir + math.radians(cfg.turn_angle) * np.array(ks, np.float64)
        steps = np.stack([np.cos(headings), np.zeros_like(headings), -np.sin(headings)], axis=1)
        points = self.agent.pos[None, :] + cfg.forward_step * steps
        blocked = self._collides(points)
        best_k, best_d = 0, math.inf
        for k, nxt, hit in zip(ks, points, blocked):
            if hit:
                continue
            d = field.lookup(float(nxt[0]), float(nxt[2]))
            d += 0.5 * self._visits.get(self._space.cell_of(float(nxt[0]), float(nxt[2])), 0)
            if d < best_d - 1e-6:
                best_k, best_d = k, d
        return best_k, best_d

    @staticmethod
    def _towards(k: int) -> int:
        if k == 0:
            return task.MOVE_FORWARD
        return task.TURN_LEFT if k > 0 else task.TURN_RIGHT

    def _explore_action(self) -> int | None:
        """The searching expert before the goal has been seen: scan a new room by turning, else walk to
        the nearest frontier; None when no frontier is left (then the shortest path takes over)."""
        x, z = float(self.agent.pos[0]), float(self.agent.pos[2])
        if self._search.needs_scan(x, z):
            return task.TURN_LEFT
        field = self._search.target_field_for(x, z)
        if field is None:
            return None
        best_k, best_d = self._descend(field)
        return task.TURN_LEFT if not math.isfinite(best_d) else self._towards(best_k)

    def _align_or_stop(self) -> int:
        """STOP, or with ``env.expert_stop_heading`` the short turn towards the goal view's heading
        while the heading error exceeds it."""
        tolerance = math.radians(self.cfg.expert_stop_heading)
        if tolerance <= 0 or self._angle() <= tolerance + 1e-6:
            return task.STOP
        delta = (self._goal_dir - self.agent.dir + math.pi) % (2 * math.pi) - math.pi
        return task.TURN_LEFT if delta > 0 else task.TURN_RIGHT
