"""Hostile and broken inputs, each tried as a user would hand it over (issue 35): one command per
case in its own process, watched from outside, with the outcome recorded.

Each case builds its files in a scratch folder, runs ``python -m pipeline ...`` with a time limit
and checks what the project promises: the documented exit code (2 for bad input, or 1 with a
report), one line on stderr naming the problem, never a traceback, a signal or a hang, no trial
lost and no file from outside a folder embedded in its page.

    python -m tools.hostile [--out logs/hostile] [--only NAME,...]

writes ``<out>/hostile.json`` (every case: command, exit code, last stderr line, seconds, verdict;
stamped with the commit, date, cores and command) and prints a table. Exit 0 when every case
holds, 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import struct
import subprocess
import sys
import tempfile
import time
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from tools.stamp import stamp

REPO = Path(__file__).resolve().parents[1]
LIMIT_S = 240.0
"""A case still running after this is a hang (the process is killed and the case fails)."""


@dataclass
class Outcome:
    code: int | None
    stdout: str
    stderr: str
    seconds: float

    @property
    def last_line(self) -> str:
        lines = [line for line in self.stderr.splitlines() if line.strip()]
        return lines[-1] if lines else ""

    @property
    def clean(self) -> bool:
        """No traceback, no signal, no hang."""
        return self.code is not None and self.code >= 0 and "Traceback" not in self.stderr


def pickdemo(*argv: str, cwd: Path, limit_s: float = LIMIT_S) -> Outcome:
    t0 = time.monotonic()
    p = subprocess.Popen(
        [sys.executable, "-m", "pipeline", *argv],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    )
    try:
        out, err = p.communicate(timeout=limit_s)
        code: int | None = p.returncode
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
        code = None
    return Outcome(code, out, err, time.monotonic() - t0)


def one_line_2(o: Outcome) -> bool:
    return o.clean and o.code == 2 and len([x for x in o.stderr.splitlines() if x.strip()]) == 1


# --- the files ----------------------------------------------------------------------------------

INERTIAL = (
    '<inertial><mass value="0.05"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>'
)


def box_urdf(name: str, extra: str = "", size: str = "0.06 0.03 0.02") -> str:
    return (
        f'<?xml version="1.0"?><robot name="{name}"><link name="base">{extra}{INERTIAL}'
        f'<visual><geometry><box size="{size}"/></geometry></visual>'
        f'<collision><geometry><box size="{size}"/></geometry></collision></link></robot>'
    )


def png_claiming(width: int, height: int) -> bytes:
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 1024)) + chunk(b"IEND", b"")
    )


HANGS_IN_C = (
    "import hashlib, signal\n"
    "def detect(rgb, depth_m, mask):\n"
    "    signal.signal(signal.SIGALRM, signal.SIG_IGN)\n"
    "    hashlib.pbkdf2_hmac('sha256', b'x', b'y', 2**31 - 1)\n"
    "    return []\n"
)


# --- the cases ----------------------------------------------------------------------------------

Case = Callable[[Path], tuple[Outcome, bool, str]]
CASES: dict[str, Case] = {}


def case(name: str) -> Callable[[Case], Case]:
    def register(fn: Case) -> Case:
        CASES[name] = fn
        return fn

    return register


@case("same file name in two folders")
def _same_name(d: Path):
    for sub in ("a", "b"):
        (d / sub).mkdir()
        (d / sub / "part.urdf").write_text(box_urdf(f"part_{sub}"))
    o = pickdemo(
        "bench",
        "--objects",
        "a/part.urdf,b/part.urdf",
        "--trials",
        "1",
        "--workers",
        "1",
        "--out",
        "B",
        "--json",
        cwd=d,
    )
    files = sorted(p.name for p in (d / "B" / "trials").glob("*.json"))
    trials = json.loads(o.stdout)["overall"]["trials"] if o.code in (0, 1) else None
    return o, o.clean and trials == 2 and len(files) == 2, f"trials {trials}, files {files}"


@case("grid 5,+5")
def _grid(d: Path):
    o = pickdemo(
        "bench", "--objects", "pliers", "--trials", "1", "--grid", "detector.grade_deg=5,+5", "--out", "B", cwd=d
    )
    return o, one_line_2(o), o.last_line


@case("a link to a file outside, named like a picture")
def _symlink(d: Path):
    secret = d / "secret.txt"
    secret.write_text("TOP-SECRET-42")
    o0 = pickdemo("run", "--seed", "29000", "--out", "R", cwd=d)
    folder = next((d / "R").iterdir()) if (d / "R").is_dir() else d / "R"
    pictures = [p for p in folder.glob("*.png")] if folder.is_dir() else []
    if pictures:
        pictures[0].unlink()
        pictures[0].symlink_to(secret)
    o = pickdemo("report", str(folder), cwd=d)
    page = (folder / "report.html").read_text(errors="replace") if (folder / "report.html").exists() else ""
    import base64

    leaked = "TOP-SECRET-42" in page or base64.b64encode(b"TOP-SECRET-42").decode()[:12] in page
    return o, o0.code in (0, 1) and o.clean and bool(pictures) and not leaked, f"leaked: {leaked}; {o.last_line}"


@case("an object named =cmd|...")
def _formula(d: Path):
    (d / "evil.urdf").write_text(box_urdf("=cmd|' /C calc'!A0"))
    o = pickdemo("bench", "--objects", "evil.urdf", "--trials", "1", "--workers", "1", "--out", "B", cwd=d)
    import csv

    rows = list(csv.DictReader((d / "B" / "trials.csv").open())) if (d / "B" / "trials.csv").exists() else []
    cells = [c for r in rows for c in r.values() if c]
    bad = [c for c in cells if c[0] in "=+@\t\r" or (c[0] == "-" and not _number(c))]
    return o, o.clean and bool(rows) and not bad, f"{len(rows)} rows, formula cells {bad[:2]}"


def _number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


@case("a detector looping in C, SIGALRM ignored (bench)")
def _hang_bench(d: Path):
    (d / "hang.py").write_text(HANGS_IN_C)
    o = pickdemo(
        "bench", "--objects", "pliers", "--trials", "1", "--workers", "1", "--out", "B", "--json",
        "--set", f"task.detector={d / 'hang.py'}:detect", "--set", "task.detector_timeout_s=0.5",
        "--set", "task.trial_timeout_s=10", cwd=d,
    )  # fmt: skip
    reasons = [json.loads(p.read_text())["failure_reason"] for p in (d / "B" / "trials").glob("*.json")]
    return o, o.clean and len(reasons) == 1 and reasons[0].startswith("timed out"), "; ".join(reasons)


@case("a detector looping in C (run)")
def _hang_run(d: Path):
    (d / "hang.py").write_text(HANGS_IN_C)
    o = pickdemo(
        "run", "--seed", "29001", "--out", "R", "--set", f"task.detector={d / 'hang.py'}:detect",
        "--set", "task.detector_timeout_s=0.5", "--set", "task.trial_timeout_s=10", cwd=d,
    )  # fmt: skip
    return o, o.clean and o.code == 1 and "trial_timeout_s" in o.last_line, o.last_line


@case("a detector returning a million grasps")
def _flood(d: Path):
    (d / "flood.py").write_text(
        "import numpy as np\n"
        "def detect(rgb, depth_m, mask):\n"
        "    h, w = mask.shape\n"
        "    n = 10**6\n"
        "    return np.column_stack([np.full(n, w / 2), np.full(n, h / 2), np.zeros(n), np.full(n, 0.05), np.arange(n)])\n"
    )
    o = pickdemo(
        "run", "--seed", "29002", "--out", "R", "--json", "--set", f"task.detector={d / 'flood.py'}:detect", cwd=d
    )
    n = json.loads(o.stdout)["grasp"]["pixel"]["n_candidates"] if o.code in (0, 1) else None
    return o, o.clean and o.code in (0, 1) and n is not None and n <= 1000, f"candidates kept {n}"


@case("a detector raising SystemExit(0)")
def _exit0(d: Path):
    (d / "leave.py").write_text("def detect(rgb, depth_m, mask):\n    raise SystemExit(0)\n")
    o = pickdemo(
        "run", "--seed", "29003", "--out", "R", "--json", "--set", f"task.detector={d / 'leave.py'}:detect", cwd=d
    )
    reason = str(json.loads(o.stdout)["failure_reason"]) if o.code == 1 else ""
    return o, o.clean and o.code == 1 and "SystemExit" in reason, reason


@case("a detector returning 10**400")
def _huge(d: Path):
    (d / "huge.py").write_text("def detect(rgb, depth_m, mask):\n    return [(10, 10, 0, 0.05, 10**400)]\n")
    o = pickdemo(
        "run", "--seed", "29004", "--out", "R", "--json", "--set", f"task.detector={d / 'huge.py'}:detect", cwd=d
    )
    reason = json.loads(o.stdout)["failure_reason"] if o.code == 1 else None
    return o, o.clean and o.code == 1 and reason is not None, str(reason)


@case("bench --trials 10000000, then SIGTERM")
def _ten_million(d: Path):
    t0 = time.monotonic()
    p = subprocess.Popen(
        [sys.executable, "-m", "pipeline", "bench", "--objects", "pliers", "--trials", "10000000", "--workers", "1", "--out", "B"],
        cwd=d, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONPATH": str(REPO)},
    )  # fmt: skip
    first = None
    while time.monotonic() - t0 < LIMIT_S and p.poll() is None:
        if any((d / "B" / "trials").glob("*.json")) if (d / "B" / "trials").is_dir() else False:
            first = time.monotonic() - t0
            break
        time.sleep(0.2)
    p.send_signal(signal.SIGTERM)
    try:
        out, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
    o = Outcome(p.returncode, out, err, time.monotonic() - t0)
    summary = d / "B" / "summary.json"
    ok = first is not None and o.code == 130 and summary.exists() and json.loads(summary.read_text())["interrupted"]
    return o, o.clean and bool(ok), f"first trial written after {first and round(first, 1)} s; {o.last_line}"


@case("SIGKILL of a bench: no worker outlives it")
def _orphans(d: Path):
    p = subprocess.Popen(
        [sys.executable, "-m", "pipeline", "bench", "--objects", "pliers", "--trials", "20", "--workers", "2", "--out", "B"],
        cwd=d, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env={**os.environ, "PYTHONPATH": str(REPO)},
    )  # fmt: skip
    t0 = time.monotonic()
    workers: list[int] = []
    while time.monotonic() - t0 < LIMIT_S and len(workers) < 2:
        workers = [int(c) for t in Path(f"/proc/{p.pid}/task").iterdir() for c in (t / "children").read_text().split()]
        time.sleep(0.2)
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    end = time.monotonic() + 30
    while time.monotonic() < end and any(_alive(w) for w in workers):
        time.sleep(0.2)
    left = [w for w in workers if _alive(w)]
    for w in left:
        os.kill(w, signal.SIGKILL)
    o = Outcome(p.returncode, "", "", time.monotonic() - t0)
    return o, len(workers) >= 2 and not left, f"{len(workers)} workers, {len(left)} left alive"


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


@case("a FIFO named like a trial file (report)")
def _fifo(d: Path):
    pickdemo("bench", "--objects", "pliers", "--trials", "1", "--workers", "1", "--out", "B", cwd=d)
    os.mkfifo(d / "B" / "trials" / "pliers_1.json")
    o = pickdemo("report", "B", cwd=d, limit_s=60)
    return o, o.clean and o.code in (0, 2), o.last_line


@case("summary.json that is /dev/zero (report)")
def _dev_zero(d: Path):
    pickdemo("bench", "--objects", "pliers", "--trials", "1", "--workers", "1", "--out", "B", cwd=d)
    (d / "B" / "summary.json").unlink()
    (d / "B" / "summary.json").symlink_to("/dev/zero")
    o = pickdemo("report", "B", cwd=d, limit_s=60)
    return o, o.clean and o.code in (0, 2), o.last_line


@case("report.json with wrong types (report)")
def _wrong_types(d: Path):
    pickdemo("run", "--seed", "29005", "--out", "R", cwd=d)
    folder = next((d / "R").iterdir())
    report = json.loads((folder / "report.json").read_text())
    report["robot"] = "x"
    report["timings_s"]["setup"] = "x"
    (folder / "report.json").write_text(json.dumps(report))
    o = pickdemo("report", str(folder), cwd=d)
    return o, one_line_2(o), o.last_line


@case("a 40000 px PNG (decompression bomb)")
def _bomb(d: Path):
    (d / "bomb.png").write_bytes(png_claiming(40_000, 40_000))
    o = pickdemo("detect", "bomb.png", cwd=d)
    return o, one_line_2(o), o.last_line


@case("a URDF with two root links")
def _two_roots(d: Path):
    body = box_urdf("twin").replace("</robot>", "")
    (d / "twin.urdf").write_text(body + '<link name="other"/></robot>')
    o = pickdemo("run", "--object", "twin.urdf", "--seed", "29006", "--out", "R", cwd=d)
    return o, one_line_2(o), o.last_line


@case("a non-numeric rolling_friction")
def _friction(d: Path):
    (d / "f.urdf").write_text(box_urdf("f", '<contact><rolling_friction value="lots"/></contact>'))
    o = pickdemo("run", "--object", "f.urdf", "--seed", "29007", "--out", "R", cwd=d)
    return o, one_line_2(o), o.last_line


@case("mesh vertices of NaN")
def _nan_mesh(d: Path):
    (d / "nan.obj").write_text("v 0 0 0\nv nan 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n")
    o = pickdemo("run", "--object", "nan.obj", "--seed", "29008", "--out", "R", cwd=d)
    return o, one_line_2(o), o.last_line


@case("mesh vertices of 1e308")
def _big_mesh(d: Path):
    (d / "big.obj").write_text("v 0 0 0\nv 1e308 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n")
    o = pickdemo("run", "--object", "big.obj", "--seed", "29009", "--out", "R", cwd=d)
    return o, one_line_2(o), o.last_line


@case("a 5 GB sparse STL")
def _sparse(d: Path):
    with open(d / "huge.stl", "wb") as f:
        f.truncate(5 * 2**30)
    o = pickdemo("run", "--object", "huge.stl", "--seed", "29010", "--out", "R", cwd=d)
    return o, one_line_2(o), o.last_line


@case("an object spec with NaN")
def _nan_spec(d: Path):
    (d / "n.yaml").write_text(
        "name: n\nthickness_m: 0.005\ndensity_kg_m3: 7800\nparts:\n  - {kind: disc, center_m: [.nan, 0], radius_m: 0.02}\n"
    )
    o = pickdemo("objects", "check", "n.yaml", cwd=d)
    return o, one_line_2(o), o.last_line


@case("an object spec with crossing sections")
def _crossing(d: Path):
    (d / "x.yaml").write_text(
        "name: x\nthickness_m: 0.005\ndensity_kg_m3: 7800\nparts:\n"
        "  - {kind: polygon, points_m: [[0, 0], [0.1, 0.05], [0.1, 0], [0, 0.05]]}\n"
    )
    o = pickdemo("objects", "check", "x.yaml", cwd=d)
    return o, one_line_2(o), o.last_line


@case("--set objects.view_margin_m=1e308")
def _margin(d: Path):
    o = pickdemo("run", "--seed", "29011", "--out", "R", "--set", "objects.view_margin_m=1e308", cwd=d)
    return o, one_line_2(o), o.last_line


@case("a 32768 x 32768 render")
def _render(d: Path):
    sets = ["scene.camera.width=4096", "scene.camera.height=4096", "scene.camera.supersample=8"]
    o = pickdemo("run", "--seed", "29012", "--out", "R", *[a for s in sets for a in ("--set", s)], cwd=d)
    return o, one_line_2(o), o.last_line


# --- the driver ---------------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(prog="python -m tools.hostile", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=REPO / "logs" / "hostile")
    ap.add_argument("--only", default="", help="comma-separated parts of case names to run")
    args = ap.parse_args(argv)
    wanted = [w.strip() for w in args.only.split(",") if w.strip()]
    rows = []
    for name, fn in CASES.items():
        if wanted and not any(w in name for w in wanted):
            continue
        with tempfile.TemporaryDirectory(prefix="pickdemo-hostile-") as tmp:
            outcome, held, detail = fn(Path(tmp))
        rows.append(
            {
                "case": name,
                "held": bool(held),
                "exit_code": outcome.code,
                "seconds": round(outcome.seconds, 2),
                "traceback": "Traceback" in outcome.stderr,
                "detail": detail,
            }
        )
        print(f"{'ok  ' if held else 'FAIL'} {name:48s} exit {outcome.code!s:>4}  {detail[:110]}", flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    n_held = sum(bool(r["held"]) for r in rows)
    record = stamp("hostile", argv) | {"cases": rows, "held": n_held, "total": len(rows)}
    tmp_path = args.out / ".hostile.json.tmp"
    tmp_path.write_text(json.dumps(record, indent=1))
    tmp_path.replace(args.out / "hostile.json")
    print(f"{record['held']} of {record['total']} cases held; {args.out / 'hostile.json'}")
    return 0 if record["held"] == record["total"] else 1


if __name__ == "__main__":
    sys.exit(main())
