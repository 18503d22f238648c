"""View-frustum culling of the static entities: each is drawn only when its bounding sphere meets the view.

llvmpipe transforms every vertex of a display list, seen or not, and the furniture meshes of a v1
apartment are most of its vertices: drawing only the rooms takes a quarter of the time of drawing
everything (docs/envs.md, Speed). An entity outside the frustum covers no pixel, so culling it with a
conservative sphere leaves the image and the stencil ids unchanged (tested pixel for pixel).
"""

from __future__ import annotations

import math

import numpy as np


def bounding_sphere(ent) -> tuple[np.ndarray, float]:
    """World-space (centre, radius) enclosing everything ``ent.render()`` draws; an infinite radius for
    an entity whose extent is not known here, so that it is always drawn."""
    from rfsg.envs._gl import import_miniworld

    import_miniworld()  # headless, before miniworld.entity
    from miniworld.entity import Box, ImageFrame, MeshEnt

    pos = np.asarray(ent.pos, np.float64)
    if isinstance(ent, MeshEnt):
        # Rendered as translate(pos) . scale(s) . rotate_y(dir) of the mesh: bound the mesh over any yaw.
        lo, hi = ent.mesh.min_coords * ent.scale, ent.mesh.max_coords * ent.scale
        half_x, half_z = max(abs(lo[0]), abs(hi[0])), max(abs(lo[2]), abs(hi[2]))
        half_y = (hi[1] - lo[1]) / 2
        return pos + [0.0, (lo[1] + hi[1]) / 2, 0.0], math.sqrt(half_x ** 2 + half_z ** 2 + half_y ** 2)
    if isinstance(ent, Box):  # x, z in [-size/2, size/2] about pos, y in [0, size_y]
        return pos + [0.0, ent.size[1] / 2, 0.0], float(np.linalg.norm(ent.size)) / 2
    if isinstance(ent, ImageFrame):  # centred on pos, depth towards +x before its yaw
        return pos, math.sqrt((ent.width / 2) ** 2 + (ent.height / 2) ** 2 + ent.depth ** 2)
    return pos, math.inf


def frustum_planes(eye: np.ndarray, forward: np.ndarray, fov_y_deg: float, aspect: float,
                   near: float) -> tuple[np.ndarray, np.ndarray]:
    """Inward unit normals (5, 3) and offsets (5,) of the near and four side planes of
    ``gluPerspective(fov_y, aspect, near, far) . gluLookAt(eye, eye + forward, up=+y)``: a point p is
    inside when ``normals @ p >= offsets`` for every plane (the far plane, 100 m, is beyond any scene)."""
    # Scalar arithmetic: this runs every step, and np.cross on 3-vectors stood out in the step profile.
    fx, fy, fz = (float(v) for v in forward)
    n = math.sqrt(fx * fx + fy * fy + fz * fz)
    fx, fy, fz = fx / n, fy / n, fz / n
    rx, rz = -fz, fx  # forward x (0, 1, 0)
    n = math.sqrt(rx * rx + rz * rz)
    rx, rz = rx / n, rz / n
    ux, uy, uz = -rz * fy, rz * fx - rx * fz, rx * fy  # right x forward
    tan_y = math.tan(math.radians(fov_y_deg) / 2)
    tan_x = tan_y * aspect
    normals = np.array([[fx, fy, fz],
                        [fx * tan_x - rx, fy * tan_x, fz * tan_x - rz],
                        [fx * tan_x + rx, fy * tan_x, fz * tan_x + rz],
                        [fx * tan_y - ux, fy * tan_y - uy, fz * tan_y - uz],
                        [fx * tan_y + ux, fy * tan_y + uy, fz * tan_y + uz]])
    normals /= np.sqrt(np.einsum("ij,ij->i", normals, normals))[:, None]
    offsets = normals @ np.asarray(eye, np.float64)
    offsets[0] += near
    return normals, offsets


def spheres_in_view(centres: np.ndarray, radii: np.ndarray, planes: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Bool (N,): the spheres that are not wholly outside any plane (conservative: may keep a sphere
    that touches no pixel, never drops one that does)."""
    normals, offsets = planes
    return np.all(centres @ normals.T - offsets >= -radii[:, None], axis=1)
