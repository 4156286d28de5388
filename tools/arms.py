"""Every arm of example-robot-data, from its URDF alone (issue 35): ``robots init``, ``robots check``,
``calibrate`` and the paper's five objects x N seeds, with no hand edits.

    python -m tools.arms [--out logs/arms] [--only ur3,z1] [--trials 10] [--first-seed 29000]

For each arm: the spec ``robots init`` writes (``<out>/<name>.yaml``), the verdict of ``robots
check``, ``calibrate``'s verdict and ``bench --objects paper``'s success rate and median place
error (its folder under ``<out>/bench_<name>``). Writes ``<out>/arms.json`` stamped with the
commit, date, cores and command, and prints a table. Exit 0 when every arm calibrates and picks at
least ``--min-success`` (default 0.9), 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from tools.stamp import stamp

REPO = Path(__file__).resolve().parents[1]

ARMS: dict[str, tuple[str, tuple[str, ...]]] = {
    "ur3": ("package://ur_description/urdf/ur3_robot.urdf", ()),
    "ur3_limited": ("package://ur_description/urdf/ur3_joint_limited_robot.urdf", ()),
    "ur5": ("package://ur_description/urdf/ur5_robot.urdf", ()),
    "ur10": ("package://ur_description/urdf/ur10_robot.urdf", ()),
    "xarm7": ("package://xarm_description/urdf/xarm7.urdf", ()),
    "so100": ("package://so_arm_description/urdf/so100.urdf", ()),
    "so101": ("package://so_arm_description/urdf/so101.urdf", ()),
    "kinova": ("package://kinova_description/robots/kinova.urdf", ()),
    "z1": ("package://z1_description/urdf/z1.urdf", ()),
    "panda": ("package://panda_description/urdf/panda.urdf", ()),
    "panda_own": ("package://panda_description/urdf/panda.urdf", ("--gripper", "own")),
}
"""name -> (the URDF as ``package://`` names it inside example-robot-data, extra ``robots init``
arguments; none: the generated two-finger gripper on the flange)."""

LIMIT_S = 1800.0


def _pickdemo(*argv: str, cwd: Path) -> tuple[int | None, str, str, float]:
    t0 = time.monotonic()
    try:
        p = subprocess.run(
            [sys.executable, "-m", "pipeline", *argv],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=LIMIT_S,
            env={**os.environ, "PYTHONPATH": str(REPO)},
        )
        return p.returncode, p.stdout, p.stderr, time.monotonic() - t0
    except subprocess.TimeoutExpired:
        return None, "", "timed out", time.monotonic() - t0


def _last(text: str) -> str:
    lines = [line for line in text.splitlines() if line.strip()]
    return lines[-1] if lines else ""


def arm_row(name: str, out: Path, trials: int, first_seed: int, workers: int) -> dict:
    urdf, extra = ARMS[name]
    spec = out / f"{name}.yaml"
    row: dict = {"arm": name, "urdf": urdf}
    if spec.exists():
        spec.unlink()  # this tool's own output of an earlier run
    code, stdout, stderr, s = _pickdemo("robots", "init", urdf, *extra, "--name", name, "--out", str(spec), cwd=REPO)
    row["init"] = {"exit_code": code, "seconds": round(s, 1), "said": _last(stderr) or _last(stdout)}
    if code != 0:
        return row
    code, stdout, stderr, s = _pickdemo("robots", "check", str(spec), cwd=REPO)
    row["check"] = {"exit_code": code, "said": _last(stdout) or _last(stderr)}
    code, stdout, stderr, s = _pickdemo("calibrate", "--robot", str(spec), "--json", cwd=REPO)
    passed = None
    if code in (0, 1):
        try:
            passed = bool(json.loads(stdout).get("passed"))
        except ValueError:
            passed = None
    row["calibrate"] = {"exit_code": code, "passed": passed, "said": _last(stderr)}
    bench_dir = out / f"bench_{name}"
    args = ["bench", "--robot", str(spec), "--objects", "paper", "--trials", str(trials)]
    args += ["--first-seed", str(first_seed), "--workers", str(workers), "--out", str(bench_dir), "--json"]
    if bench_dir.exists():
        args.append("--resume")
    code, stdout, stderr, s = _pickdemo(*args, cwd=REPO)
    overall: dict = {}
    if code in (0, 1):
        try:
            overall = json.loads(stdout)["overall"]
        except (ValueError, KeyError):
            overall = {}
    row["bench"] = {
        "exit_code": code,
        "trials": overall.get("trials"),
        "success_rate": overall.get("success_rate"),
        "median_place_error_mm": overall.get("median_place_error_mm"),
        "seconds": round(s, 1),
        "said": _last(stderr) if code not in (0, 1) else "",
    }
    return row


def table(record: dict) -> str:
    lines = ["| arm | init | check | calibrate | paper x N | median mm |", "|---|---|---|---|---|---|"]
    for r in record["arms"]:
        b = r.get("bench") or {}
        rate = b.get("success_rate")
        shown = "-" if rate is None else f"{round(rate * b['trials'])}/{b['trials']} ({100 * rate:.0f} %)"
        mm = b.get("median_place_error_mm")
        cal = r.get("calibrate") or {}
        lines.append(
            f"| {r['arm']} | {'ok' if r['init']['exit_code'] == 0 else r['init']['said'][:60]} "
            f"| {'-' if 'check' not in r else 'PASS' if r['check']['exit_code'] == 0 else 'FAIL'} "
            f"| {'-' if not cal else 'PASSED' if cal.get('passed') else 'FAILED'} "
            f"| {shown} | {'-' if mm is None else f'{mm:.2f}'} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(prog="python -m tools.arms", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=REPO / "logs" / "arms")
    ap.add_argument("--only", default="", help="comma-separated arm names (default: all)")
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=29000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--min-success", type=float, default=0.9)
    args = ap.parse_args(argv)
    names = [n.strip() for n in args.only.split(",") if n.strip()] or list(ARMS)
    unknown = [n for n in names if n not in ARMS]
    if unknown:
        print(
            f"python -m tools.arms: error: unknown arm(s) {', '.join(unknown)} (arms: {', '.join(ARMS)})",
            file=sys.stderr,
        )
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for name in names:
        row = arm_row(name, args.out, args.trials, args.first_seed, args.workers)
        rows.append(row)
        print(json.dumps(row), flush=True)
    record = stamp("arms", argv) | {"arms": rows}
    tmp = args.out / ".arms.json.tmp"
    tmp.write_text(json.dumps(record, indent=1))
    tmp.replace(args.out / "arms.json")
    print(table(record))
    good = all(
        (r.get("calibrate") or {}).get("passed")
        and ((r.get("bench") or {}).get("success_rate") or 0) >= args.min_success
        for r in rows
    )
    return 0 if good else 1


if __name__ == "__main__":
    sys.exit(main())
