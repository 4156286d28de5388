"""Objects a Panda can pick: the paper's five tools, everyday tools and parts, and any URDF or mesh.

Each registered object is a declarative spec (``objects/specs/<name>.yaml``, see :mod:`.spec`): a
2-D profile of shapely primitives (:mod:`.profiles`), extruded (:mod:`.mesh`) into a watertight
visual mesh and, for collision, an exact compound of convex prisms (:mod:`.decompose`) of a coarser
outline whose holes have fewer edges (within 0.8 mm, never smaller than the true holes), written as a
URDF with mass and inertia from the visual mesh (:mod:`.urdf`), cached by content hash under
``objects/build/`` (:mod:`.cache`). Users can bring a URDF or an OBJ/STL (:mod:`.source`).
Seeded random boxes, cylinders, capsules and L/T plates, ``primitive_<N>``, come from
:mod:`.primitives` (names for a batch: ``primitive_names(count, first_seed)``).

Loading an object into a world and reading its true centroid pose::

    from pipeline.objects import resolve, spawn, centroid_pose
    asset = resolve(args.object or settings.objects.name, settings.objects)   # name or path
    obj = spawn(world, asset, settings.objects)        # objects.pose, or random from world.rng
    world.step(world.steps_for(0.25))                  # let it settle
    T_world_obj = centroid_pose(world, obj.body_id)    # 4 x 4, centre of mass, z up

``obj.asset.profile`` is the outline in the object frame (metres) for checks and scoring.
"""

from __future__ import annotations

from .asset import ObjectAsset
from .catalog import PAPER_OBJECTS, names
from .placement import TablePose
from .primitives import primitive_names
from .source import resolve
from .spawn import SpawnedObject, centroid_pose, spawn

__all__ = [
    "ObjectAsset",
    "PAPER_OBJECTS",
    "names",
    "TablePose",
    "resolve",
    "SpawnedObject",
    "centroid_pose",
    "spawn",
    "primitive_names",
]
