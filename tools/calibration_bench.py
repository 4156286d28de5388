"""Issue 32's figures: the hand-eye calibration over seeds, picks trusting it, and picks against
the calibration's error, each from the commands a user would run, stamped with the commit.

``python -m tools.calibration_bench run [--out DIR] [--only PART,...]`` runs the parts below into
``DIR`` (default ``logs/calibration_bench``), each writing ``DIR/<part>.json`` (its figures and its
stamp); ``python -m tools.calibration_bench table [--out DIR] [--figures docs]`` prints them as the markdown
tables of docs/calibration.md (and writes its plots, ``calibration_<part>.svg``). Seeds from 26000; the D435 sensor model throughout.

* ``handeye``: ``pickdemo calibrate handeye`` for the Panda and the UR5, 15 poses, joint noise
  0.01 deg, seeds 26000-26009: T_base_cam translation (median, p95, max) and rotation (max);
* ``trusting``: ``pickdemo bench --calibrate handeye`` on the paper's five x 20;
* ``degradation``: ``pickdemo bench --faults camera_pose_mm=0/2/5/10/20`` (the trusted camera moved
  by exactly that much) on the paper's five x 20;
* ``joint_noise``, ``poses``: ``pickdemo bench --calibrate handeye --grid`` over the procedure's
  joint noise and number of poses, the paper's five x 20 per value.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from tools.stamp import stamp

SENSOR = ["--set", "scene.camera.sensor=d435"]
PAPER = ["--objects", "paper", "--trials", "20", "--first-seed", "26000"]
SEEDS = range(26000, 26010)
ROBOTS = ("panda", "ur5")
BENCHES = {
    "trusting": ["--calibrate", "handeye"],
    "degradation": ["--faults", "camera_pose_mm=0/2/5/10/20"],
    "joint_noise": ["--calibrate", "handeye", "--grid", "calibration.handeye_joint_noise_deg=0.01,0.1,0.2,0.5,1"],
    "poses": ["--calibrate", "handeye", "--grid", "calibration.handeye_poses=4,6,10,15"],
}
PARTS = ("handeye", *BENCHES)


def _pickdemo(args: list[str]) -> dict:
    """Run ``pickdemo ARGS --json``; its JSON (exit 0 or 1: a figure over a limit is a figure)."""
    done = subprocess.run(["pickdemo", *args, "--json"], capture_output=True, text=True, check=False)
    if done.returncode not in (0, 1):
        sys.exit(f"pickdemo {' '.join(args)}: exit {done.returncode}: {done.stderr.strip().splitlines()[-1:]}")
    return json.loads(done.stdout)


def _handeye(out: Path) -> dict:
    rows = []
    for robot in ROBOTS:
        for seed in SEEDS:
            args = ["calibrate", "handeye", "--robot", robot, "--poses", "15", *SENSOR]
            args += ["--set", "calibration.handeye_joint_noise_deg=0.01", "--seed", str(seed)]
            rep = _pickdemo([*args, "--out", str(out / "handeye" / f"{robot}_{seed}")])
            rows.append({"robot": robot, "seed": seed, "passed": rep["passed"], **rep["figures"]})
            print(f"  {robot} {seed}: {rep['figures']['cam_translation_mm']:.3f} mm", file=sys.stderr)
    per_robot = {}
    for robot in ROBOTS:
        t = np.array([r["cam_translation_mm"] for r in rows if r["robot"] == robot])
        rot = np.array([r["cam_rotation_deg"] for r in rows if r["robot"] == robot])
        per_robot[robot] = {
            "seeds": len(t),
            "passed": sum(r["passed"] for r in rows if r["robot"] == robot),
            "translation_median_mm": float(np.median(t)),
            "translation_p95_mm": float(np.percentile(t, 95)),
            "translation_max_mm": float(t.max()),
            "rotation_max_deg": float(rot.max()),
        }
    command = "pickdemo calibrate handeye --robot R --poses 15 --set scene.camera.sensor=d435 "
    command += "--set calibration.handeye_joint_noise_deg=0.01 --seed S (R: panda, ur5; S: 26000-26009)"
    return {"command": command, "robots": per_robot, "runs": rows}


def _bench(part: str, out: Path) -> dict:
    args = ["bench", *BENCHES[part], *PAPER, *SENSOR, "--out", str(out / part)]
    summary = _pickdemo(args)
    rows = []
    calibrations = {c["condition"]: c for c in summary.get("calibrations", [])}
    blocks = summary.get("conditions") or {"handeye": summary["overall"]}
    for name, block in blocks.items():
        cal = calibrations.get(name, {})
        rows.append(
            {
                "condition": name,
                "trials": block["trials"],
                "success": block["success"],
                "success_rate": block["success_rate"],
                "median_place_error_mm": block["median_place_error_mm"],
                "cam_translation_mm": cal.get("cam_translation_mm"),
                "cam_rotation_deg": cal.get("cam_rotation_deg"),
            }
        )
    return {"command": "pickdemo " + " ".join(args), "rows": rows, "report": str(out / part / "report.html")}


def run(out: Path, parts: list[str]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for part in parts:
        print(f"{part} ...", file=sys.stderr)
        stamped = stamp("calibration_bench", ["run", "--only", part, "--out", str(out)])  # the code as it starts
        figures = _handeye(out) if part == "handeye" else _bench(part, out)
        record = {"stamp": stamped, **figures}
        (out / f"{part}.json").write_text(json.dumps(record, indent=1) + "\n")


def _num(v: float | None, fmt: str) -> str:
    return "-" if v is None else format(v, fmt)


def table(out: Path) -> str:
    lines = []
    path = out / "handeye.json"
    if path.is_file():
        d = json.loads(path.read_text())
        lines += [f"Hand-eye calibration ({d['stamp']['commit']}; `{d['command']}`):", ""]
        lines += [
            "| robot | seeds passed | T_base_cam median, mm | p95, mm | max, mm | rotation max, deg |",
            "|---|---|---|---|---|---|",
        ]
        for robot, r in d["robots"].items():
            lines.append(
                f"| {robot} | {r['passed']}/{r['seeds']} | {r['translation_median_mm']:.2f} | "
                f"{r['translation_p95_mm']:.2f} | {r['translation_max_mm']:.2f} | {r['rotation_max_deg']:.3f} |"
            )
        lines.append("")
    for part in BENCHES:
        path = out / f"{part}.json"
        if not path.is_file():
            continue
        d = json.loads(path.read_text())
        lines += [f"`{d['command']}` ({d['stamp']['commit']}):", ""]
        lines += [
            "| condition | calibration error, mm | deg | picked and placed | median place error, mm |",
            "|---|---|---|---|---|",
        ]
        for r in d["rows"]:
            lines.append(
                f"| {r['condition']} | {_num(r['cam_translation_mm'], '.2f')} | {_num(r['cam_rotation_deg'], '.3f')} | "
                f"{r['success']}/{r['trials']} ({100 * r['success_rate']:.0f} %) | {_num(r['median_place_error_mm'], '.2f')} |"
            )
        lines.append("")
    return "\n".join(lines)


def figures(out: Path, folder: Path) -> list[Path]:
    """The plots of the bench parts found in ``out`` as SVG files in ``folder``: success and place
    error against the trusted camera's error (``degradation``: the fault's exact error; the
    calibrated grids: each calibration's estimated error). Each plot's caption in docs names the
    stamped JSON it is drawn from."""
    from pipeline.runs.pages.plots import calibration_error_chart
    from pipeline.runs.pages.rates import rate

    written = []
    for part in ("degradation", "joint_noise", "poses"):
        path = out / f"{part}.json"
        if not path.is_file():
            continue
        rows = json.loads(path.read_text())["rows"]
        if part == "degradation":
            xs = [float(r["condition"].partition("=")[2]) for r in rows]
        else:
            xs = [float(r["cam_translation_mm"]) for r in rows]
        svg = calibration_error_chart(
            xs, [rate(r["success"], r["trials"]) for r in rows], [r["median_place_error_mm"] for r in rows]
        )
        target = folder / f"calibration_{part}.svg"
        target.write_bytes(svg)
        written.append(target)
    return written


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.calibration_bench", description=__doc__.splitlines()[0])
    p.add_argument("what", choices=("run", "table"))
    p.add_argument("--out", type=Path, default=Path("logs/calibration_bench"))
    p.add_argument("--only", help=f"comma-separated parts ({', '.join(PARTS)}; default all)")
    p.add_argument("--figures", type=Path, metavar="DIR", help="table: also write the plots as SVG into DIR")
    a = p.parse_args(argv)
    parts = [s.strip() for s in a.only.split(",")] if a.only else list(PARTS)
    if unknown := [s for s in parts if s not in PARTS]:
        p.error(f"--only: unknown parts {unknown} (parts: {', '.join(PARTS)})")
    if a.what == "run":
        run(a.out, parts)
    else:
        print(table(a.out))
        for path in figures(a.out, a.figures) if a.figures else []:
            print(f"wrote {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
