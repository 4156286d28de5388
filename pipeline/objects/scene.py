"""Several objects on the table and a bin beside it: the scene of "clear the table".

Usage::

    refs = draw_assets(settings.clear.count, settings.clear.source, settings, world.rng)
    assets = [resolve(ref, settings.objects) for ref in refs]
    bin_ = add_bin(world, settings.clear)                       # static, outside the camera's view
    scene = spawn_scene(world, assets, "packed", settings.objects, settings.clear)
    bin_.contains(world, scene.objects[0].body_id)              # False: it lies on the table

Every pose is drawn from ``world.rng`` (same seed, same scene). Each object's footprint, grown by
``objects.view_margin_m``, is tested like a single object's (:meth:`Placer.why_not
<pipeline.objects.placement.Placer.why_not>`: inside the camera's view at the object's top, on the
table, centroid within reach) and must stay off the bin. The layouts:

* ``scattered``: rejection sampling (``clear.tries_per_object`` draws per object, the draws of
  :meth:`Placer.draw <pipeline.objects.placement.Placer.draw>`), footprints at least
  ``clear.scatter_gap_m`` apart.
* ``packed``: the first object as ``scattered``; each next one picks a placed object, a direction
  and a yaw, starts where it cannot touch that object and slides towards it (bisection on the
  offset) until it is at most ``clear.pack_gap_m`` from a placed footprint without overlapping any.
* ``pile``: a centre drawn in the view (its ``clear.pile_radius_m`` disc inside the view at the
  table), each object's centroid in that disc, random yaw, released ``clear.pile_drop_m`` above the
  highest object so far (AABB) and the world stepped until everything rests. An object that then
  lies off the table or out of view still counts: the caller handles it.

Finally the world is stepped until every object rests (``scene.sleep_speed_m_s``,
``sleep_spin_rad_s`` for ``sleep_after_steps`` steps, at most ``clear.settle_max_s``), as the single
object does before a capture (``pipeline.task.cycle``). The bin is a static open box (a floor and
four walls) on the table outside the camera's view and within reach (:func:`pipeline.objects.bin.add_bin`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import Point, Polygon

from ..errors import InputError
from ..settings import ASSET_SOURCES, LAYOUTS, ClearSettings, ObjectsSettings, Settings
from ..sim.settling import settle_all
from ..sim.world import World
from . import catalog, primitives
from .asset import ObjectAsset
from .bin import bin_outline
from .placement import Placer, TablePose, footprint_world, view_polygon
from .spawn import SpawnedObject, lay_on_table, load_parked, set_centroid_pose

#: Packed: the slide stops once the bisection bracket is this share of ``clear.pack_gap_m`` (the
#: footprint at the bracket's free end is then at most that far from an overlap).
PACK_BRACKET_SHARE = 0.5
#: Packed: the slide starts this much farther out than the two footprints' radii add up to, metres.
PACK_START_EXTRA_M = 0.001


@dataclass(frozen=True)
class SceneObjects:
    """The objects of one scene.

    Attributes:
        objects: as spawned, in spawn order (``pose``: where each was put or released).
        layout: ``scattered``, ``packed`` or ``pile``.
    """

    objects: tuple[SpawnedObject, ...]
    layout: str


def draw_assets(count: int, source: str, settings: Settings, rng: np.random.Generator) -> list[str]:
    """``count`` object refs for ``--count N --from catalog|primitives|household``, drawn with
    ``rng``: distinct registered names (not in ``clear.catalog_exclude``), or distinct
    ``primitive_<k>`` with k in ``clear.primitive_seed_range`` (household: only those of the kitchen
    counter's families, :mod:`.household`)."""
    if source not in ASSET_SOURCES:
        raise InputError(f"--from {source!r}: use one of {', '.join(ASSET_SOURCES)}")
    if count < 1:
        raise InputError(f"--count {count}: need at least 1 object")
    clear = settings.clear
    if source == "catalog":
        pool = [n for n in catalog.names() if n not in set(clear.catalog_exclude)]
        if count > len(pool):
            raise InputError(f"--count {count}: only {len(pool)} registered objects can be drawn")
        return [pool[i] for i in rng.choice(len(pool), size=count, replace=False)]
    lo, hi = clear.primitive_seed_range
    seeds = primitives.household_seeds(lo, hi) if source == "household" else list(range(lo, hi))
    if count > len(seeds):
        raise InputError(
            f"--count {count}: clear.primitive_seed_range {[lo, hi]} holds only {len(seeds)} {source} seeds"
        )
    return [f"{primitives.NAME_PREFIX}{seeds[int(k)]}" for k in rng.choice(len(seeds), size=count, replace=False)]


@dataclass
class _Loaded:
    """A body loaded and measured, with its placement tests."""

    body_id: int
    asset: ObjectAsset
    footprint: Polygon
    rest_h: float
    height: float
    placer: Placer
    centroid: tuple[float, float]


def _load(world: World, asset: ObjectAsset, settings: ObjectsSettings) -> _Loaded:
    body, footprint, rest_h, height, centroid = load_parked(world, asset, settings)
    try:
        placer = Placer(footprint, world.table_top_z + height, world.camera, world.scene, settings)
    except Exception:
        world.remove_body(body)
        raise
    return _Loaded(body, asset, footprint, rest_h, height, placer, centroid)


def _fits(item: _Loaded, pose: TablePose, forbidden: Polygon) -> bool:
    """View, table, reach (the single object's tests) and off the bin."""
    if item.placer.why_not(pose) is not None:
        return False
    return not footprint_world(item.placer.footprint, pose).intersects(forbidden)


def _radius_m(footprint: Polygon) -> float:
    """Largest distance of the footprint from its frame's origin (the centroid), metres."""
    xy = np.asarray(footprint.exterior.coords)
    return float(np.hypot(xy[:, 0], xy[:, 1]).max())


def _scattered(item: _Loaded, placed: list[Polygon], rng, clear: ClearSettings, bin_: Polygon) -> TablePose | None:
    for _ in range(clear.tries_per_object):
        pose = item.placer.draw(rng)
        if not _fits(item, pose, bin_):
            continue
        fp = footprint_world(item.footprint, pose)
        if all(shapely.distance(fp, other) >= clear.scatter_gap_m for other in placed):
            return pose
    return None


def _packed(
    item: _Loaded, placed: list[tuple[TablePose, Polygon]], rng, clear: ClearSettings, bin_: Polygon
) -> TablePose | None:
    if not placed:
        return _scattered(item, [], rng, clear, bin_)
    union = shapely.union_all([fp for _, fp in placed])
    shapely.prepare(union)
    r_new = _radius_m(item.footprint)
    for _ in range(clear.tries_per_object):
        anchor, anchor_fp = placed[int(rng.integers(len(placed)))]
        theta = float(rng.uniform(0.0, 2 * math.pi))
        yaw = float(rng.uniform(0.0, 2 * math.pi))
        u = (math.cos(theta), math.sin(theta))

        def at(d: float, anchor=anchor, u=u, yaw=yaw) -> TablePose:
            return TablePose(anchor.x_m + d * u[0], anchor.y_m + d * u[1], yaw)

        def overlaps(d: float) -> bool:
            return union.intersects(footprint_world(item.footprint, at(d)))

        lo = 0.0
        hi = _radius_m(affinity.translate(anchor_fp, -anchor.x_m, -anchor.y_m)) + r_new + PACK_START_EXTRA_M
        if not overlaps(lo) or overlaps(hi):
            continue
        while hi - lo > PACK_BRACKET_SHARE * clear.pack_gap_m:
            mid = (lo + hi) / 2.0
            if overlaps(mid):
                lo = mid
            else:
                hi = mid
        pose = at(hi)
        if (
            _fits(item, pose, bin_)
            and shapely.distance(union, footprint_world(item.footprint, pose)) <= clear.pack_gap_m
        ):
            return pose
    return None


def _pile_centre(world: World, rng, clear: ClearSettings, settings: ObjectsSettings) -> tuple[float, float] | None:
    """The view's centre when it is within reach (the most room around a pile of large objects: a
    drawn centre near the view's edge left no pose for a 20 cm primitive), else a drawn point whose
    ``pile_radius_m`` disc lies inside the view at the table, centre within reach."""
    view = view_polygon(world.camera, world.table_top_z)
    c = view.centroid
    if (
        view.contains(c.buffer(clear.pile_radius_m))
        and settings.reach_min_m <= math.hypot(c.x, c.y) <= settings.reach_max_m
    ):
        return float(c.x), float(c.y)
    x0, y0, x1, y1 = view.bounds
    for _ in range(clear.tries_per_object):
        x, y = float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1))
        if view.contains(Point(x, y).buffer(clear.pile_radius_m)) and (
            settings.reach_min_m <= math.hypot(x, y) <= settings.reach_max_m
        ):
            return x, y
    return None


