"""Every bad input gets a clean answer: exit 2 and one line on stderr naming the problem, no traceback.

One table (:data:`CASES`) of bad command lines across every subcommand, each run in-process through
:func:`pipeline.cli.main` under a time limit (a hang fails the case instead of the suite). Cases that
would run a whole pick cycle, a calibration or a bench must fail before that work starts, so the
table stays fast. Placeholders in ``{braces}`` are files made once per module by :func:`files`.

A few real-subprocess tests follow: what PyBullet prints at the C level on file descriptor 1
does not show in-process, and ``--json`` promises exactly one JSON object on stdout.
"""

from __future__ import annotations

import faulthandler
import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pipeline.cli import main

REPO = Path(__file__).resolve().parent.parent
IMG = str(REPO / "objects" / "images" / "pliers.png")
TIME_LIMIT_S = 30

# A billion-laughs document: nine levels of nine aliases each (9**9 leaves once expanded).
BOMB = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + "".join(
    f"{chr(98 + k)}: &{chr(98 + k)} [{','.join([f'*{chr(97 + k)}'] * 9)}]\n" for k in range(8)
)
BOMB_SET = (
    "detector.grade_deg=[&a [1,1,1,1,1,1,1,1,1], "
    + ", ".join(f"&{chr(98 + k)} [{','.join([f'*{chr(97 + k)}'] * 9)}]" for k in range(8))
    + "]"
)

NO_INERTIAL_URDF = """<?xml version="1.0"?>
<robot name="box_no_inertial">
  <link name="base">
    <visual><geometry><box size="{s} {s} 0.02"/></geometry></visual>
    <collision><geometry><box size="{s} {s} 0.02"/></geometry></collision>
  </link>
</robot>
"""

ASCII_STL_CUBE = (
    "solid cube\n"
    + "".join(
        f"facet normal 0 0 0\nouter loop\nvertex {a}\nvertex {b}\nvertex {c}\nendloop\nendfacet\n"
        for a, b, c in [
            ("0 0 0", "1 1 0", "1 0 0"),
            ("0 0 0", "0 1 0", "1 1 0"),
            ("0 0 1", "1 0 1", "1 1 1"),
            ("0 0 1", "1 1 1", "0 1 1"),
            ("0 0 0", "1 0 0", "1 0 1"),
            ("0 0 0", "1 0 1", "0 0 1"),
            ("0 1 0", "1 1 1", "1 1 0"),
            ("0 1 0", "0 1 1", "1 1 1"),
            ("0 0 0", "0 0 1", "0 1 1"),
            ("0 0 0", "0 1 1", "0 1 0"),
            ("1 0 0", "1 1 0", "1 1 1"),
            ("1 0 0", "1 1 1", "1 0 1"),
        ]
    )
    + "endsolid cube\n"
)


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, str]:
    """The bad (and a few good) files the table's placeholders name."""
    d = tmp_path_factory.mktemp("bad_inputs")
    (d / "folder").mkdir()
    (d / "file.txt").write_text("just text\n")
    (d / "not_image.png").write_text("this is not a PNG\n")
    (d / "empty.png").write_bytes(b"")
    (d / "truncated.png").write_bytes((REPO / "objects" / "images" / "pliers.png").read_bytes()[:200])
    (d / "latin1.yaml").write_bytes("detector:\n  grade_deg: 5  # r\xe9glage\n".encode("latin-1"))
    (d / "bomb.yaml").write_text(BOMB)
    (d / "truncated.yaml").write_text("detector:\n  grade_deg: [5, 10\n")
    (d / "list.yaml").write_text("- detector\n- scene\n")
    (d / "big.yaml").write_text("# " + "x" * 2_000_000 + "\n")
    (d / "tabs.yaml").write_text("detector:\n\tgrade_deg: 5\n")
    (d / "bad_spec.yaml").write_bytes(b"name: bad_spec\n\xff\xfe\x00garbage\n")
    (d / "bomb_spec.yaml").write_text(BOMB)
    (d / "nonsense_spec.yaml").write_text("name: nonsense_spec\nkind: teapot\n")
    (d / "broken.urdf").write_text("<robot name='x'><link name='a'>")
    (d / "latin1.urdf").write_bytes(b"<?xml version='1.0'?><robot name='\xe9'><link name='a'/></robot>")
    (d / "huge.urdf").write_text(NO_INERTIAL_URDF.format(s=3.0))
    (d / "garbage.stl").write_bytes(b"\x00\x01 not a mesh at all")
    (d / "cube.stl").write_text(ASCII_STL_CUBE)
    (d / "bad_run").mkdir()
    (d / "bad_run" / "report.json").write_text("[1, 2]\n")
    return {k.replace(".", "_"): str(d / k) for k in [p.name for p in d.iterdir()]} | {"tmp": str(d)}


