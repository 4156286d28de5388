"""The cell's capture: N frames of the still scene through the sensor and its faults (``perception.frames``).

Rendering is the simulator's part (:meth:`~pipeline.sim.world.World.capture_burst`: one render, each
frame its own sensor noise); the faults of ``settings.faults`` then corrupt each frame as the sensor
returned it (:func:`~pipeline.task.faults.corrupt_frame`); :func:`~pipeline.perception.fusion.fuse`
makes one frame of them. With an exact depth (the ``ideal`` sensor and no depth fault) one frame is
all there is to see, and nothing is drawn from the generator that was not drawn before.
"""

from __future__ import annotations

from ..camera import PinholeCamera, RGBDFrame
from ..settings import Settings
from ..sim.world import World
from . import faults


def noisy_depth(settings: Settings) -> bool:
    """Whether the depth the cell sees is noisy: a stereo sensor, or a depth fault on."""
    f = settings.faults
    return settings.scene.camera.sensor != "ideal" or f.depth_noise_m > 0 or f.depth_missing_fraction > 0


def frames_per_capture(settings: Settings) -> int:
    """``perception.frames``, or (null) 1 with an exact depth and ``perception.noisy_frames`` else."""
    p = settings.perception
    if p.frames is not None:
        return p.frames
    return p.noisy_frames if noisy_depth(settings) else 1


def capture_frames(world: World, camera: PinholeCamera, settings: Settings) -> list[RGBDFrame]:
    """The frames of one capture (module notes), interpreted with ``camera``."""
    frames = world.capture_burst(camera, frames_per_capture(settings))
    return [faults.corrupt_frame(f, settings.faults, world.rng) for f in frames]


__all__ = ["capture_frames", "frames_per_capture", "noisy_depth"]
