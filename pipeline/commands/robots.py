"""``pickdemo robots check SPEC`` and ``pickdemo robots init URDF|PACKAGE:PATH --out SPEC.yaml``.

* ``check``: every check the cell makes of a robot, up front, one line each (``PASS``/``FAIL``,
  the numbers, the setting to change): the description (URDF, names, meshes, the gripper's opening
  and TCP), PyBullet loads it, the joints' motors, home clear of the table and out of the camera's
  view, reach at every height the cycle, clearing and calibrate use, the IK staying off the table,
  the bin, and calibrate's board, markers and touch poses (:mod:`pipeline.robot.fit`,
  :mod:`pipeline.calibration.fit`). Exit 0 when all pass, 1 when one fails, 2 on bad input.
* ``init``: a spec written from the URDF alone (:mod:`pipeline.robot.spec_init`): the arm's chain
  and flange, its limits, the mount pointing the tool down, a cell sized to its reach and a home
  out of the view found by search. It prints what it chose and why, and refuses an existing --out.

The robot's ``cell:`` block sits under ``--config`` and ``--set``, as in every command.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..errors import EXIT_OK, EXIT_TASK_FAILED, ConfigError, InputError
from .common import add_config_arguments, info, print_json

NAME = "robots"
ACTIONS = ("check", "init")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("action", choices=ACTIONS, help="check a robot spec, or init one from a URDF")
    p.add_argument(
        "target", metavar="SPEC|URDF|PACKAGE:PATH", help="check: the spec (or a shipped name); init: the URDF"
    )
    p.add_argument("--out", metavar="SPEC.yaml", help="init: the spec to write (never overwritten)")
    p.add_argument(
        "--gripper",
        choices=("parallel", "own"),
        default="parallel",
        help="init: a generated two-finger gripper on the flange (default), or the URDF's own two prismatic fingers",
    )
    p.add_argument("--name", help="init: the robot's name (default: the URDF's, made a safe name)")
    add_config_arguments(p)
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def run(args: argparse.Namespace) -> int:
    if args.action == "check":
        return _check(args)
    return _init(args)


def _check(args: argparse.Namespace) -> int:
    from ..robot.spec import load_spec, robot_path

    path = robot_path(args.target)
    spec = load_spec(path)  # unreadable or invalid: ConfigError, exit 2
    findings = check_spec(path, args.config, list(args.overrides))
    ok = not any(f.failed for f in findings)
    if args.json:
        print_json({"robot": spec.name, "spec": str(path), "passed": ok, "checks": [f.to_json() for f in findings]})
    else:
        for f in findings:
            print(f.line())
        print(f"robot {spec.name}: {'all checks passed' if ok else 'FAILED'}")
    return EXIT_OK if ok else EXIT_TASK_FAILED


DESCRIPTION_CHECKS = (
    ("mesh not found", "meshes"),
    ("URDF not found", "urdf"),
    ("cannot parse", "urdf"),
    ("URDF invalid", "urdf"),
    ("cannot open", "gripper: opening"),
    ("off the fingers", "gripper: TCP"),
    ("home of", "home: limits"),
    ("velocity", "joints: velocity"),
)
"""A description's refusal (its message) -> the check it fails."""


def check_spec(path: str | Path, config: str | None, overrides: list[str]) -> list[Any]:
    """The findings of every check (module notes), in the order the cell meets them; the
    description's own refusal ends the list (the other checks need it)."""
    import re

    import numpy as np

    from ..calibration.fit import calibration_findings
    from ..camera import rig_camera
    from ..objects.bin import check_bin
    from ..robot.arm import Robot
    from ..robot.description import load_robot_description
    from ..robot.fit import Finding, cycle_poses, gripper_findings, home_findings, joint_findings, reach_finding
    from ..settings import load_settings
    from ..sim.world import World

    settings = load_settings(config, [f"robot.description={path}", *overrides])
    try:
        desc = load_robot_description(path)
    except ConfigError as exc:
        message = str(exc)
        check = next((c for needle, c in DESCRIPTION_CHECKS if needle in message), "description")
        return [Finding(check, False, message, "the spec (docs/robots.md)")]
    meshes = sorted(set(re.findall(r'filename="([^"]+)"', desc.urdf_xml)))
    findings = [
        Finding("description", True, f"{len(desc.spec.arm_joints)} arm joints, the names and limits as the URDF's"),
        Finding("meshes", True, f"{len(meshes)} mesh files found (package:// from {desc.root})"),
    ]
    world = World(settings.scene, np.random.default_rng(0))
    try:
        try:
            robot = Robot(world, desc, settings.robot, visuals=True)
        except Exception as exc:  # PyBullet refuses a URDF in many ways  # noqa: BLE001
            return [*findings, Finding("pybullet", False, f"PyBullet cannot load it: {exc}", "the URDF")]
        findings.append(Finding("pybullet", True, f"loaded: {len(robot.index.links)} links"))
        try:
            check_bin(world, settings.clear)
            findings.append(Finding("bin", True, "on the table, out of the camera's view"))
        except InputError as exc:
            fix = "clear.bin_centre_xy_m, clear.bin_inner_size_m (pickdemo clear only)"
            findings.append(Finding("bin", False, str(exc), fix, required=False))
        kin = robot.kinematics
    finally:
        world.close()
    camera = rig_camera(settings.scene.camera)
    efforts = {name: j.effort or 0.0 for name, j in desc.joints.items()}
    findings += joint_findings(desc, efforts)
    findings += gripper_findings(desc, settings)
    findings += home_findings(kin, camera, desc.spec.name)
    for check, poses in cycle_poses(camera, settings).items():
        findings.append(reach_finding(kin, check, poses, settings, required=check != "reach: bin"))
    findings += calibration_findings(settings, kin, camera, desc.gripper.pad_below_tcp_m)
    return findings


def _init(args: argparse.Namespace) -> int:
    from .. import atomic
    from .robots_init import init_spec

    if not args.out:
        raise InputError("robots init: --out SPEC.yaml is required")
    out = Path(args.out)
    if out.exists() or out.is_symlink():
        raise InputError(f"robots init: {out} exists; it is never overwritten (choose another --out)")
    atomic.check_output_file(out, "--out", (".yaml", ".yml"))
    result = init_spec(
        args.target, out, gripper=args.gripper, name=args.name, config=args.config, overrides=list(args.overrides)
    )
    for line in result.notes:
        info(line)
    if out.exists():  # made meanwhile: still never overwritten
        raise InputError(f"robots init: {out} exists; it is never overwritten (choose another --out)")
    atomic.write_text(out, result.yaml_text)
    findings = check_spec(out, args.config, list(args.overrides))
    ok = not any(f.failed for f in findings)
    if args.json:
        print_json(
            {
                "robot": result.name,
                "spec": str(out),
                "notes": result.notes,
                "passed": ok,
                "checks": [f.to_json() for f in findings],
            }
        )
    else:
        for f in findings:
            print(f.line())
        print(f"wrote {out}: robot {result.name}, {'all checks passed' if ok else 'a check FAILED (above)'}")
    return EXIT_OK if ok else EXIT_TASK_FAILED


__all__ = ["ACTIONS", "NAME", "check_spec", "run"]
