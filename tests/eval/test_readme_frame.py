"""benchmarks/readme_frame.py on a real episode video (the oracle on v1_test_easy_0000, written by
``rfsg eval --video``): the picture is the frame ``--at`` of the way through the episode's own frames,
one per step plus the final one, whatever the held last frame adds."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

REPO = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("readme_frame", REPO / "benchmarks" / "readme_frame.py")
readme_frame = importlib.util.module_from_spec(spec)
spec.loader.exec_module(readme_frame)


@pytest.fixture(scope="module", params=["mp4", "gif"])
def oracle_video(request, tmp_path_factory):
    """(video path, steps of the episode, fps) of the oracle's first v1 test easy episode."""
    from rfsg.config import load_config
    from rfsg.eval.evaluate import evaluate

    out = tmp_path_factory.mktemp(request.param)
    cfg = load_config(None, ["eval.agent=oracle", "eval.split=test", "eval.difficulty=easy", "eval.episodes=1",
                             "eval.num_envs=1", "eval.video=true", f"eval.video_format={request.param}"])
    summary, runs = evaluate(cfg, out=str(out), quiet=True)
    assert summary["overall"]["n"] == 1 and runs[0].result.success
    return runs[0].video, runs[0].result.steps, cfg.eval.video_fps


@pytest.mark.parametrize("at", [0.0, 0.4, 1.0])
def test_frame_at_is_counted_over_the_episode_frames(oracle_video, tmp_path, at):
    video, steps, fps = oracle_video
    raw = readme_frame.read_video(video)
    # the recorder writes one frame per step and the final frame, held 1 + fps frame times
    if video.suffix == ".mp4":
        assert len(raw) == steps + 1 + fps
    frames = readme_frame.distinct(raw)
    assert len(frames) == steps + 1, (len(frames), steps)
    out = tmp_path / "frame.png"
    assert readme_frame.main([str(video), "--at", str(at), "--out", str(out)]) == 0
    got = np.asarray(Image.open(out))
    index = round(at * steps)  # derived from the episode's step count, not from the video
    np.testing.assert_array_equal(got, raw[index])
    if video.suffix == ".mp4":
        # negative controls: exact comparison keeps the codec's noisy copies of the held frame, and
        # counting over them (or over the raw frames) moves the pick
        exact = readme_frame.distinct(raw, tolerance=0)
        assert len(exact) > steps + 1
        if 0 < at < 1:
            assert not np.array_equal(got, exact[round(at * (len(exact) - 1))])
            assert not np.array_equal(got, raw[round(at * (len(raw) - 1))])


def test_at_outside_the_unit_interval_is_an_error(oracle_video, capsys):
    with pytest.raises(SystemExit):
        readme_frame.main([str(oracle_video[0]), "--at", "1.5"])
    assert "--at must lie in [0, 1], got 1.5" in capsys.readouterr().err
