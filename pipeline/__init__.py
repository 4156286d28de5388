"""pickdemo: a headless PyBullet pick-and-place pipeline built around a classical grasp detector.

Conventions for frames, units and pixels: :mod:`pipeline.frames`. Settings: :mod:`pipeline.settings`.
"""

__version__ = "0.1.0"
