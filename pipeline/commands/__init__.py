"""The subcommands of ``pickdemo``: one module each, imported only when chosen (``pickdemo --help``
lists them from this table alone)."""

from __future__ import annotations

COMMANDS: dict[str, tuple[str, str]] = {
    "detect": (
        "detect",
        "find a grasp (pixel centre + angle) in an image (white background, or see --binarize)",
    ),
    "sweep": (
        "sweep",
        "run the detector over many rotation steps (Grade), as in the paper's Tables 2-3",
    ),
    "calibrate": (
        "calibrate",
        "check camera intrinsics, extrinsics, deprojection and TCP touch accuracy against the simulator",
    ),
    "objects": (
        "objects",
        "list, build, check the pickable objects, draw their contact sheet, or generate random primitives",
    ),
    "run": (
        "run",
        "run one pick-and-place cycle (capture, detect, locate, plan, execute, score) and log it",
    ),
    "clear": (
        "clear",
        "clear the table: several objects picked one by one into a bin, scored per scene",
    ),
    "bench": (
        "bench",
        "run many seeded pick cycles (objects x trials) in parallel and summarise them",
    ),
    "bench-cycle": (
        "bench_cycle",
        "cost of pick cycles on one core: stage medians, physics steps, cost per step, cycles per core-minute",
    ),
    "dataset": (
        "dataset",
        "a labelled grasp dataset: scenes, candidate grasps each executed from the scene's start state, a Jacquard-like layout",
    ),
    "record": (
        "record",
        "expert pick-and-place episodes (camera frames, joint states, actions) as a LeRobot v3.0 dataset",
    ),
    "report": (
        "report",
        "(re)build report.html and trials.csv of a bench folder, or report.html of a run folder",
    ),
    "robots": (
        "robots",
        "check a robot spec against every pose the cell asks of it, or init a spec from a URDF",
    ),
    "grasp": (
        "grasp",
        "one grasp from a real RGB-D capture (colour, depth, intrinsics); with --calibration, in the base frame",
    ),
}
"""Command name -> (module in this package, one-line help)."""
