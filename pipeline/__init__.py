"""pickdemo: a headless PyBullet pick-and-place pipeline built around a classical grasp detector.

Conventions for frames, units and pixels: :mod:`pipeline.frames`. Settings: :mod:`pipeline.settings`.
"""

import os as _os

# The pipeline's linear algebra works on small arrays, where BLAS threads only add contention
# (and stall badly when a process is pinned to one core). Set before numpy is first imported;
# an explicit setting in the environment wins.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

__version__ = "0.1.0"
