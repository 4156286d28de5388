"""Step 10 on bars thicker than the fingers: the paper's ellipse against the section's edges.

``python -m tools.step10_study`` prints, for bars 4-20 work px thick at 18 angles,
with the cell's derived box (A = 39, B = 9 work px, stride 5): how many bars get a grip zone (Table
1's IncMax 15 deg), and how far each cut's measured inc is from the true inclination (bar angle
minus cut angle) over the cuts of the bar's middle that pass steps 8, 9 and 11 (IncMax opened to
90 deg so that every cut is measured). The README quotes its table.
"""

from __future__ import annotations

import numpy as np

from pipeline.detector import detect
from pipeline.detector import synthetic as syn
from pipeline.settings import DetectorSettings, load_settings

#: The cell's derived box for the Panda at the default camera (see pipeline.task.detector_box).
CELL_BOX = dict(A=39, B=9, pg_pct=19.5, pmin_pct=5.0, stride=5)
THICKNESSES_PX = (4, 8, 10, 12, 16, 20)
BAR_LENGTH_PX = 150
MIDDLE_HALF_PX = 50  # cuts farther than this from the bar's centre see its ends


def study(thicknesses=THICKNESSES_PX) -> list[dict]:
    """One row per (thickness, method): found count, median and max |inc error|, degrees."""
    base = load_settings().detector.model_dump() | CELL_BOX
    rows = []
    for thick in thicknesses:
        for method in ("ellipse", "edges"):
            p = DetectorSettings.model_validate(base | {"inclination": method, "inc_max_deg": 90.0})
            p15 = DetectorSettings.model_validate(base | {"inclination": method})
            found, errs = 0, []
            for ang in range(0, 180, 10):
                img = syn.bar(ang, BAR_LENGTH_PX, thick)
                found += detect(img, p15).found
                c = detect(img, p).candidates
                axis = np.array([np.cos(np.radians(ang)), -np.sin(np.radians(ang))])
                centre = (img.shape[0] - 1) / 2.0
                for i in range(len(c)):
                    if abs((c.uv_work[i] - centre) @ axis) > MIDDLE_HALF_PX:
                        continue
                    true = (ang - c.angle_deg[i] + 90) % 180 - 90
                    errs.append(abs((c.inc_deg(i) - true + 90) % 180 - 90))
            e = np.array(errs) if errs else np.array([np.nan])
            rows.append(
                dict(
                    thickness_px=thick,
                    method=method,
                    found=found,
                    bars=18,
                    inc_err_median_deg=float(np.median(e)),
                    inc_err_max_deg=float(e.max()),
                )
            )
    return rows


def main() -> None:
    rows = study()
    print(" thick px | ellipse: found  inc err med / max deg | edges: found  inc err med / max deg")
    for k in range(0, len(rows), 2):
        line = f"{rows[k]['thickness_px']:9d} |"
        for r in rows[k : k + 2]:
            line += (
                f"  {r['found']:3d}/{r['bars']}   {r['inc_err_median_deg']:6.2f} / {r['inc_err_max_deg']:5.1f}        |"
            )
        print(line)


if __name__ == "__main__":
    main()