# (argv, expected exit code, fragment of the one stderr line)
CASES: list[tuple[list[str], int, str]] = [
    # --- the top level ---
    ([], 2, "a command is required"),
    (["frobnicate"], 2, "invalid choice"),
    # --- detect: the image ---
    (["detect", "/nonexistent/pliers.png"], 2, "image not found"),
    (["detect", "{folder}"], 2, "is a folder"),
    (["detect", "{not_image_png}"], 2, "not a readable image"),
    (["detect", "{empty_png}"], 2, "is empty"),
    (["detect", "{truncated_png}"], 2, "not a readable image"),
    (["detect", ""], 2, "empty"),
    (["detect"], 2, "required"),
    # --- detect: options ---
    (["detect", IMG, "--repeat", "0"], 2, "--repeat 0"),
    (["detect", IMG, "--repeat", "-3"], 2, "--repeat -3"),
    (["detect", IMG, "--repeat", "x"], 2, "invalid int value"),
    (["detect", IMG, "--impl", "bogus"], 2, "invalid choice"),
    (["detect", IMG, "--binarize", "bogus"], 2, "invalid choice"),
    (["detect", IMG, "--overlay", "{tmp}/x.txt"], 2, "--overlay"),
    (["detect", IMG, "--overlay", "{file_txt}/sub/out.png"], 2, "not a folder"),
    (["detect", IMG, "--overlay", "{folder}"], 2, "is a folder"),
    (["detect", IMG, "--overlay", ""], 2, "--overlay"),
    # --- --set ---
    (["detect", IMG, "--set", "detector.grade_deg=1e-9"], 2, "detector.grade_deg"),
    (["detect", IMG, "--set", "detector.grade_deg=.nan"], 2, "detector.grade_deg"),
    (["detect", IMG, "--set", "detector.grade_deg=.inf"], 2, "detector.grade_deg"),
    (["detect", IMG, "--set", "detector.grade_deg=abc"], 2, "detector.grade_deg"),
    (["detect", IMG, "--set", "detector.grade_deg=[1, 2]"], 2, "detector.grade_deg"),
    (["detect", IMG, "--set", "detector.work_size=0"], 2, "detector.work_size"),
    (["detect", IMG, "--set", "detector.threshold=1.5"], 2, "detector.threshold"),
    (["detect", IMG, "--set", "detector.nope=1"], 2, "detector.nope: unknown key"),
    (["detect", IMG, "--set", "nosection.key=1"], 2, "nosection: unknown key"),
    (["detect", IMG, "--set", "noequals"], 2, "expected section.key=value"),
    (["detect", IMG, "--set", "=5"], 2, "expected section.key=value"),
    (["detect", IMG, "--set", "detector..A=5"], 2, "empty key"),
    (["detect", IMG, "--set", "detector.A=[1"], 2, "cannot parse"),
    (["detect", IMG, "--set", "detector.grade_deg.x=1"], 2, "not a section"),
    (["detect", IMG, "--set", "detector=5"], 2, "detector"),
    (["detect", IMG, "--set", BOMB_SET], 2, "alias"),
    (["detect", IMG, "--set", "detector.grade_deg=" + "x" * 2_000_000], 2, "too long"),
    # --- --config ---
    (["detect", IMG, "--config", "/nonexistent/my.yaml"], 2, "config file not found"),
    (["detect", IMG, "--config", "{folder}"], 2, "is a folder"),
    (["detect", IMG, "--config", "{latin1_yaml}"], 2, "not UTF-8"),
    (["detect", IMG, "--config", "{bomb_yaml}"], 2, "alias"),
    (["detect", IMG, "--config", "{truncated_yaml}"], 2, "not valid YAML"),
    (["detect", IMG, "--config", "{tabs_yaml}"], 2, "not valid YAML"),
    (["detect", IMG, "--config", "{list_yaml}"], 2, "mapping"),
    (["detect", IMG, "--config", "{big_yaml}"], 2, "larger than"),
    # --- sweep ---
    (["sweep", IMG, "--grades", "1e-7"], 2, "--grades"),
    (["sweep", IMG, "--grades", "0"], 2, "--grades"),
    (["sweep", IMG, "--grades", "180"], 2, "--grades"),
    (["sweep", IMG, "--grades", "nan"], 2, "--grades"),
    (["sweep", IMG, "--grades", "inf"], 2, "--grades"),
    (["sweep", IMG, "--grades", "abc"], 2, "--grades"),
    (["sweep", IMG, "--grades", ""], 2, "--grades"),
    (["sweep", IMG, "--grades", ",,"], 2, "--grades"),
    (["sweep", IMG, "--repeat", "0"], 2, "--repeat 0"),
    (["sweep", IMG, "--plot", "{tmp}/x.txt"], 2, "--plot"),
    (["sweep", IMG, "--plot", "{file_txt}/sub/fig.png"], 2, "not a folder"),
    (["sweep", IMG, "--plot", "{folder}"], 2, "is a folder"),
    (["sweep", "{not_image_png}"], 2, "not a readable image"),
    (["sweep", IMG, "--set", "detector.grade_deg=0.01"], 2, "detector.grade_deg"),
    # --- calibrate ---
    (["calibrate", "--gui"], 2, "display"),
    (["calibrate", "--out", "{file_txt}"], 2, "--out"),
    (["calibrate", "--out", "{file_txt}/sub"], 2, "not a folder"),
    (["calibrate", "--set", "calibration.board_squares=[1,1]"], 2, "calibration.board_squares"),
    (["calibrate", "--set", "calibration.board_squares=[9]"], 2, "calibration.board_squares"),
    (["calibrate", "--set", "calibration.markers_grid=[0,0]"], 2, "calibration.markers_grid"),
    (["calibrate", "--set", "calibration.n_poses=-1"], 2, "calibration.n_poses"),
    (["calibrate", "--set", "calibration.board_square_m=.nan"], 2, "calibration.board_square_m"),
    (["calibrate", "--set", "calibration.max_touch_mm=.inf"], 2, "calibration.max_touch_mm"),
    (["calibrate", "--set", "camera.position_m=[.nan,0,0.84]"], 2, "camera.position_m"),
    (["calibrate", "--set", "camera.fov_deg=0"], 2, "camera.fov_deg"),
    (["calibrate", "--set", "camera.position_m=[0.5,0,-5]"], 2, "camera.position_m"),
    (["calibrate", "--set", "camera.rpy_deg=[0,0,0]"], 2, "camera.rpy_deg"),
    (["detect", IMG, "--set", "detector.A=" + "[" * 200 + "]" * 200], 2, "nested deeper"),
    (["detect", IMG, "--set", "detector.A=&a [*a]"], 2, "detector.A"),
    # --- objects ---
    (["objects", "frobnicate"], 2, "invalid choice"),
    (["objects", "check", "no_such_object"], 2, "no_such_object"),
    (["objects", "build", "/nonexistent/thing.urdf"], 2, "not found"),
    (["objects", "build", "{broken_urdf}"], 2, "not valid XML"),
    (["objects", "build", "{latin1_urdf}"], 2, "latin1.urdf"),
    (["objects", "build", "{garbage_stl}"], 2, "garbage.stl"),
    (["objects", "build", "{bad_spec_yaml}"], 2, "not UTF-8"),
    (["objects", "build", "{bomb_spec_yaml}"], 2, "alias"),
    (["objects", "build", "{nonsense_spec_yaml}"], 2, "nonsense_spec"),
    (["objects", "build", "{file_txt}"], 2, "unsupported file type"),
    (["objects", "build", "{folder}"], 2, "folder"),
    (["objects", "build", ""], 2, "empty object name"),
    (["objects", "build", "--scale", "0"], 2, "--scale"),
    (["objects", "build", "--scale", "nan"], 2, "--scale"),
    (["objects", "build", "--scale", "inf"], 2, "--scale"),
    (["objects", "sheet", "--out", "{tmp}/x.txt"], 2, "--out"),
    (["objects", "sheet", "--out", "{folder}"], 2, "is a folder"),
    (["objects", "sheet", "--out", "{file_txt}/sub/sheet.png"], 2, "not a folder"),
    (["objects", "generate", "--count", "0"], 2, "--count 0"),
    (["objects", "generate", "--seed", "-1"], 2, "--seed -1"),
    (["objects", "generate", "pliers"], 2, "takes no object names"),
    (["objects", "generate", "--out", "{tmp}/x.txt"], 2, "--out"),
    (["objects", "list", "--set", "objects.name="], 2, "objects.name"),
    # --- run: arguments (all fail before the cycle) ---
    (["run", "--object", ""], 2, "empty object name"),
    (["run", "--object", "   "], 2, "empty object name"),
    (["run", "--object", "no_such_object"], 2, "no_such_object"),
    (["run", "--object", "/nonexistent/part.stl"], 2, "not found"),
    (["run", "--object", "{file_txt}"], 2, "unsupported file type"),
    (["run", "--object", "primitive_x"], 2, "primitive_x"),
    (["run", "--object", "primitive_-1"], 2, "primitive_-1"),
    (["run", "--seed", "-1"], 2, "--seed -1"),
    (["run", "--seed", "1.5"], 2, "invalid int value"),
    (["run", "--out", "{file_txt}"], 2, "--out"),
    (["run", "--out", "{file_txt}/sub"], 2, "not a folder"),
    (["run", "--gui"], 2, "display"),
    # --- run: scene, camera, video, task ---
    (["run", "--set", "scene.table_size_m=[.nan,1,0.05]"], 2, "scene.table_size_m"),
    (["run", "--set", "scene.table_size_m=[0,1,0.05]"], 2, "scene.table_size_m"),
    (["run", "--set", "scene.table_size_m=[1,1]"], 2, "scene.table_size_m"),
    (["run", "--set", "scene.table_rgba=[2,1,1,1]"], 2, "scene.table_rgba"),
    (["run", "--set", "scene.table_rgba=[1,1,1,-0.5]"], 2, "scene.table_rgba"),
    (["run", "--set", "scene.light_direction=[0,0,0]"], 2, "scene.light_direction"),
    (["run", "--set", "scene.light_direction=[0,.nan,1]"], 2, "scene.light_direction"),
    (["run", "--set", "scene.physics_hz=0"], 2, "scene.physics_hz"),
    (["run", "--set", "scene.gravity_mps2=.inf"], 2, "scene.gravity_mps2"),
    (["run", "--set", "scene.camera.position_m=[.nan,0,0.84]"], 2, "scene.camera.position_m"),
    (["run", "--set", "scene.camera.position_m=[0.5,0,-5]"], 2, "scene.camera.position_m"),
    (["run", "--set", "scene.camera.position_m=[0.5,0,5]"], 2, "far_m"),
    (["run", "--set", "scene.camera.rpy_deg=[0,0,0]"], 2, "scene.camera.rpy_deg"),
    (["run", "--set", "scene.camera.rpy_deg=[180,.inf,0]"], 2, "scene.camera.rpy_deg"),
    (["run", "--set", "scene.camera.position_m=[5,0,0.84]"], 2, "table"),
    (["run", "--set", "scene.camera.width=abc"], 2, "scene.camera.width"),
    (["run", "--set", "scene.camera.near_m=0"], 2, "scene.camera.near_m"),
    (["run", "--set", "camera.position_m=[0.5,0,.inf]"], 2, "camera.position_m"),
    (["run", "--set", "task.place_pose.x_m=.nan"], 2, "task.place_pose.x_m"),
    (["run", "--set", "objects.pose={x_m: .nan, y_m: 0}"], 2, "objects.pose"),
    (["run", "--video", "--set", "video.eye_m=[0.4,-0.1,0.25]"], 2, "video.eye_m"),
    (["run", "--video", "--set", "video.target_m=[1.2,-1.2,0]"], 2, "video"),
    (["run", "--set", "video.fps=0"], 2, "video.fps"),
    (["run", "--set", "motion.speed_factor=-1"], 2, "motion.speed_factor"),
    (["run", "--set", "robot.description=/nonexistent.yaml"], 2, "nonexistent"),
    (["run", "--robot", "ur9"], 2, "unknown robot 'ur9'"),
    (["run", "--object", "pliers", "--out", "/proc/pickdemo_x"], 2, "cannot write there"),
    (["bench", "--trials", "1", "--out", "/proc/pickdemo_x/b"], 2, "cannot write there"),
    (
        ["run", "--objct", "pliers"],
        2,
        "pickdemo run: error: unrecognized arguments: --objct pliers (did you mean --object?)",
    ),
    (["run", "--set", "detector.grade_deg", "10"], 2, "--set takes KEY=VALUE in one word"),
    (["run", "--set", "detector.grade_dg=10"], 2, "unknown key (did you mean detector.grade_deg?)"),
    (["run", "--set", "scene.table_rgba=[1,1,1]"], 2, "scene.table_rgba: too few values"),
    (["run", "--detector", "yolo"], 2, "unknown detector 'yolo': one of paper, pca, antipodal"),
    (["run", "--detector", "/nonexistent/det.py:detect"], 2, "detector file not found"),
    (["bench", "--detector", "{file_txt}:detect", "--trials", "1"], 2, "cannot be imported"),
    (["clear", "--detector", "no_such_module_xyz:fn"], 2, "cannot be imported: ModuleNotFoundError"),
    (["bench", "--grid", "task.detector=paper,nope", "--trials", "1"], 2, "unknown detector 'nope'"),
    (["run", "--set", "task.detector_timeout_s=0"], 2, "task.detector_timeout_s"),
    (["dataset", "--scenes", "0"], 2, "--scenes 0: must be at least 1"),
    (["dataset", "--objects", "no_such_object"], 2, "no_such_object"),
    (["dataset", "--resume"], 2, "--resume needs the --out folder"),
    (["run", "--robot", "/nonexistent/arm.yaml"], 2, "not found"),
    (["run", "--robot", "{file_txt}"], 2, "robot description"),
    (["clear", "--robot", "ur9"], 2, "unknown robot"),
    (["calibrate", "--robot", "ur9"], 2, "unknown robot"),
    (["bench", "--robot", "ur9"], 2, "unknown robot"),
    (["bench", "--grid", "robot=panda,ur9"], 2, "unknown robot 'ur9'"),
    (["bench-cycle", "--robot", "ur9"], 2, "unknown robot"),
    (["run", "--set", "task.place_pose.y_m=-0.95"], 2, "cannot reach the place spot"),
    (["run", "--object", "{huge_urdf}"], 2, "too large"),
    (["run", "--object", "{cube_stl}", "--set", "objects.mesh_scale=5"], 2, "too large"),
    # --- bench (argument checks only: no worker starts) ---
    (["bench", "--out", "{file_txt}"], 2, "--out"),
    (["bench", "--out", "{file_txt}/sub"], 2, "not a folder"),
    (["bench", "--trials", "0"], 2, "--trials 0"),
    (["bench", "--first-seed", "-1"], 2, "--first-seed -1"),
    (["bench", "--objects", "no_such_object"], 2, "no_such_object"),
    (["bench", "--objects", ","], 2, "no object named"),
    (["bench", "--objects", "primitives:abc"], 2, "primitives:abc"),
    (["bench", "--objects", "primitives:5-2"], 2, "primitives:5-2"),
    (["bench", "--min-success", "2"], 2, "--min-success"),
    (["bench", "--min-success", "nan"], 2, "--min-success"),
    (["bench", "--resume"], 2, "--resume"),
    (["bench", "--set", "scene.camera.position_m=[0.5,0,-5]"], 2, "scene.camera.position_m"),
    (["bench", "--faults", "wobble"], 2, "no such preset"),
    (["bench", "--task", "clear", "--scenes", "0"], 2, "--scenes 0"),
    (["bench", "--task", "clear", "--count", "11"], 2, "--count 11"),
    (["bench", "--scenes", "5"], 2, "need --task clear"),
    (["bench", "--task", "sort"], 2, "--task"),
    (["bench", "--address", "auto"], 2, "--address needs --backend ray"),
    (["bench", "--backend", "local", "--address", "127.0.0.1:6379"], 2, "--address needs --backend ray"),
    (["bench", "--backend", "ray", "--address", "127.0.0.1:1"], 2, "--address 127.0.0.1:1: no Ray cluster answers"),
    (["bench", "--backend", "ray", "--address", "nowhere"], 2, "expected auto, HOST:PORT"),
    (["bench", "--backend", "ray", "--address", ""], 2, "--address: give auto or HOST:PORT"),
    (["bench", "--backend", "ray", "--address", "[::1]:99999"], 2, "expected auto, HOST:PORT"),
    (["clear", "--count", "1"], 2, "--count 1"),
    (["clear", "--count", "3", "--objects", "pliers,key"], 2, "not both"),
    (["clear", "--objects", "pliers"], 2, "1 objects"),
    (["clear", "--objects", "no_such_object,key"], 2, "no_such_object"),
    (["clear", "--layout", "tower"], 2, "--layout"),
    (["clear", "--seed", "-1"], 2, "--seed -1"),
    (["clear", "--out", "{file_txt}"], 2, "--out"),
    (["clear", "--set", "clear.pick_rule=random"], 2, "clear.pick_rule"),
    (["bench", "--faults", "wobble_m=1"], 2, "unknown fault"),
    (["bench", "--faults", "rgb_noise_sigma=loud"], 2, "not a number"),
    (["bench", "--faults", "rgb_noise_sigma=-3"], 2, "rgb_noise_sigma"),
    (["bench", "--faults", "nudge,nudge"], 2, "given twice"),
    (["bench", "--faults", ""], 2, "at least one condition"),
    (["bench", "--force"], 2, "--force only applies with --resume"),
    (["bench", "--grid", "detector.grade_deg"], 2, "KEY=V1,V2"),
    (["bench", "--grid", "detector.grade_deg=0.01"], 2, "grade_deg"),
    (["bench", "--grid", "detector.nope=1"], 2, "no setting"),
    (["bench", "--grid", "detector.grade_deg=5", "--faults", "nudge"], 2, "give one of them"),
    (["run", "--set", "faults.mass_scale=0"], 2, "faults.mass_scale"),
    (["run", "--set", "faults.exposure_fraction=1.5"], 2, "faults.exposure_fraction"),
    (["run", "--set", "task.max_attempts=0"], 2, "task.max_attempts"),
    (["run", "--set", "perception.table_plane=guess"], 2, "perception.table_plane"),
    (["bench", "--videos", "-1"], 2, "--videos -1"),
    (["bench", "--videos", "two"], 2, "invalid int value"),
    (["bench", "--set", "report.thumbnail_px=8"], 2, "report.thumbnail_px"),
    # --- report ---
    (["report"], 2, "required"),
    (["report", ""], 2, "empty path"),
    (["report", "/nonexistent/bench"], 2, "no such folder"),
    (["report", "{file_txt}"], 2, "is a file"),
    (["report", "{folder}"], 2, "neither a bench folder"),
    (["report", "{bad_run}"], 2, "not a run report"),
    (["report", "{folder}", "--set", "report.gallery_failures_max=-1"], 2, "report.gallery_failures_max"),
    (["report", "{folder}", "--set", "report.video_embed_max_mb=0"], 2, "report.video_embed_max_mb"),
    (["report", "{folder}", "--bogus"], 2, "unrecognized arguments"),
    # --- bench-cycle ---
    (["bench-cycle", "--out", "{tmp}/x.txt"], 2, "--out"),
    (["bench-cycle", "--out", "{folder}"], 2, "is a folder"),
    (["bench-cycle", "--out", "{file_txt}/sub/c.json"], 2, "not a folder"),
    (["bench-cycle", "--trials", "0"], 2, "--trials 0"),
    (["bench-cycle", "--objects", "no_such_object"], 2, "no_such_object"),
    (["bench-cycle", "--baseline-set", "detector.nope=1"], 2, "detector.nope: unknown key"),
    (["bench-cycle", "--compare", "HEAD", "--baseline-set", "detector.A=40"], 2, "give one of them"),
    (["bench-cycle", "--config", "{bomb_yaml}"], 2, "alias"),
]