def _pile_pose(item: _Loaded, centre, rng, clear: ClearSettings, bin_: Polygon) -> TablePose | None:
    for _ in range(clear.tries_per_object):
        r = clear.pile_radius_m * math.sqrt(float(rng.uniform()))
        phi = float(rng.uniform(0.0, 2 * math.pi))
        yaw = float(rng.uniform(0.0, 2 * math.pi))
        pose = TablePose(centre[0] + r * math.cos(phi), centre[1] + r * math.sin(phi), yaw)
        if _fits(item, pose, bin_):
            return pose
    return None


def _spawned(item: _Loaded, pose: TablePose) -> SpawnedObject:
    return SpawnedObject(
        body_id=item.body_id,
        asset=item.asset,
        pose=pose,
        rest_height_m=item.rest_h,
        height_m=item.height,
        footprint=item.footprint,
        footprint_centroid_m=item.centroid,
    )


def _no_room(n: int, layout: str, i: int, name: str, clear: ClearSettings) -> InputError:
    gap = f" at least {clear.scatter_gap_m:g} m from the others" if layout == "scattered" else ""
    return InputError(
        f"cannot place {n} objects {_VERBS[layout]} in the view: object {i + 1} ({name}) found no pose in "
        f"{clear.tries_per_object} tries{gap}, inside the view, on the table, within reach and off the bin "
        f"({clear.scene_restarts + 1} scenes drawn)"
    )


