import numpy as np
import pytest

from rfsg.envs.maps import save_png
from rfsg.eval.pathmaps import EpisodePath, path_grid
from rfsg.eval.video import FRAME_SIZE, PANEL, EpisodeVideo, VideoWriter, adjacency_panel, read_video, viridis


def episode_path():
    m = np.full((60, 90, 3), 255, np.uint8)
    m[:, 40:45] = 80  # a wall
    path = np.array([[5.0, 5.0], [20.0, 10.0], [30.0, 30.0], [60.0, 50.0]])
    return EpisodePath(m, path, np.zeros(4), (80.0, 50.0), "ep 0", True)


@pytest.mark.parametrize("ext", ["mp4", "gif"])
def test_video_has_expected_frames_and_size(tmp_path, ext):
    rng = np.random.default_rng(0)
    video = EpisodeVideo(rng.integers(0, 255, (64, 64, 3), dtype=np.uint8), episode_path(), "ep 0", 500)
    det = np.array([[0.1, 0.1, 0.5, 0.6, 0.9, 2]], np.float32)
    frames = [video.frame(t, rng.integers(0, 255, (64, 64, 3), dtype=np.uint8), 3.0 - t, t % 4, det, 1,
                          np.eye(t + 1)) for t in range(4)]
    last = video.frame(4, frames[0][:64, :64], 0.4, None, outcome="SUCCESS")
    writer = VideoWriter(tmp_path / f"v.{ext}", fps=5)
    for f in frames:
        writer.append(f)
    writer.append(last, repeat=3)
    back = read_video(writer.close())
    # MP4 repeats the held frame; a GIF shows it once for three frame times.
    expected = frames + [last] * (3 if ext == "mp4" else 1)
    assert back.shape == (len(expected), *FRAME_SIZE, 3) and back.dtype == np.uint8
    # Lossy codecs: the frames still look like what was written.
    assert np.abs(back.astype(int) - np.stack(expected).astype(int)).mean() < 12


def test_adjacency_heatmap_colours_cells():
    adj = np.array([[1.0, 0.0], [0.0, 1.0]])  # colour scale 0-1
    img = np.asarray(adjacency_panel(adj, capacity=4))
    cell = (PANEL - 24) / 4
    c = lambda r, k: img[int(2 + (r + 0.5) * cell), int(2 + (k + 0.5) * cell)]  # noqa: E731
    assert (c(0, 0) == viridis(1.0)).all() and (c(0, 1) == viridis(0.0)).all()
    assert (c(3, 3) == 90).all()  # an empty node slot is grey
    assert (viridis(np.array([0.0, 1.0])) == [[68, 1, 84], [253, 231, 37]]).all()


def test_path_grid_png(tmp_path):
    grid = path_grid([episode_path()] * 5, cols=3, cell=120)
    assert grid.shape[1] == 3 * (120 + 8) + 8 and grid.shape[2] == 3
    p = save_png(grid, tmp_path / "maps.png")
    from PIL import Image

    assert (np.asarray(Image.open(p).convert("RGB")) == grid).all()  # PNG is lossless
    assert (grid != 255).any(), "the grid must draw something"
