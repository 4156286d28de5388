"""A grasp detector written without pickdemo: the mask's centroid, closed across its major axis.

Run it in the cell, locally or on a Ray cluster (the file travels with the bench)::

    pickdemo run --detector examples/detectors/mask_centroid.py:detect --object pliers
    pickdemo bench --detector examples/detectors/mask_centroid.py:detect --objects paper --trials 20

The seam (docs/detectors.md): ``detect(rgb, depth_m, mask)`` gets the camera's colour image
(H, W, 3) uint8, its depth (H, W) float32 metres (NaN where invalid) and the object pixels (H, W)
bool, and returns grasps ``(u, v, angle_deg, opening_m, score)``: the grasp centre in the image's
pixels, the direction of the section between the jaws (degrees counter-clockwise as displayed; the
jaws close along its perpendicular), the opening to approach with, and a score (higher is better).
"""

import numpy as np

OPENING_M = 0.06  # approach 6 cm open (the cell narrows the jaws onto the object before it closes them)


def detect(rgb, depth_m, mask):
    v, u = np.nonzero(mask)
    if len(u) < 3:
        return []  # nothing to grasp
    _, axes = np.linalg.eigh(np.cov(np.vstack([u, v])))
    du, dv = axes[:, 1]  # the major axis, in pixels (v down)
    angle_deg = np.degrees(np.arctan2(-dv, du))  # as displayed: counter-clockwise from +u
    return [(float(u.mean()), float(v.mean()), float(angle_deg), OPENING_M, 1.0)]
