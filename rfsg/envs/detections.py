"""Ground-truth object detections from the renderer, and a detector-like noise model.

Boxes come from an instance-id pass: the scene is drawn again into a small single-sample buffer
(``detection_resolution``, 32 px by default) with lighting and textures off, walls in black and each
object in its own id colour, so depth testing does the occlusion. Linear fog that starts and ends at
the eye forces every fragment to the fog colour, which is how textured meshes come out flat. The pass
is skipped when no object is inside the view frustum, and only objects inside it are drawn, each from its own display list.

The id buffer gives each object's visible pixels at low resolution. The box is that pixel extent
(one id pixel wider on each side, so it covers the antialiased edges of the RGB frame), intersected
with the projection of the object's rotated 3D bounding box, which is exact but ignores occlusion.

Rows are ``(x1, y1, x2, y2, confidence, class_id)`` with coordinates normalised to [0, 1], ordered
by confidence and then by visible area; class ids index ``rfsg.envs.scenes.CLASSES``.
"""

from __future__ import annotations

import math

import numpy as np

from rfsg.envs.scenes import CLASSES

_ID_STEP = 8  # id k is drawn with red = 8 (k + 1) / 255, robust to any rounding in the blit


class IdPass:
    """Renders the instance-id buffer of a MiniWorld env and turns it into boxes."""

    def __init__(self, env, resolution: int):
        from miniworld.opengl import FrameBuffer
        from pyglet import gl

        self.env = env
        self.res = resolution
        self.fb = FrameBuffer(resolution, resolution, 1)
        self.lists: list[int] = []

    def compile(self, objects) -> None:
        """Compile the walls (black) and each object (in its id colour) into display lists; once per scene.

        Drawing meshes through pyglet's vertex lists costs ~0.5 ms per object per frame in Python;
        a display list is one call, so a frame draws the walls plus the objects in the frustum cheaply."""
        from pyglet import gl

        if self.lists:
            gl.glDeleteLists(self.lists[0], len(self.lists))
        base = gl.glGenLists(len(objects) + 1)
        self.lists = list(range(base, base + len(objects) + 1))
        gl.glNewList(self.lists[0], gl.GL_COMPILE)
        gl.glFogfv(gl.GL_FOG_COLOR, (gl.GLfloat * 4)(0, 0, 0, 1))
        for room in self.env.rooms:
            room._render()
        gl.glEndList()
        for k, (ent, _) in enumerate(objects):
            gl.glNewList(self.lists[k + 1], gl.GL_COMPILE)
            gl.glFogfv(gl.GL_FOG_COLOR, (gl.GLfloat * 4)(_ID_STEP * (k + 1) / 255.0, 0, 0, 1))
            ent.render()
            # Again as a wireframe: thin parts (chair legs) that fall between the id buffer's
            # pixel centres still leave a line of pixels, so the box keeps its full extent.
            gl.glPolygonMode(gl.GL_FRONT_AND_BACK, gl.GL_LINE)
            ent.render()
            gl.glPolygonMode(gl.GL_FRONT_AND_BACK, gl.GL_FILL)
            gl.glEndList()

    def in_frustum(self, objects, tan_half: float) -> list[int]:
        """Indices of objects whose bounding sphere meets the camera frustum."""
        agent = self.env.agent
        cam, fwd, right = agent.cam_pos, agent.dir_vec, agent.right_vec
        out = []
        slack = math.sqrt(1 + tan_half * tan_half)
        for k, (ent, _) in enumerate(objects):
            centre = ent.pos + np.array([0.0, ent.height / 2, 0.0])
            rho = math.hypot(ent.radius, ent.height / 2)
            v = centre - cam
            zc = float(v @ fwd)
            if zc < -rho:
                continue
            if abs(float(v @ right)) <= zc * tan_half + rho * slack and abs(float(v[1])) <= zc * tan_half + rho * slack:
                out.append(k)
        return out

    def render_ids(self, visible: list[int], fov_y: float) -> np.ndarray:
        from pyglet import gl

        env = self.env
        env.shadow_window.switch_to()
        self.fb.bind()
        gl.glDisable(gl.GL_MULTISAMPLE)  # llvmpipe still blends edge samples of a 1-sample target: ids must stay exact
        gl.glClearColor(0, 0, 0, 1.0)
        gl.glClearDepth(1.0)
        gl.glClear(gl.GL_COLOR_BUFFER_BIT | gl.GL_DEPTH_BUFFER_BIT)
        gl.glMatrixMode(gl.GL_PROJECTION)
        gl.glLoadIdentity()
        gl.gluPerspective(fov_y, 1.0, 0.04, 100.0)
        gl.glMatrixMode(gl.GL_MODELVIEW)
        gl.glLoadIdentity()
        cam, look = env.agent.cam_pos, env.agent.cam_pos + env.agent.cam_dir
        gl.gluLookAt(*cam, *look, 0, 1.0, 0.0)
        gl.glDisable(gl.GL_LIGHTING)
        gl.glDisable(gl.GL_TEXTURE_2D)
        gl.glEnable(gl.GL_FOG)
        gl.glFogi(gl.GL_FOG_MODE, gl.GL_LINEAR)
        gl.glFogf(gl.GL_FOG_START, 0.0)
        gl.glFogf(gl.GL_FOG_END, 1e-6)
        gl.glCallList(self.lists[0])
        for k in visible:
            gl.glCallList(self.lists[k + 1])
        gl.glDisable(gl.GL_FOG)
        img = self.fb.resolve()
        return (img[..., 0].astype(np.int32) + _ID_STEP // 2) // _ID_STEP - 1  # -1 = background

    def boxes(self, objects, fov_y: float, min_pixels: int) -> np.ndarray:
        """(N, 7) rows (x1, y1, x2, y2, 1.0, class_id, pixels) of the visible objects, largest first."""
        tan_half = math.tan(math.radians(fov_y) / 2)
        visible = self.in_frustum(objects, tan_half)
        if not visible:
            return np.zeros((0, 7), np.float32)
        ids = self.render_ids(visible, fov_y)
        rows = []
        n = self.res
        for k in visible:
            mask = ids == k
            count = int(mask.sum())
            if count < min_pixels:
                continue
            ys = np.flatnonzero(mask.any(axis=1))
            xs = np.flatnonzero(mask.any(axis=0))
            box = np.array([xs[0] - 1, ys[0] - 1, xs[-1] + 2, ys[-1] + 2], np.float64) / n
            amodal = self.projected_box(objects[k][0], tan_half)
            if amodal is not None:
                box = np.concatenate([np.maximum(box[:2], amodal[:2]), np.minimum(box[2:], amodal[2:])])
            box = np.clip(box, 0.0, 1.0)
            if box[2] <= box[0] or box[3] <= box[1]:
                continue
            rows.append((*box, 1.0, objects[k][1], count))
        rows.sort(key=lambda r: -r[6])
        return np.asarray(rows, np.float32).reshape(-1, 7)

    def projected_box(self, ent, tan_half: float) -> np.ndarray | None:
        """Image box of the 8 corners of the entity's rotated bounding box, or None if it crosses the near plane."""
        if hasattr(ent, "mesh"):
            lo, hi = ent.mesh.min_coords * ent.scale, ent.mesh.max_coords * ent.scale
        else:  # Box: size centred in x/z, from the floor up
            sx, sy, sz = ent.size
            lo, hi = np.array([-sx / 2, 0, -sz / 2]), np.array([sx / 2, sy, sz / 2])
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        c, s = math.cos(ent.dir), math.sin(ent.dir)  # glRotatef(dir) about +y
        world = np.stack([c * corners[:, 0] + s * corners[:, 2], corners[:, 1], -s * corners[:, 0] + c * corners[:, 2]], 1)
        world += ent.pos
        agent = self.env.agent
        v = world - agent.cam_pos
        zc = v @ agent.dir_vec
        if np.any(zc <= 0.04):
            return None
        u = (v @ agent.right_vec) / (zc * tan_half)
        w = v[:, 1] / (zc * tan_half)
        return np.array([(u.min() + 1) / 2, (1 - w.max()) / 2, (u.max() + 1) / 2, (1 - w.min()) / 2])


def apply_noise(boxes: np.ndarray, rng: np.random.Generator, *, jitter: float, miss_rate: float,
                false_positives: float, confidence_noise: float) -> np.ndarray:
    """Detector-like corruption of ground-truth rows (x1, y1, x2, y2, conf, class_id): misses, box jitter,
    confidence noise and Poisson false positives; returns rows sorted by confidence."""
    out = boxes[:, :6].astype(np.float64)
    if miss_rate > 0:
        out = out[rng.random(len(out)) >= miss_rate]
    if jitter > 0 and len(out):
        wh = np.concatenate([out[:, 2:4] - out[:, 0:2]] * 2, axis=1)
        out[:, :4] += rng.normal(0.0, jitter, size=(len(out), 4)) * wh
        out[:, :4] = np.clip(out[:, :4], 0.0, 1.0)
        out[:, 2:4] = np.maximum(out[:, 2:4], out[:, 0:2] + 1e-3)
        out[:, :4] = np.clip(out[:, :4], 0.0, 1.0)
    if confidence_noise > 0 and len(out):
        out[:, 4] = np.clip(1.0 - np.abs(rng.normal(0.0, confidence_noise, len(out))), 0.01, 1.0)
    n_fp = int(rng.poisson(false_positives)) if false_positives > 0 else 0
    if n_fp:
        size = rng.uniform(0.05, 0.4, size=(n_fp, 2))
        centre = rng.uniform(0.0, 1.0, size=(n_fp, 2))
        fp = np.concatenate([np.clip(centre - size / 2, 0, 1), np.clip(centre + size / 2, 0, 1),
                             rng.uniform(0.25, 1.0, size=(n_fp, 1)), rng.integers(len(CLASSES), size=(n_fp, 1))], axis=1)
        out = np.concatenate([out, fp])
    order = np.argsort(-out[:, 4], kind="stable")
    return out[order].astype(np.float32)


def pack(rows: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Fixed-size (K, 6) observation and (1,) count from a variable number of rows."""
    det = np.zeros((k, 6), np.float32)
    n = min(len(rows), k)
    det[:n] = rows[:n, :6]
    return det, np.array([n], np.int64)
