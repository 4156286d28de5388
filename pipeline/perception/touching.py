"""Touching objects in one mask region, told apart where the footprint narrows between them.

Packed objects touch, so their footprints form one connected region of the flattened mask. Seen
from above, two touching cans are two discs joined at a point; a carton against a tub, a
rectangle and a disc joined by a short neck (the mask's closing fills the thin gap beside the
contact). A grasp on that neck closes on air. One object narrows too, but not like that: a
bottle's neck is narrower than its body, yet its width only falls towards the end, and a long
part's width stays the same along it.

So a region is split by the *inscribed radius* of its footprint (each pixel's distance to the
nearest free pixel, ``cv2.distanceTransform``): each object is a hill of it, the contact a pass
between two hills. The footprint is cut at falling radii, :data:`LEVEL_STEP_PX` apart (a
component tree, followed from the top): a part that appears is a new hill; where two parts join,
the lower hill is an object of its own when the pass is a true neck,

* the lower hill is at least ``min_radius_px`` high (an object a jaw could take, not a thin part
  of one), and
* the pass is lower than ``neck_ratio`` times that hill (a narrowing, not a ridge that goes on),

else it is part of the higher one. Each object keeps the part it had when it stood alone, and the
rest of the footprint goes to the nearest such part.

A bottle's neck has no hill of its own (its radius falls to the tip), an L-shape's arms rise into
its corner (the pass is as high as the arm), so each stays one object. Two boxes side by side
along a whole face make one rectangle with no neck: a top-down footprint cannot tell them apart.

Pixels: labels are (H, W) int32 in the mask's own pixel frame, 0 off the mask and on the one-pixel
lines where a region was cut.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

LEVEL_STEP_PX = 0.5
"""The footprint is cut at inscribed radii this far apart (px) to follow its hills down."""


@dataclass(eq=False)
class _Hill:
    """A hill of the inscribed radius: its top pixel (row, column) and radius (px), and the level
    (px) down to which it stood alone, once it met another hill as a separate object."""

    top: tuple[int, int]
    peak: float
    alone_down_to: float | None = None


def _hills(dist: np.ndarray, min_radius_px: float, neck_ratio: float) -> list[_Hill]:
    """The objects of one connected footprint (module notes), followed down level by level: a
    hill that meets a higher one at a pass below ``neck_ratio`` x its own radius, itself at least
    ``min_radius_px`` high, is an object of its own; any other is part of the one it meets."""
    from scipy import ndimage  # 0.2 s to import: only when a footprint has to be split

    eight = np.ones((3, 3), dtype=bool)
    hills: list[_Hill] = []
    top = float(dist.max())
    previous = top
    for level in np.arange(top, 0.0, -LEVEL_STEP_PX):
        comps, n = ndimage.label(dist >= level, structure=eight)
        where = [comps[h.top] for h in hills]
        members: dict[int, list[_Hill]] = {}
        for hill, comp in zip(hills, where, strict=True):
            members.setdefault(int(comp), []).append(hill)
        new = [k for k in range(1, n + 1) if k not in members]
        if new:
            tops = ndimage.maximum_position(dist, comps, new)
            for k, pos in zip(new, tops, strict=True):
                hill = _Hill((int(pos[0]), int(pos[1])), float(dist[pos]))
                hills.append(hill)
                members[k] = [hill]
        for group in members.values():
            if len(group) >= 2:
                _meet(sorted(group, key=lambda h: -h.peak), hills, level, previous, min_radius_px, neck_ratio)
        previous = level
    return hills


def _meet(
    group: list[_Hill], hills: list[_Hill], level: float, previous: float, min_radius_px: float, neck_ratio: float
) -> None:
    """Hills ``group`` (highest first) are one part at ``level``: each lower one not yet an object
    becomes one (and the highest too) if the pass is a neck for it, else it is part of the highest
    (dropped from ``hills``). A highest hill that meets objects without a neck is part of them."""
    top = group[0]

    def neck(low: _Hill) -> bool:
        return low.peak >= min_radius_px and level < neck_ratio * low.peak

    for hill in group[1:]:
        if hill.alone_down_to is not None:
            continue  # an object since it met another
        if neck(hill):
            hill.alone_down_to = previous
            top.alone_down_to = top.alone_down_to if top.alone_down_to is not None else previous
        else:
            hills.remove(hill)
    if top.alone_down_to is None:
        objects = [h for h in group[1:] if h in hills]
        if objects:
            if neck(objects[0]):
                top.alone_down_to = previous
            else:
                hills.remove(top)


def split_touching(mask: np.ndarray, min_radius_px: float, neck_ratio: float) -> np.ndarray:
    """(H, W) int32 object labels of ``mask`` ((H, W), nonzero = object), touching objects apart
    (module notes): 1..n, 0 off the mask and on one-pixel lines between objects that touch."""
    from scipy import ndimage

    region = np.asarray(mask) > 0
    out = np.zeros(region.shape, dtype=np.int32)
    comps, n = ndimage.label(region, structure=np.ones((3, 3), dtype=bool))
    count = 0
    for k, box in enumerate(ndimage.find_objects(comps), start=1):
        if box is None:
            continue
        padded = tuple(slice(max(s.start - 1, 0), s.stop + 1) for s in box)
        mine = comps[padded] == k
        dist = cv2.distanceTransform(mine.astype(np.uint8), cv2.DIST_L2, 5)
        hills = _hills(dist, min_radius_px, neck_ratio)
        if len(hills) < 2:
            count += 1
            out[padded][mine] = count
            continue
        cores = np.zeros(mine.shape, dtype=np.int32)
        for j, hill in enumerate(hills, start=1):
            assert hill.alone_down_to is not None
            part, _ = ndimage.label(dist >= hill.alone_down_to, structure=np.ones((3, 3), dtype=bool))
            cores[part == part[hill.top]] = j
        # The rest of the footprint goes to the nearest core.
        _, index = cv2.distanceTransformWithLabels(
            (cores == 0).astype(np.uint8), cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL
        )
        owner = np.zeros(int(index.max()) + 1, dtype=np.int32)
        owner[index[cores > 0]] = cores[cores > 0]
        labels = np.where(mine, owner[index], 0)
        # Where two objects meet, a one-pixel line of free space: a section across it spans two.
        line = np.zeros(mine.shape, dtype=bool)
        for dv, du in ((0, 1), (1, 0)):
            a, b = _shifted(labels, dv, du)
            _, on_b = _shifted(line, dv, du)
            on_b |= (a > 0) & (b > 0) & (a != b)
        labels[line] = 0
        view = out[padded]
        view[labels > 0] = labels[labels > 0] + count
        count += len(hills)
    return out


def _shifted(image: np.ndarray, dv: int, du: int) -> tuple[np.ndarray, np.ndarray]:
    """``image`` at p and at p + (dv, du) (rows, columns) over every p where both are inside."""
    h, w = image.shape
    cols_a = slice(0, w - du) if du >= 0 else slice(-du, w)
    cols_b = slice(du, w) if du >= 0 else slice(0, w + du)
    return image[: h - dv, cols_a], image[dv:, cols_b]


__all__ = ["split_touching"]