class _TimeLimit(Exception):
    pass


def _alarm(signum, frame):
    raise _TimeLimit(f"over {TIME_LIMIT_S} s")


@pytest.mark.parametrize(("argv", "code", "fragment"), CASES, ids=[" ".join(c[0])[:60] or "(none)" for c in CASES])
def test_bad_input(argv, code, fragment, files, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    argv = [re.sub(r"\{(\w+)\}", lambda m: files.get(m.group(1), m.group(0)), a) for a in argv]
    previous = signal.signal(signal.SIGALRM, _alarm)
    faulthandler.dump_traceback_later(
        TIME_LIMIT_S + 15, exit=True, file=sys.__stderr__
    )  # a hang in C code: end the process
    signal.alarm(TIME_LIMIT_S)
    try:
        got = main(argv)
    finally:
        signal.alarm(0)
        faulthandler.cancel_dump_traceback_later()
        signal.signal(signal.SIGALRM, previous)
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert "Traceback" not in err
    assert got == code, err
    assert len(lines) == 1, err
    assert fragment in lines[0], err
    assert len(lines[0]) < 400, lines[0]


# --- real processes: what C code prints on file descriptor 1 -------------------------------------------


def _pickdemo(*args: str, timeout: float = 300, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pipeline", *args],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


@pytest.mark.slow
def test_json_stdout_is_one_object_whatever_pybullet_prints(tmp_path):
    """A URDF without <inertial> makes PyBullet warn on fd 1; --json stdout stays one JSON object."""
    urdf = tmp_path / "plate.urdf"
    urdf.write_text(NO_INERTIAL_URDF.format(s=0.05))
    proc = _pickdemo("run", "--object", str(urdf), "--out", str(tmp_path / "logs"), "--json")
    assert proc.returncode in (0, 1), proc.stderr[-2000:]
    report = json.loads(proc.stdout)  # the whole of stdout: exactly one object
    assert isinstance(report, dict) and "success" in report
    assert "Traceback" not in proc.stderr
    assert "No inertial data" in proc.stderr  # PyBullet did print its warning: on stderr


def test_bad_input_in_a_real_process_is_one_line(tmp_path):
    """The same contract when PyBullet is loaded and C code owns the descriptors."""
    proc = _pickdemo("run", "--set", "scene.camera.position_m=[0.5,0,-5]", "--json", timeout=120)
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "scene.camera.position_m" in lines[0], proc.stderr


def test_video_temporary_file_is_removed_on_interrupt(tmp_path, settings):
    """An encoding interrupted (KeyboardInterrupt between frames) leaves no .video.tmp.mp4 behind."""
    from pipeline.sim.video import VideoRecorder

    recorder = VideoRecorder(settings.video, settings.scene.physics_hz)
    frame = np.zeros((settings.video.height, settings.video.width, 3), np.uint8)

    def frames():
        yield frame
        yield frame
        raise KeyboardInterrupt

    recorder.frames = frames()  # type: ignore[assignment]
    with pytest.raises(KeyboardInterrupt):
        recorder.write(tmp_path / "video.mp4")
    assert os.listdir(tmp_path) == []