def _flat_poses(
    items: list[_Loaded], layout: str, rng: np.random.Generator, clear: ClearSettings, forbidden: Polygon
) -> list[TablePose]:
    """Scattered or packed poses for every item; a scene stuck at one object is drawn again from
    its first object, at most ``clear.scene_restarts`` times."""
    failed = (0, items[0].asset.name)
    for _ in range(clear.scene_restarts + 1):
        placed: list[tuple[TablePose, Polygon]] = []
        for i, item in enumerate(items):
            if layout == "scattered":
                pose = _scattered(item, [fp for _, fp in placed], rng, clear, forbidden)
            else:
                pose = _packed(item, placed, rng, clear, forbidden)
            if pose is None:
                failed = (i, item.asset.name)
                break
            placed.append((pose, footprint_world(item.footprint, pose)))
        else:
            return [pose for pose, _ in placed]
    raise _no_room(len(items), layout, *failed, clear)


def _pile(
    world: World,
    assets: Sequence[ObjectAsset],
    loaded: list[_Loaded],
    spawned: list[SpawnedObject],
    settings: ObjectsSettings,
    clear: ClearSettings,
    forbidden: Polygon,
) -> None:
    """Drop the objects one by one onto the pile, letting everything rest after each drop (a drop
    that leaves an object outside the view is undone and drawn again)."""
    centre = _pile_centre(world, world.rng, clear, settings)
    if centre is None:
        raise InputError(
            f"cannot place {len(assets)} objects in a pile in the view: no centre found in "
            f"{clear.tries_per_object} tries whose {clear.pile_radius_m:g} m disc lies in the view and within reach"
        )
    for i, asset in enumerate(assets):
        item = _load(world, asset, settings)
        loaded.append(item)
        pose = _pile_pose(item, centre, world.rng, clear, forbidden)
        if pose is None:
            raise InputError(
                f"cannot place {len(assets)} objects in a pile in the view: object {i + 1} ({asset.name}) found "
                f"no pose in {clear.tries_per_object} tries within {clear.pile_radius_m:g} m of the pile's centre, "
                "inside the view, on the table, within reach and off the bin"
            )
        spawned.append(_spawned(item, pose))
        view = view_polygon(world.camera, world.table_top_z)
        before = world.save_state()
        try:
            # A drop that sends an object out of the view (a tall bottle toppling off the pile) is
            # undone and drawn again, at most clear.scene_restarts times; the last one stays.
            for attempt in range(clear.scene_restarts + 1):
                if attempt:
                    world.restore_state(before)
                    pose = _pile_pose(item, centre, world.rng, clear, forbidden) or pose
                    spawned[-1] = _spawned(item, pose)
                top = max([world.aabb(s.body_id)[1][2] for s in spawned[:-1]], default=world.table_top_z)
                set_centroid_pose(world, item.body_id, pose.T_world_obj(top + clear.pile_drop_m + item.rest_h))
                settle_all(world, [s.body_id for s in spawned], world.scene, clear.settle_max_s)
                if all(view.contains(Point(*world.body_pose(s.body_id)[:2, 3])) for s in spawned):
                    break
        finally:
            world.remove_state(before)


_VERBS = {"scattered": "apart", "packed": "packed together", "pile": "in a pile"}


def spawn_scene(
    world: World, assets: Sequence[ObjectAsset], layout: str, settings: ObjectsSettings, clear: ClearSettings
) -> SceneObjects:
    """Load ``assets`` and lay them on the table in ``layout`` (see the module docstring), poses
    from ``world.rng``; the world is stepped until they rest. ``objects.pose`` is not used.

    Raises:
        InputError: unknown layout, no assets, an object too large for the view, or no room for all
            of them (one line; nothing is left in the world).
    """
    if layout not in LAYOUTS:
        raise InputError(f"layout {layout!r}: use one of {', '.join(LAYOUTS)}")
    if not assets:
        raise InputError("no objects to place")
    rng = world.rng
    forbidden = bin_outline(clear)
    loaded: list[_Loaded] = []
    spawned: list[SpawnedObject] = []
    try:
        if layout == "pile":
            _pile(world, assets, loaded, spawned, settings, clear, forbidden)
        else:
            loaded.extend(_load(world, asset, settings) for asset in assets)  # parked; nothing steps yet
            poses = _flat_poses(loaded, layout, rng, clear, forbidden)
            for item, pose in zip(loaded, poses, strict=True):
                lay_on_table(world, item.body_id, pose, item.rest_h, settings)
                spawned.append(_spawned(item, pose))
    except Exception:
        for item in loaded:
            world.remove_body(item.body_id)
        raise
    settle_all(world, [s.body_id for s in spawned], world.scene, clear.settle_max_s)
    return SceneObjects(objects=tuple(spawned), layout=layout)


__all__ = ["SceneObjects", "draw_assets", "spawn_scene"]
