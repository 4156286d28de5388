"""``pickdemo grasp`` against the cell (issue 32): the cell's capture written as a real camera's files
(colour PNG, 16-bit depth PNG in millimetres, intrinsics JSON, calibration.yaml with the model the
cell trusts), read back by ``pickdemo grasp``, and its grasp in the base frame compared with the
grasp the cell chose from the same capture.

    python -m tools.grasp_parity [--out logs/grasp_parity] [--scenes 50] [--first-seed 26000] [--sensor d435]

Writes ``<out>/grasp_parity.json`` (one row per scene: position and yaw difference; stamped with
the commit, date, cores and command) and prints how many agree within 1 mm and 1 degree.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import sys
from pathlib import Path

import cv2
import numpy as np

from tools.stamp import stamp

REPO = Path(__file__).resolve().parents[1]
TOLERANCE_MM, TOLERANCE_DEG = 1.0, 1.0


def write_capture(folder: Path, frame, camera) -> None:
    """The capture as a RealSense user has it: colour PNG, z16 depth PNG (mm, 0 = invalid),
    intrinsics JSON and a calibration.yaml holding the model the cell trusts."""
    from pipeline.calibration.calibration_file import stating, write_calibration

    folder.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(folder / "color.png"), frame.bgr)
    depth_mm = np.where(np.isfinite(frame.depth_m), np.round(frame.depth_m * 1000.0), 0).astype(np.uint16)
    cv2.imwrite(str(folder / "depth.png"), depth_mm)
    K = camera.K
    intrinsics = {
        "width": camera.width,
        "height": camera.height,
        "fx": float(K[0, 0]),
        "fy": float(K[1, 1]),
        "ppx": float(K[0, 2]),
        "ppy": float(K[1, 2]),
        "model": "none",
        "coeffs": [0.0] * 5,
    }
    (folder / "intrinsics.json").write_text(json.dumps(intrinsics))
    calibration = stating(camera, "panda", "tools.grasp_parity")
    write_calibration(folder / "calibration.yaml", calibration)


def scene_row(out: Path, seed: int, sensor: str) -> dict:
    from pipeline.commands import grasp as grasp_command
    from pipeline.objects.catalog import PAPER_OBJECTS
    from pipeline.settings import load_settings
    from pipeline.task.cycle import open_pick, perceive
    from pipeline.task.paper_grasp import paper_grasp

    settings = load_settings(None, [f"scene.camera.sensor={sensor}"])
    name = PAPER_OBJECTS[seed % len(PAPER_OBJECTS)]
    folder = out / str(seed)
    with open_pick(settings, name, seed) as pick:
        perceive(pick, {})
        r = pick.result
        paper_grasp(r, pick.robot, settings, np.zeros((0, 2)), settings.locate, True, {})
        assert r.frame is not None
        write_capture(folder, r.frame, r.frame.camera)
        cell = r.grasp
    parser = argparse.ArgumentParser()
    grasp_command.add_arguments(parser)
    args = parser.parse_args(
        ["--rgb", str(folder / "color.png"), "--depth", str(folder / "depth.png")]
        + ["--intrinsics", str(folder / "intrinsics.json"), "--calibration", str(folder / "calibration.yaml")]
        + ["--set", f"scene.camera.sensor={sensor}", "--overlay", str(folder / "grasp.png")]
    )
    text = io.StringIO()
    with contextlib.redirect_stdout(text), contextlib.redirect_stderr(io.StringIO()):
        grasp_command.run(args)
    got = json.loads(text.getvalue())
    row: dict = {"seed": seed, "object": name, "cell_found": cell is not None, "file_found": bool(got.get("found"))}
    if cell is not None and got.get("found"):
        row["position_mm"] = float(np.linalg.norm(np.array(got["base"]["position_m"]) - cell.position_m)) * 1000.0
        row["yaw_deg"] = abs((got["base"]["yaw_deg"] - math.degrees(cell.yaw_rad) + 90.0) % 180.0 - 90.0)
    return row


def _agrees(row: dict) -> bool:
    return row.get("position_mm", math.inf) <= TOLERANCE_MM and row.get("yaw_deg", math.inf) <= TOLERANCE_DEG


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(prog="python -m tools.grasp_parity", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=REPO / "logs" / "grasp_parity")
    ap.add_argument("--scenes", type=int, default=50)
    ap.add_argument("--first-seed", type=int, default=26000)
    ap.add_argument("--sensor", default="d435")
    args = ap.parse_args(argv)
    rows = []
    for seed in range(args.first_seed, args.first_seed + args.scenes):
        row = scene_row(args.out, seed, args.sensor)
        rows.append(row)
        print(json.dumps(row), flush=True)
    agree = sum(_agrees(r) for r in rows)
    record = stamp("grasp_parity", argv) | {
        "scenes": len(rows),
        "agree": agree,
        "tolerance_mm": TOLERANCE_MM,
        "rows": rows,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    tmp = args.out / ".grasp_parity.json.tmp"
    tmp.write_text(json.dumps(record, indent=1))
    tmp.replace(args.out / "grasp_parity.json")
    worst = max((r.get("position_mm", math.inf) for r in rows), default=math.nan)
    print(f"{agree} of {len(rows)} scenes within {TOLERANCE_MM:g} mm and {TOLERANCE_DEG:g} deg (worst {worst:.2f} mm)")
    return 0 if agree == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
