"""Calibration: the pixel-to-world check against the simulator's ground truth (``pickdemo calibrate``).

:mod:`.accuracy` takes ``Settings`` and returns a ``CalibrationReport`` (camera calibration from a
checkerboard, deprojection of markers, touch test); :mod:`.markers` finds the flat markers and reads
their depth; :mod:`.touch` drives the pads to a point; :mod:`.targets` puts the board and the
markers into a :class:`~pipeline.sim.world.World`.
"""
