"""Headless video of a cycle from a side camera (``pickdemo run --video``): H.264 MP4 (imageio-ffmpeg).

Frames are rendered with TinyRenderer every ``round(physics_hz / fps)`` physics steps through
:meth:`World.render_view <pipeline.sim.world.World.render_view>`, so the video shows simulated time
at real-time speed. The side camera is a :class:`~pipeline.camera.PinholeCamera` at
``video.eye_m`` looking at ``video.target_m`` with world z up in the image (:func:`side_camera`).
The file is H.264 (yuv420p, the moov atom first), which every browser plays (OpenCV's ``mp4v`` is
MPEG-4 Part 2, which Firefox does not); it is written to a temporary name and renamed when complete.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..camera import PinholeCamera, intrinsics_from_fov
from ..errors import InputError
from ..frames import make_T
from ..settings import VideoSettings
from .world import World


def side_camera(s: VideoSettings) -> PinholeCamera:
    """The video's camera: at ``eye_m``, optical axis through ``target_m``, image rows along -z (world
    up is up in the picture), vertical field of view ``fov_deg``, clipped to ``near_m`` .. ``far_m``."""
    eye, target = np.asarray(s.eye_m, dtype=float), np.asarray(s.target_m, dtype=float)
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])  # OpenCV camera frame: x right, y down, z forward
    x /= np.linalg.norm(x)
    R_world_cam = np.column_stack([x, np.cross(z, x), z])
    return PinholeCamera(
        s.width,
        s.height,
        intrinsics_from_fov(s.width, s.height, s.fov_deg),
        make_T(R_world_cam, eye),
        s.near_m,
        s.far_m,
    )


VIDEO_CODEC = "libx264"
"""H.264, through the ffmpeg binary imageio-ffmpeg ships."""


def poster_path(video: Path) -> Path:
    """The still a page shows for ``video`` before it plays: ``<stem>_poster.png`` beside it."""
    return Path(video).with_name(f"{Path(video).stem}_poster.png")


class VideoRecorder:
    """Collects side-camera frames during execution and writes them as an MP4."""

    def __init__(self, settings: VideoSettings, physics_hz: float):
        self.s = settings
        self.every = max(1, round(physics_hz / settings.fps))
        cam = side_camera(settings)
        self._view, self._projection = cam.view_matrix_gl(), cam.projection_matrix_gl(shift_px=(0.0, 0.0))
        self.frames: list[np.ndarray] = []

    def __call__(self, world: World, step: int) -> None:
        if step % self.every == 0:
            self.frames.append(self.render(world))

    def render(self, world: World) -> np.ndarray:
        """One BGR frame (height, width, 3) from the side camera."""
        rgb = world.render_view(self._view, self._projection, self.s.width, self.s.height)
        return np.ascontiguousarray(rgb[..., ::-1])

    def write(self, path: Path) -> Path:
        """Encode the frames as H.264 MP4 at ``fps``, atomically, and its poster (:func:`poster_path`,
        the middle frame, PNG); returns the path."""
        import imageio_ffmpeg

        path = Path(path)
        tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
        try:
            writer = imageio_ffmpeg.write_frames(
                str(tmp),
                (self.s.width, self.s.height),
                fps=float(self.s.fps),
                codec=VIDEO_CODEC,
                pix_fmt_out="yuv420p",
                macro_block_size=2,  # yuv420p needs even sides; other sizes are padded, not rescaled
                output_params=["-movflags", "+faststart"],
                ffmpeg_log_level="error",
            )
            writer.send(None)  # start ffmpeg
            try:
                for frame in self.frames:
                    writer.send(np.ascontiguousarray(frame[..., ::-1]))  # BGR -> RGB
            finally:
                writer.close()
            os.replace(tmp, path)
            if self.frames:  # the poster: the frame at the middle of the cycle (the object held, in motion)
                from ..atomic import write_image

                write_image(poster_path(path), self.frames[len(self.frames) // 2])
        except (OSError, RuntimeError) as exc:
            tmp.unlink(missing_ok=True)
            raise InputError(f"cannot write the video {path}: {exc}") from None
        except BaseException:  # Ctrl-C while encoding: no half-written temporary file
            tmp.unlink(missing_ok=True)
            raise
        return path
