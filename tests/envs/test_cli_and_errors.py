"""`rfsg episodes` and `rfsg bench env` end to end, the renderer error message, the texture loader."""

import json

import numpy as np

from rfsg.cli import main
from rfsg.envs._gl import RendererUnavailable, renderer_error
from rfsg.envs.episodes import load_episodes


def test_episodes_generate_and_inspect(tmp_path, capsys):
    out = tmp_path / "e.json.gz"
    assert main(["episodes", "generate", "--split", "val", "--difficulty", "easy", "--count", "3", "--out", str(out)]) == 0
    assert len(load_episodes(out)) == 3
    assert main(["episodes", "inspect", str(out), "--map", str(tmp_path / "m.png")]) == 0
    text = capsys.readouterr().out
    assert "3 episodes" in text and "easy" in text and (tmp_path / "m.png").is_file()
    assert main(["episodes", "inspect", "test_hard"]) == 0


def test_bench_env_writes_records(tmp_path):
    path = tmp_path / "env.json"
    assert main(["bench", "env", "--steps", "30", "--resolutions", "32", "--num-envs", "1", "--json", str(path)]) == 0
    (rec,) = json.loads(path.read_text())
    assert rec["resolution"] == 32 and rec["num_envs"] == 1 and rec["steps_per_s"] > 0


def test_missing_gl_libraries_name_the_debian_packages():
    err = renderer_error(ImportError('Library "EGL" not found.'))
    assert isinstance(err, RendererUnavailable) and "libegl1 libgl1 libglu1-mesa libfreetype6" in str(err)

    class NoSuchConfigException(Exception):  # what pyglet raises when libEGL_mesa / libgbm are missing
        pass

    err = renderer_error(NoSuchConfigException("No standard config is available."))
    assert "libegl-mesa0 libgbm1 libgl1-mesa-dri" in str(err)
    assert renderer_error(ValueError("unrelated")) is None


def test_fast_texture_loader_decodes_the_same_pixels_as_pyglet():
    import pyglet
    from PIL import Image
    from miniworld.utils import get_file_path

    for name in ("brick_wall_1", "wood_1", "concrete_tiles_1"):
        path = get_file_path("textures", name, "png")
        img = pyglet.image.load(path)
        theirs = np.frombuffer(img.get_image_data().get_data("RGBA", img.width * 4), np.uint8).reshape(-1, 4)
        ours = np.asarray(Image.open(path).convert("RGBA").transpose(Image.Transpose.FLIP_TOP_BOTTOM)).reshape(-1, 4)
        # The texture is uploaded as GL_RGB, so only colour matters (pyglet's alpha for RGB files is not 255).
        np.testing.assert_array_equal(ours[:, :3], theirs[:, :3])
