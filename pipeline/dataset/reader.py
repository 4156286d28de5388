"""Read the labelled grasp dataset (:mod:`pipeline.dataset.writer` has the layout).

::

    from pipeline.dataset import read_dataset

    for scene in read_dataset("logs/dataset_x"):
        scene.rgb, scene.depth_m, scene.mask     # (H, W, 3) uint8, (H, W) float32 m (NaN invalid), (H, W) bool
        scene.K, scene.T_world_cam               # (3, 3), (4, 4)
        for g in scene.grasps:                   # every candidate, labelled
            g.u, g.v, g.theta_deg, g.opening_px, g.grasp_success, g.failure_reason

It needs numpy, OpenCV and tifffile only.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ..csv_cells import unescape_cell

SCENES_DIR = "scenes"


@dataclass(frozen=True)
class LabelledGrasp:
    """One executed candidate: camera pixels (u right, v down), degrees counter-clockwise as
    displayed (``angle_deg`` the section between the jaws, ``theta_deg`` the closing direction),
    the opening in metres and pixels, the jaw size in pixels, and how it ended."""

    index: int
    source: str
    u: float
    v: float
    angle_deg: float
    theta_deg: float
    opening_m: float
    opening_px: float
    jaw_px: float
    score: float
    grasp_success: bool
    success: bool
    failure_reason: str | None


@dataclass(frozen=True)
class DatasetScene:
    """One scene: its images, its camera and its labelled grasps."""

    key: str
    rgb: np.ndarray
    depth_m: np.ndarray
    mask: np.ndarray
    K: np.ndarray
    T_world_cam: np.ndarray
    table_z_m: float
    grasps: tuple[LabelledGrasp, ...]


def read_scene(folder: str | Path) -> DatasetScene:
    """The scene in ``folder`` (``DIR/scenes/<key>/``)."""
    import tifffile

    folder = Path(folder)
    key = folder.name
    bgr = cv2.imread(str(folder / f"{key}_RGB.png"), cv2.IMREAD_COLOR)
    if bgr is None:
        raise FileNotFoundError(folder / f"{key}_RGB.png")
    mask = cv2.imread(str(folder / f"{key}_mask.png"), cv2.IMREAD_GRAYSCALE)
    camera = json.loads((folder / f"{key}_camera.json").read_text(encoding="utf-8"))
    with open(folder / f"{key}_labels.csv", newline="", encoding="utf-8") as f:
        grasps = tuple(_grasp(row) for row in csv.DictReader(f))
    return DatasetScene(
        key=key,
        rgb=cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB),
        depth_m=np.asarray(tifffile.imread(folder / f"{key}_depth.tiff"), dtype=np.float32),
        mask=np.asarray(mask) > 0,
        K=np.asarray(camera["K"], dtype=float),
        T_world_cam=np.asarray(camera["T_world_cam"], dtype=float),
        table_z_m=float(camera["table_z_m"]),
        grasps=grasps,
    )


def _grasp(row: dict[str, str]) -> LabelledGrasp:
    return LabelledGrasp(
        index=int(row["index"]),
        source=unescape_cell(row["source"]),
        u=float(row["u"]),
        v=float(row["v"]),
        angle_deg=float(row["angle_deg"]),
        theta_deg=float(row["theta_deg"]),
        opening_m=float(row["opening_m"]),
        opening_px=float(row["opening_px"]),
        jaw_px=float(row["jaw_px"]),
        score=float(row["score"]),
        grasp_success=row["grasp_success"] == "True",
        success=row["success"] == "True",
        failure_reason=unescape_cell(row["failure_reason"]) or None,
    )


def read_jacquard_grasps(path: str | Path) -> np.ndarray:
    """(n, 5) the rows of a ``_grasps.txt``: x; y; theta (deg); opening (px); jaw size (px)."""
    text = Path(path).read_text(encoding="utf-8").strip()
    if not text:
        return np.zeros((0, 5))
    return np.array([[float(x) for x in line.split(";")] for line in text.splitlines()])


def read_dataset(root: str | Path) -> Iterator[DatasetScene]:
    """Every finished scene under ``root``, in key order."""
    for folder in sorted((Path(root) / SCENES_DIR).iterdir()):
        if (folder / f"{folder.name}.json").is_file():
            yield read_scene(folder)


__all__ = ["DatasetScene", "LabelledGrasp", "read_dataset", "read_jacquard_grasps", "read_scene"]
