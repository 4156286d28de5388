"""The bin of "clear the table": a static open box on the table, outside the camera's view and
within reach, and the test of whether an object rests in it.

Usage::

    bin_ = add_bin(world, settings.clear)       # InputError if it does not fit (check_bin)
    bin_.contains(world, body_id, rest_speed)   # rests inside: over the floor, below the wall top
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from shapely.geometry import Polygon, box

from ..errors import InputError
from ..frames import make_T
from ..settings import ClearSettings
from ..sim.world import World
from .placement import table_polygon, view_polygon


@dataclass(frozen=True)
class Bin:
    """A static open box on the table.

    Attributes:
        body_ids: floor and four walls.
        centre_xy_m: centre, world x, y, metres.
        inner_size_m: inner extent along world x, y, metres.
        wall_height_m: top of the walls above the table top, metres.
        floor_z_m: world z of the floor's top, metres.
        inside_depth_m: an object in the bin has its lowest point at least this far below the wall top, m.
    """

    body_ids: tuple[int, ...]
    centre_xy_m: tuple[float, float]
    inner_size_m: tuple[float, float]
    wall_height_m: float
    floor_z_m: float
    inside_depth_m: float

    @property
    def long_axis_yaw_rad(self) -> float:
        """World yaw of the bin's longer inner side (0: along x)."""
        return 0.0 if self.inner_size_m[0] >= self.inner_size_m[1] else math.pi / 2

    def contains(self, world: World, body_id: int, rest_speed_m_s: float) -> bool:
        """Whether the body rests inside: its footprint's centre (the x-y centre of its box) over
        the inner area, its lowest point :attr:`inside_depth_m` below the wall top (so a standing
        bottle taller than the walls counts, one balanced on a wall does not), and slower than
        ``rest_speed_m_s``."""
        lo, hi = world.aabb(body_id)
        c = (lo + hi) / 2.0
        (cx, cy), (sx, sy) = self.centre_xy_m, self.inner_size_m
        over = abs(c[0] - cx) <= sx / 2.0 and abs(c[1] - cy) <= sy / 2.0
        low = lo[2] <= world.table_top_z + self.wall_height_m - self.inside_depth_m
        return over and low and world.slower_than(body_id, rest_speed_m_s, math.inf)


def bin_outline(clear: ClearSettings) -> Polygon:
    """The bin's outer outline on the table (walls included), world x-y, metres."""
    (cx, cy), (sx, sy), t = clear.bin_centre_xy_m, clear.bin_inner_size_m, clear.bin_wall_thickness_m
    return box(cx - sx / 2 - t, cy - sy / 2 - t, cx + sx / 2 + t, cy + sy / 2 + t)


def check_bin(world: World, clear: ClearSettings) -> None:
    """``InputError`` unless the configured bin lies on the table, outside the camera's view (at the
    table and at its wall top) and with every inner corner within ``clear.bin_reach_max_m``."""
    outline = bin_outline(clear)
    where = f"clear.bin_centre_xy_m {list(clear.bin_centre_xy_m)}, bin_inner_size_m {list(clear.bin_inner_size_m)}"
    if not table_polygon(world.scene).contains(outline):
        raise InputError(f"{where}: the bin is not entirely on the table")
    for z in (world.table_top_z, world.table_top_z + clear.bin_wall_height_m):
        if outline.intersects(view_polygon(world.camera, z)):
            raise InputError(f"{where}: the bin reaches into the camera's view")
    (cx, cy), (sx, sy) = clear.bin_centre_xy_m, clear.bin_inner_size_m
    far = max(math.hypot(cx + i * sx / 2, cy + j * sy / 2) for i in (-1, 1) for j in (-1, 1))
    if far > clear.bin_reach_max_m:
        raise InputError(
            f"{where}: an inner corner is {far:.3f} m from the robot base, beyond clear.bin_reach_max_m "
            f"({clear.bin_reach_max_m:g} m)"
        )


def add_bin(world: World, clear: ClearSettings) -> Bin:
    """The bin of ``clear.bin_*``: a floor and four walls, static boxes (``InputError`` if it does
    not fit, see :func:`check_bin`)."""
    check_bin(world, clear)
    (cx, cy), (sx, sy), t = clear.bin_centre_xy_m, clear.bin_inner_size_m, clear.bin_wall_thickness_m
    z0, h = world.table_top_z, clear.bin_wall_height_m
    ox, oy = sx / 2 + t, sy / 2 + t  # outer half sizes
    wall_h = (h - t) / 2  # walls stand on the floor
    wall_z = z0 + t + wall_h
    parts = [
        ((ox, oy, t / 2), (cx, cy, z0 + t / 2)),  # floor
        ((ox, t / 2, wall_h), (cx, cy - oy + t / 2, wall_z)),
        ((ox, t / 2, wall_h), (cx, cy + oy - t / 2, wall_z)),
        ((t / 2, sy / 2, wall_h), (cx - ox + t / 2, cy, wall_z)),
        ((t / 2, sy / 2, wall_h), (cx + ox - t / 2, cy, wall_z)),
    ]
    ids = tuple(world.add_box(half, make_T(t=list(c)), rgba=clear.bin_rgba, mass=0.0) for half, c in parts)
    return Bin(
        body_ids=ids,
        centre_xy_m=(cx, cy),
        inner_size_m=(sx, sy),
        wall_height_m=h,
        floor_z_m=z0 + t,
        inside_depth_m=clear.bin_inside_depth_m,
    )


__all__ = ["Bin", "add_bin", "bin_outline", "check_bin"]
