"""The cameras an episode records, each a square ``record.image_size_px`` image rendered with
TinyRenderer (no sensor noise: what a policy sees in the dataset):

* ``top``: the cell's camera (``scene.camera``), its view cropped to the centred square and scaled;
* ``wrist``: a camera on the hand at ``record.wrist_offset_m`` in the TCP frame (TCP z along the
  fingers, to the object), looking along TCP z tilted ``record.wrist_pitch_deg`` about TCP y
  towards the fingers' tips, moving with the hand;
* ``side``: the run video's side camera (``video.*``), cropped to a square.

A camera's feature key in the dataset is ``observation.images.<name>``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..camera import PinholeCamera, intrinsics_from_fov, rig_camera
from ..frames import make_T
from ..settings import Settings
from ..sim.video import side_camera
from ..sim.world import World

CAMERAS = ("top", "wrist", "side")
"""The cameras ``pickdemo record --cameras`` takes, in the order the dataset lists them."""


def square(camera: PinholeCamera, size_px: int) -> PinholeCamera:
    """``camera``'s centred square region, scaled to ``size_px`` x ``size_px`` (same pose and focal
    length per pixel of the crop)."""
    side = min(camera.width, camera.height)
    k = size_px / side
    K = camera.K.copy()
    K[0, 2] -= (camera.width - side) / 2.0
    K[1, 2] -= (camera.height - side) / 2.0
    K[0, 0] *= k
    K[1, 1] *= k
    K[:2, 2] = (K[:2, 2] + 0.5) * k - 0.5  # pixel centres at integers, before and after
    return PinholeCamera(size_px, size_px, K, camera.T_world_cam, camera.near_m, camera.far_m)


def T_tcp_wrist(settings: Settings) -> np.ndarray:
    """(4, 4) the wrist camera's pose in the TCP frame (OpenCV camera axes: z forward)."""
    p = settings.record
    a = math.radians(p.wrist_pitch_deg)
    R = np.array([[math.cos(a), 0.0, math.sin(a)], [0.0, 1.0, 0.0], [-math.sin(a), 0.0, math.cos(a)]])
    return make_T(R, p.wrist_offset_m)


def renderers(settings: Settings, names: tuple[str, ...], tcp_pose: Callable[[], np.ndarray]) -> list[Any]:
    """One callable per camera ``name`` of ``names``: ``render(world) -> (size, size, 3) uint8 RGB``.
    ``tcp_pose()`` gives the TCP's world pose now (the wrist camera follows it)."""
    size = settings.record.image_size_px
    out: list[Any] = []
    for name in names:
        if name == "top":
            out.append(_fixed(square(rig_camera(settings.scene.camera), size)))
        elif name == "side":
            out.append(_fixed(square(side_camera(settings.video), size)))
        elif name == "wrist":
            out.append(_wrist(settings, size, tcp_pose))
        else:
            raise ValueError(f"camera {name!r}: not one of {', '.join(CAMERAS)}")
    return out


def _fixed(camera: PinholeCamera) -> Callable[[World], np.ndarray]:
    view, projection = camera.view_matrix_gl(), camera.projection_matrix_gl()

    def render(world: World) -> np.ndarray:
        return world.render_view(view, projection, camera.width, camera.height)

    return render


def _wrist(settings: Settings, size: int, tcp_pose: Callable[[], np.ndarray]) -> Callable[[World], np.ndarray]:
    K = intrinsics_from_fov(size, size, settings.record.wrist_fov_deg)
    mount = T_tcp_wrist(settings)
    base = PinholeCamera(size, size, K, np.eye(4), settings.record.near_m, settings.video.far_m)
    projection = base.projection_matrix_gl()

    def render(world: World) -> np.ndarray:
        camera = base.with_pose(tcp_pose() @ mount)
        return world.render_view(camera.view_matrix_gl(), projection, size, size)

    return render


__all__ = ["CAMERAS", "T_tcp_wrist", "renderers", "square"]
