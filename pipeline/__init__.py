"""pickdemo: a headless PyBullet pick-and-place pipeline built around a classical grasp detector.

Conventions for frames, units and pixels: :mod:`pipeline.frames`. Settings: :mod:`pipeline.settings`.
"""

import os as _os

# The pipeline's linear algebra works on small arrays, where BLAS threads only add contention
# (and stall badly when a process is pinned to one core). Set before numpy is first imported;
# an explicit setting in the environment wins.
THREAD_ENV_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
"""The BLAS/OpenMP thread counts set to 1 (a Ray worker gets the driver's values, see
:mod:`pipeline.runs.ray_backend`)."""
for _var in THREAD_ENV_VARS:
    _os.environ.setdefault(_var, "1")

__version__ = "0.1.0"
