"""``pickdemo record``'s figures (issue 33): for each robot, the episodes recorded as a user would
(``pickdemo record --json``), then the dataset checked by an independent reader (``lerobot-doctor
check``), stamped with the commit, date, cores and command.

    python -m tools.episodes_bench run [--out logs/episodes_bench] [--robots panda,so101] [--episodes 200]
        [--first-seed 27000] [--objects paper,primitives:0-99]
    python -m tools.episodes_bench table [--out logs/episodes_bench]

``run`` writes ``<out>/<robot>/`` (the dataset), ``<out>/<robot>.json`` (the record summary and the
doctor's verdict) and ``<out>/episodes_bench.json`` (all of them, stamped); ``table`` prints the
Markdown table docs/episodes.md carries.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

from tools.stamp import stamp


def _exe(name: str) -> str:
    local = Path(sys.executable).with_name(name)
    return str(local) if local.exists() else shutil.which(name) or name


def _doctor(dataset: Path) -> dict:
    done = subprocess.run(
        [_exe("lerobot-doctor"), "check", str(dataset), "--json"], capture_output=True, text=True, timeout=3600
    )
    try:
        report = json.loads(done.stdout[done.stdout.index("{") :])
    except ValueError:
        return {"overall": "not run", "said": (done.stderr or done.stdout)[-300:]}
    return {
        "overall": report.get("overall_severity"),
        "not_passed": {c["name"]: c["severity"] for c in report.get("checks", []) if c["severity"] != "PASS"},
    }


def run(args: argparse.Namespace, argv: list[str]) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    record: dict = stamp("episodes_bench", argv) | {"robots": {}}
    for robot in args.robots.split(","):
        dataset = out / robot
        cmd = [
            _exe("pickdemo"),
            "record",
            "--robot",
            robot,
            "--objects",
            args.objects,
            "--episodes",
            str(args.episodes),
        ]
        cmd += ["--first-seed", str(args.first_seed), "--cameras", "top,wrist", "--out", str(dataset), "--json"]
        print(f"episodes_bench: {' '.join(cmd[1:])}", file=sys.stderr, flush=True)
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            row: dict = {"exit_code": done.returncode, "said": done.stderr.strip()[-300:]}
        else:
            row = json.loads(done.stdout) | {"exit_code": 0, "doctor": _doctor(dataset)}
        row["command"] = " ".join(["pickdemo", *cmd[1:]])
        (out / f"{robot}.json").write_text(json.dumps(row, indent=1))
        record["robots"][robot] = row
    (out / "episodes_bench.json").write_text(json.dumps(record, indent=1))
    print(table(record))
    return 0


def table(record: dict) -> str:
    lines = [
        f"`{record['command']}` at {record['commit']} ({record['cores']} cores, {record['date'][:10]}):",
        "",
        "| robot | episodes | success | frames per episode | size MB | episodes per core-minute | rendering | median place mm | lerobot-doctor |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for robot, r in record["robots"].items():
        if r.get("exit_code") != 0:
            lines.append(f"| {robot} | {r.get('said', '')[:60]} | - | - | - | - | - | - | - |")
            continue
        doctor = r["doctor"]["overall"] + "".join(f"; {k}: {v}" for k, v in r["doctor"].get("not_passed", {}).items())
        lines.append(
            f"| {robot} | {r['episodes']} | {r['successes']}/{r['episodes']} ({100 * r['success_rate']:.1f} %) | "
            f"{r['frames_per_episode']:.0f} | {r['size_mb']:.1f} | {r['episodes_per_core_minute']:.1f} | "
            f"{100 * r['render_share']:.0f} % | {r['median_place_error_mm']:.2f} | {doctor} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(prog="python -m tools.episodes_bench", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--out", default="logs/episodes_bench")
    r.add_argument("--robots", default="panda,so101")
    r.add_argument("--episodes", type=int, default=200)
    r.add_argument("--first-seed", type=int, default=27000)
    r.add_argument("--objects", default="paper,primitives:0-99")
    t = sub.add_parser("table")
    t.add_argument("--out", default="logs/episodes_bench")
    args = ap.parse_args(argv)
    if args.cmd == "run":
        return run(args, argv)
    print(table(json.loads((Path(args.out) / "episodes_bench.json").read_text())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
