"""Perception cost under a noisy sensor: ``python -m tools.perception_bench`` (``make bench-perception``).

One scene (a scissors on the table, the cell's camera) is rendered once; then, back to back and
repeated, it times on one core:

* ``segment, exact frame`` — today's perception of one ideal frame (the reference);
* ``segment, fused d435 frame`` — the same scene seen by the D435 preset (its colour stream's
  region of interest, 499 x 499 px), on the fusion of ``perception.noisy_frames`` of its frames (the
  noise threshold, hysteresis, edge re-judging and colour for pixels without depth included);
* ``sensor model, one frame`` and ``fuse N frames`` — the simulated camera's part and the fusion's.

It prints the medians and the ratio of the two segment times (the figure to quote: absolute times
drift on shared machines), and the cost of the N frames (sensor x N + fusion) per capture.
"""

from __future__ import annotations

import os

import cv2
import numpy as np
from pipeline.detector.benchmark import median_time

from pipeline.objects.source import resolve
from pipeline.objects.spawn import spawn
from pipeline.perception.fusion import fuse
from pipeline.perception.segmentation import segment
from pipeline.settings import load_settings
from pipeline.sim.world import World
from pipeline.task.sensing import frames_per_capture

REPEAT = 30
"""Timed runs of each step (the median is printed)."""


def main() -> None:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    cv2.setNumThreads(1)
    settings = load_settings()
    p = settings.perception
    rng = np.random.default_rng(0)
    with World(settings.scene, rng) as world:
        spawn(world, resolve("scissors_open", settings.objects), settings.objects)
        exact = world.capture()
        z = world.table_top_z
        t_exact = median_time(lambda: segment(exact, z, p), REPEAT)
    # The D435's own view: its colour stream's region of interest (pipeline.devices), its noise.
    d435 = load_settings(overrides=["scene.camera.sensor=d435"])
    n = frames_per_capture(d435)
    with World(d435.scene, np.random.default_rng(0)) as world:
        spawn(world, resolve("scissors_open", d435.objects), d435.objects)
        noisy = world.capture_burst(None, n)
        fused = fuse(noisy).frame
        t_fused = median_time(lambda: segment(fused, z, p), REPEAT)
        t_sensor = median_time(lambda: world.capture_burst(None, 1), REPEAT) - median_time(world.render, REPEAT)
        t_fuse = median_time(lambda: fuse(noisy), REPEAT)
    (h, w), (hd, wd) = exact.depth_m.shape, fused.depth_m.shape
    print(f"perception of one frame, one core, median of {REPEAT}:")
    print(f"  segment, exact {w} x {h} frame        {1e3 * t_exact:7.2f} ms")
    print(f"  segment, fused d435 {wd} x {hd} frame {1e3 * t_fused:7.2f} ms   ratio {t_fused / t_exact:.2f}x")
    print(f"  sensor model, one frame     {1e3 * t_sensor:7.2f} ms")
    print(f"  fuse {n} frames               {1e3 * t_fuse:7.2f} ms")
    print(f"  the {n} frames of a capture: {1e3 * (n * t_sensor + t_fuse):.1f} ms (sensor x {n} + fusion)")


if __name__ == "__main__":
    main()
