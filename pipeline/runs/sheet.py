"""A contact sheet: every object as the mounted camera sees it, binarized, with the detector's grasp.

Each object is laid under the camera (centroid on the optical axis, yaw ``objects.sheet_yaw_deg``),
left to settle (``objects.sheet_settle_s``), captured with the mounted camera, and run through the paper's detector with the
settings the pipeline uses (box size derived from the gripper and the camera when
``robot.detector_box = derived``). Each tile is the detector's own Fig. 11 drawing
(:func:`pipeline.detector.overlay.draw_detection`) with the object's name on top.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ..detector import GraspPx
from ..detector.overlay import draw_detection
from ..objects.asset import ObjectAsset
from ..objects.placement import TablePose
from ..objects.spawn import spawn
from ..settings import Settings
from ..sim.world import World

#: Tiles per row, and each tile's width in pixels.
SHEET_COLUMNS = 5
TILE_WIDTH_PX = 330
TITLE_BAND_PX = 28


@dataclass(frozen=True)
class SheetEntry:
    """One object's detection on the sheet (pixels of the mounted camera's image)."""

    name: str
    grasp: GraspPx


def capture_detections(world: World, assets: list[ObjectAsset], settings: Settings) -> list[SheetEntry]:
    """Lay each object under the camera, capture, detect as the cell does; objects are removed again."""
    from ..perception.segmentation import segment
    from ..robot.description import load_robot_description
    from ..robot.gripper import gripper_geometry
    from ..task.detection import detect_grasp

    gripper = gripper_geometry(load_robot_description(settings.robot.description))
    xy = world.camera.position_m[:2]
    out = []
    for asset in assets:
        obj = spawn(
            world,
            asset,
            settings.objects,
            TablePose(float(xy[0]), float(xy[1]), math.radians(settings.objects.sheet_yaw_deg)),
        )
        try:
            world.step(world.steps_for(settings.objects.sheet_settle_s))
            frame = world.capture()
            image = (
                segment(frame, world.table_top_z, settings.perception).gray
                if settings.perception.source == "depth"
                else frame.gray
            )
            out.append(SheetEntry(asset.name, detect_grasp(image, gripper, world.camera, settings)[0]))
        finally:
            world.remove_body(obj.body_id)
    return out


def _tile(entry: SheetEntry) -> np.ndarray:
    img = draw_detection(entry.grasp)
    h = round(img.shape[0] * TILE_WIDTH_PX / img.shape[1])
    img = cv2.resize(img, (TILE_WIDTH_PX, h), interpolation=cv2.INTER_AREA)
    band = np.full((TITLE_BAND_PX, TILE_WIDTH_PX, 3), 255, dtype=np.uint8)
    cv2.putText(band, entry.name, (8, TITLE_BAND_PX - 8), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 1, cv2.LINE_AA)
    return np.vstack([band, img])


def contact_sheet(entries: list[SheetEntry]) -> np.ndarray:
    """(H, W, 3) BGR uint8 grid of tiles, :data:`SHEET_COLUMNS` per row (fewer tiles: one row of
    just them), the last row's blank cells white."""
    tiles = [_tile(e) for e in entries]
    h = max(t.shape[0] for t in tiles)
    tiles = [np.vstack([t, np.full((h - t.shape[0], TILE_WIDTH_PX, 3), 255, np.uint8)]) for t in tiles]
    blank = np.full_like(tiles[0], 255)
    columns = min(SHEET_COLUMNS, len(tiles))
    rows = []
    for r in range(0, len(tiles), columns):
        row = tiles[r : r + columns]
        row += [blank] * (columns - len(row))
        rows.append(np.hstack([np.pad(t, ((2, 2), (2, 2), (0, 0)), constant_values=160) for t in row]))
    return np.vstack(rows)
