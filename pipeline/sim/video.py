"""Headless video of a cycle from a side camera (``pickdemo run --video``): MP4 via OpenCV.

Frames are rendered with TinyRenderer every ``round(physics_hz / fps)`` physics steps through the
world's own client, so the video shows simulated time at real-time speed. The file is written to a
temporary name and renamed when complete.
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np

from ..errors import InputError
from ..settings import VideoSettings
from .world import World


class VideoRecorder:
    """Collects side-camera frames during execution and writes them as an MP4."""

    def __init__(self, settings: VideoSettings, physics_hz: float):
        self.s = settings
        self.every = max(1, round(physics_hz / settings.fps))
        self.frames: list[np.ndarray] = []

    def __call__(self, world: World, step: int) -> None:
        if step % self.every == 0:
            self.frames.append(self.render(world))

    def render(self, world: World) -> np.ndarray:
        """One BGR frame (height, width, 3) from the side camera."""
        s, b = self.s, world.bullet
        view = b.computeViewMatrix(cameraEyePosition=list(s.eye_m), cameraTargetPosition=list(s.target_m),
                                   cameraUpVector=[0.0, 0.0, 1.0])
        proj = b.computeProjectionMatrixFOV(fov=s.fov_deg, aspect=s.width / s.height, nearVal=0.05, farVal=5.0)
        _, _, rgba, _, _ = b.getCameraImage(s.width, s.height, viewMatrix=view, projectionMatrix=proj, shadow=0,
                                            renderer=b.ER_TINY_RENDERER)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(s.height, s.width, 4)[..., :3]
        return np.ascontiguousarray(rgb[..., ::-1])

    def write(self, path: Path) -> Path:
        """Encode the frames as MP4 (mp4v) at ``fps``, atomically; returns the path."""
        path = Path(path)
        tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
        writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*"mp4v"), float(self.s.fps), (self.s.width, self.s.height))
        if not writer.isOpened():
            raise InputError(f"cannot open a video writer for {path}")
        try:
            for frame in self.frames:
                writer.write(frame)
        finally:
            writer.release()
        os.replace(tmp, path)
        return path
