"""Run videos: H.264 MP4s a browser plays, written atomically."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.settings import load_settings
from pipeline.sim.video import VideoRecorder


@pytest.mark.parametrize("size", [(480, 360), (101, 75)])
def test_video_is_h264_with_every_frame(tmp_path, size):
    import imageio_ffmpeg

    s = load_settings()
    video = s.video.model_copy(update={"width": size[0], "height": size[1]})
    rec = VideoRecorder(video, s.scene.physics_hz)
    rng = np.random.default_rng(0)
    rec.frames = [rng.integers(0, 255, (size[1], size[0], 3), dtype=np.uint8) for _ in range(12)]
    path = rec.write(tmp_path / "video.mp4")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["video.mp4", "video_poster.png"]  # no temporary file left
    import cv2

    poster = cv2.imread(str(tmp_path / "video_poster.png"))
    np.testing.assert_array_equal(poster, rec.frames[6])  # the middle frame, shown before it plays
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    assert meta["codec"].startswith("h264")
    w, h = meta["size"]
    assert (w, h) == (size[0] + size[0] % 2, size[1] + size[1] % 2)  # odd sides padded to even
    assert sum(1 for _ in reader) == 12
