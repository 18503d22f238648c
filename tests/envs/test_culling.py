"""View-frustum culling: the spheres bound what each entity draws, the frustum test is conservative, and
culled renders equal full renders pixel for pixel (colour and stencil ids) on v0 and v1."""

import math

import numpy as np
import pytest

from rfsg.envs.culling import bounding_sphere, frustum_planes, spheres_in_view


def _project(points, eye, forward, fov_y, aspect, near):
    """Brute force: gluLookAt + gluPerspective by hand; True where a point lands inside the image."""
    f = forward / np.linalg.norm(forward)
    right = np.cross(f, [0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, f)
    rel = points - eye
    depth, x, y = rel @ f, rel @ right, rel @ up
    t = math.tan(math.radians(fov_y) / 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        inside = (depth >= near) & (np.abs(x) <= depth * t * aspect) & (np.abs(y) <= depth * t)
    return inside


def test_frustum_test_keeps_every_sphere_with_a_point_in_view_and_drops_distant_ones():
    rng = np.random.default_rng(0)
    eye, fov, near = np.array([1.0, 1.5, 2.0]), 90.0, 0.04
    kept_any = dropped_any = False
    for heading in np.linspace(0, 2 * math.pi, 7):
        forward = np.array([math.cos(heading), 0.0, -math.sin(heading)])
        planes = frustum_planes(eye, forward, fov, 1.0, near)
        centres = eye + rng.uniform(-6, 6, size=(400, 3))
        radii = rng.uniform(0.05, 1.0, size=400)
        kept = spheres_in_view(centres, radii, planes)
        # Points on and inside each sphere: any of them in view means the sphere must be kept.
        dirs = rng.normal(size=(400, 64, 3))
        dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
        pts = centres[:, None] + dirs * (radii[:, None, None] * rng.uniform(0, 1, size=(400, 64, 1)) ** 0.3)
        seen = _project(pts.reshape(-1, 3), eye, forward, fov, 1.0, near).reshape(400, 64).any(1)
        seen |= _project(centres, eye, forward, fov, 1.0, near)
        assert not (seen & ~kept).any(), "a sphere with a visible point was culled"
        far_out = ~kept & ~seen
        kept_any |= kept.any()
        dropped_any |= far_out.any()
        # A sphere entirely behind the camera is always dropped.
        behind = eye - forward * 3.0
        assert not spheres_in_view(behind[None], np.array([1.0]), planes)[0]
    assert kept_any and dropped_any


def test_bounding_spheres_enclose_every_vertex_of_the_v1_furniture():
    from rfsg.envs.imagenav import ImageNavEnv  # imports MiniWorld headless first

    from miniworld.entity import MeshEnt

    env = ImageNavEnv(split="test", resolution=32, seed=0, version="v1")
    try:
        env.reset()
        meshes = [e for e in env.entities if isinstance(e, MeshEnt)]
        assert len(meshes) >= 5
        for ent in meshes:
            centre, radius = bounding_sphere(ent)
            c, s = math.cos(ent.dir), math.sin(ent.dir)
            rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])  # glRotatef(dir, 0, 1, 0) on column vectors
            for vlist in ent.mesh.vlists:
                v = np.asarray(vlist.vertices, np.float64).reshape(-1, 3)
                world = (v @ rot.T) * ent.scale + ent.pos
                assert np.linalg.norm(world - centre, axis=1).max() <= radius + 1e-9, ent.mesh
    finally:
        env.close()


@pytest.mark.parametrize("version", ["v0", "v1"])
def test_culled_renders_equal_full_renders(version):
    from rfsg.envs.imagenav import ImageNavEnv

    env = ImageNavEnv(split="test", resolution=64, seed=3, version=version)
    culled_total = 0
    try:
        env.reset()
        rng = np.random.default_rng(1)
        for step in range(60):
            a = env.render_obs(cull=True)
            ids_a = env.obs_fb.read_ids()
            b = env.render_obs(cull=False)
            ids_b = env.obs_fb.read_ids()
            np.testing.assert_array_equal(a, b)
            np.testing.assert_array_equal(ids_a, ids_b)
            planes = frustum_planes(env.agent.cam_pos, env.agent.cam_dir, env.agent.cam_fov_y, 1.0, 0.04)
            culled_total += int((~spheres_in_view(env._sphere_centres, env._sphere_radii, planes)).sum())
            _, _, term, trunc, _ = env.step(int(rng.choice([1, 1, 2, 3])))
            if term or trunc or step % 20 == 19:
                env.reset()
    finally:
        env.close()
    assert culled_total > 60, "the walk should leave entities out of view"


def test_an_entity_of_unknown_extent_is_never_culled():
    class Other:
        pos = np.array([-50.0, 0.0, 0.0])  # behind the camera

    centre, radius = bounding_sphere(Other())
    planes = frustum_planes(np.zeros(3), np.array([1.0, 0.0, 0.0]), 90.0, 1.0, 0.04)
    assert radius == math.inf and spheres_in_view(centre[None], np.array([radius]), planes)[0]
    assert not spheres_in_view(centre[None], np.array([1.0]), planes)[0]  # a known extent there is culled
