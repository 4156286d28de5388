"""``pickdemo report DIR`` on folders someone tampered with: pages embed only the folder's own regular
files, every JSON file is read bounded and typed, and nothing hangs, leaks or gives a traceback."""

from __future__ import annotations

import base64
import json
import os
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from pipeline.cli import main
from pipeline.errors import InputError
from pipeline.input_files import MB, FolderFiles, read_bytes, read_json_file, read_json_object
from pipeline.runs.trial import trial_of

from .report_data import pick

REPO = Path(__file__).resolve().parents[2]
SECRET = b"root:x:0:0:SECRET-OF-THE-MACHINE:/root:/bin/bash\n"
TIMEOUT_S = 120
"""A subprocess that takes longer hangs (a FIFO opened for reading waits for a writer forever)."""


def _png(path: Path) -> None:
    cv2.imwrite(str(path), np.full((8, 8, 3), 90, np.uint8))


def _secret(tmp_path: Path) -> Path:
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    (outside / "passwd").write_bytes(SECRET)
    return outside / "passwd"


def _leaks(page: str) -> bool:
    return "SECRET-OF-THE-MACHINE" in page or base64.b64encode(SECRET).decode() in page


def _report(folder: Path, *extra: str, timeout: float = TIMEOUT_S) -> subprocess.CompletedProcess:
    """``python -m pipeline report DIR`` of this checkout, in a subprocess with a deadline."""
    return subprocess.run(
        [sys.executable, "-m", "pipeline", "report", str(folder), *extra],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=os.environ | {"PYTHONPATH": str(REPO)},
    )


def _run_folder(tmp_path: Path, report: dict | None = None) -> Path:
    folder = tmp_path / "run"
    folder.mkdir()
    (folder / "report.json").write_text(json.dumps(report or pick("pliers", 3)))
    return folder


def _bench_folder(tmp_path: Path, n: int = 3) -> tuple[Path, list[str]]:
    """A bench folder of ``n`` finished pick trials (their files as a bench writes them)."""
    out = tmp_path / "bench"
    (out / "trials").mkdir(parents=True)
    keys = []
    for seed in range(n):
        report = pick("pliers", seed)
        key = trial_of(report).key
        (out / "trials" / f"{key}.json").write_text(json.dumps(report))
        _png(out / "trials" / f"{key}.png")
        keys.append(key)
    return out, keys


# --- the reading helper -----------------------------------------------------------------------------


def test_read_json_file_takes_a_regular_file_within_the_cap(tmp_path):
    path = tmp_path / "a.json"
    path.write_text('{"a": [1, 2.5, "x"]}')
    assert read_json_file(path, 1) == {"a": [1, 2.5, "x"]}
    assert read_json_object(path, None) == {"a": [1, 2.5, "x"]}
    assert read_bytes(path, 1) == path.read_bytes()


@pytest.mark.parametrize(
    ("make", "needle"),
    [
        (lambda p: os.mkfifo(p), "a FIFO, not a regular file"),
        (lambda p: p.mkdir(), "a folder, not a regular file"),
        (lambda p: p.symlink_to("/dev/zero"), "a character device, not a regular file"),
        (lambda p: p.write_bytes(b"") or os.truncate(p, 2 * MB), "2.0 MB, larger than the limit of 1 MB"),
        (lambda p: p.write_bytes(b'{"a": "\xff"}'), "not UTF-8 text (byte 7)"),
        (lambda p: p.write_text('{"a": '), "not valid JSON (Expecting value, line 1 column 7)"),
        (lambda p: p.write_text("[" * 100_000), "nested too deeply"),
        (lambda p: p.write_text("[1]"), "not a JSON object (a list)"),
        (lambda p: None, "not found"),
    ],
    ids=["fifo", "folder", "dev-zero", "too-large", "not-utf8", "truncated", "deep", "a-list", "missing"],
)
def test_read_json_object_refuses_in_one_line(tmp_path, make, needle):
    path = tmp_path / "summary.json"
    make(path)
    with pytest.raises(InputError) as exc:
        read_json_object(path, 1, "summary")
    message = str(exc.value)
    assert message.startswith(f"summary {path}: ") and needle in message and "\n" not in message


def test_folder_files_take_only_regular_files_inside_the_folder(tmp_path):
    folder = tmp_path / "run"
    (folder / "pictures").mkdir(parents=True)
    _png(folder / "pictures" / "real.png")
    (folder / "inside.png").symlink_to(folder / "pictures" / "real.png")  # a link that stays inside: taken
    (folder / "out.png").symlink_to(_secret(tmp_path))
    (folder / "up.png").symlink_to("../elsewhere/passwd")
    (folder / "broken.png").symlink_to(folder / "nothing")
    os.mkfifo(folder / "fifo.png")
    (folder / "dir.png").mkdir()
    (folder / "big.png").write_bytes(b"\0" * (MB // 4))
    files = FolderFiles(folder, max_mb=0.1)
    assert files.read("inside.png") == (folder / "pictures" / "real.png").read_bytes()
    assert files.read("absent.png") is None
    for name in ("out.png", "up.png", "broken.png", "fifo.png", "dir.png", "big.png", "../elsewhere/passwd"):
        assert files.read(name) is None, name
    assert files.skipped == [
        "out.png (a link out of the folder)",
        "up.png (a link out of the folder)",
        "broken.png (a broken link)",
        "fifo.png (a FIFO)",
        "dir.png (a folder)",
        "big.png (0.2 MB, larger than the limit of 0.1 MB)",
        "../elsewhere/passwd (a link out of the folder)",
    ]
    notice = files.notice(shown=2)
    assert notice is not None and "left out 7 file(s)" in notice and "and 5 more" in notice and "\n" not in notice


# --- run folders -------------------------------------------------------------------------------------


def test_a_picture_linked_out_of_a_run_folder_is_not_embedded(tmp_path):
    folder = _run_folder(tmp_path)
    (folder / "camera.png").symlink_to(_secret(tmp_path))
    (folder / "trajectory.svg").symlink_to("/etc/passwd")
    _png(folder / "grasp.png")
    done = _report(folder, "--json")
    assert done.returncode == 0, done.stderr
    page = (folder / "report.html").read_text()
    assert not _leaks(page) and "root:x:0:0" not in page
    assert page.count("<img") == 1 and "grasp.png" in page  # its own picture is still there
    notices = [line for line in done.stderr.splitlines() if "left out" in line]
    assert len(notices) == 1 and "camera.png (a link out of the folder)" in notices[0]
    assert "trajectory.svg (a link out of the folder)" in notices[0]
    assert json.loads(done.stdout)["files_left_out"] == [
        "camera.png (a link out of the folder)",
        "trajectory.svg (a link out of the folder)",
    ]


def test_a_fifo_or_device_named_like_a_picture_or_video_is_skipped_not_read(tmp_path):
    folder = _run_folder(tmp_path)
    os.mkfifo(folder / "camera.png")
    os.mkfifo(folder / "video.mp4")
    (folder / "binary.png").mkdir()
    done = _report(folder)
    assert done.returncode == 0, done.stderr
    page = (folder / "report.html").read_text()
    assert "<img" not in page and "<video" not in page
    assert "camera.png (a FIFO)" in done.stderr and "video.mp4 (a FIFO)" in done.stderr
    assert "binary.png (a folder)" in done.stderr


@pytest.mark.parametrize(
    ("edit", "needle"),
    [
        ({"robot": "x"}, "robot: input should be a valid dictionary, got 'x'"),
        ({"timings_s": {"setup": "x"}}, "timings_s.setup: input should be a valid number, got 'x'"),
        ({"attempts": [{"timings_s": []}]}, "attempts.0.timings_s: input should be a valid dictionary"),
        ({"faults": "nudge"}, "faults: input should be a valid list"),
        ({"seed": True}, "seed: input should be a valid integer, got True"),
        ({"score": {"release": 3}}, "score.release: input should be a valid dictionary"),
    ],
    ids=["robot", "timing", "attempt", "faults", "seed", "release"],
)
def test_a_run_report_with_a_wrong_type_is_one_line_and_exit_2(tmp_path, capsys, edit, needle):
    folder = _run_folder(tmp_path, pick("pliers", 3) | edit)
    assert main(["report", str(folder)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err and "report.json" in err and "Traceback" not in err
    assert not (folder / "report.html").exists()


def test_a_clear_run_report_and_a_calibration_report_are_checked_by_their_own_types(tmp_path, capsys):
    from .report_data import clear

    folder = _run_folder(tmp_path, clear(2) | {"picks": [{"timings_s": {"execute": "slow"}}]})
    assert main(["report", str(folder)]) == 2
    assert "picks.0.timings_s.execute: input should be a valid number" in capsys.readouterr().err
    calibration = {"passed": True, "failures": [], "limits": {"touch_max_mm": "2"}, "touch_max_mm": 1.0}
    (folder / "report.json").write_text(json.dumps(calibration))
    assert main(["report", str(folder)]) == 2
    assert "limits.touch_max_mm: input should be a valid number, got '2'" in capsys.readouterr().err


@pytest.mark.parametrize("kind", ["fifo", "dev-zero", "link-out", "large"])
def test_a_report_json_that_is_no_regular_file_of_the_folder_is_exit_2_without_a_hang(tmp_path, kind):
    folder = tmp_path / "run"
    folder.mkdir()
    report = folder / "report.json"
    if kind == "fifo":
        os.mkfifo(report)
    elif kind == "dev-zero":
        report.symlink_to("/dev/zero")
    elif kind == "link-out":
        secret = _secret(tmp_path)
        secret.write_text(json.dumps(pick("pliers", 3) | {"object": "SECRET-OF-THE-MACHINE"}))
        report.symlink_to(secret)
    else:
        with report.open("wb") as f:
            f.truncate(3 * MB)  # sparse: 3 MB of zeros, over the 1 MB cap below
    done = _report(folder, "--set", "report.max_json_mb=1")
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "report.json" in lines[0] and "Traceback" not in done.stderr
    expected = {
        "fifo": "a FIFO",
        "dev-zero": "a link out of the folder",
        "link-out": "a link out of the folder",
        "large": "larger than the limit of 1 MB",
    }[kind]
    assert expected in lines[0]
    assert not (folder / "report.html").exists()


# --- bench folders -----------------------------------------------------------------------------------


def test_a_fifo_trial_file_does_not_hang_report_and_is_named(tmp_path):
    out, keys = _bench_folder(tmp_path)
    os.mkfifo(out / "trials" / "x_1.json")
    done = _report(out, "--json", timeout=TIMEOUT_S)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["trials"] == len(keys) and result["skipped"] == ["x_1.json"]
    assert "x_1.json (a FIFO)" in done.stderr


def test_bench_pictures_summary_and_trial_files_out_of_the_folder_are_left_out(tmp_path):
    out, keys = _bench_folder(tmp_path)
    secret = _secret(tmp_path)
    picture = out / "trials" / f"{keys[0]}.png"
    picture.unlink()
    picture.symlink_to(secret)
    elsewhere = secret.parent / "trial.json"
    elsewhere.write_text(json.dumps(pick("SECRET-OF-THE-MACHINE", 7)))
    (out / "trials" / f"{trial_of(pick('SECRET-OF-THE-MACHINE', 7)).key}.json").symlink_to(elsewhere)
    (out / "summary.json").symlink_to("/dev/zero")
    done = _report(out, "--json")
    assert done.returncode == 0, done.stderr
    page = (out / "report.html").read_text()
    assert not _leaks(page) and "SECRET-OF-THE-MACHINE" not in (out / "trials.csv").read_text()
    assert page.count('<img src="data:image/png') == len(keys) - 1  # the other trials' pictures stay
    result = json.loads(done.stdout)
    assert result["trials"] == len(keys)
    assert result["files_left_out"] == [f"trials/{keys[0]}.png (a link out of the folder)"]
    err = done.stderr
    assert "summary.json: a link out of the folder; the page is built without it" in err
    assert "(a link out of the folder)" in err and "Traceback" not in err


def test_a_summary_json_that_is_a_fifo_or_of_wrong_types_is_said_and_left_out(tmp_path, capsys):
    out, keys = _bench_folder(tmp_path)
    os.mkfifo(out / "summary.json")
    done = _report(out)
    assert done.returncode == 0 and "summary.json: a FIFO" in done.stderr
    (out / "summary.json").unlink()
    (out / "summary.json").write_text(
        json.dumps({"throughput": {"per_minute": 3.0, "trials_run": 3, "workers": 1, "wall_s": "x"}})
    )
    assert main(["report", str(out)]) == 0
    err = capsys.readouterr().err
    assert "throughput.wall_s: input should be a valid number, got 'x'" in err and "built without it" in err
    (out / "summary.json").write_text(json.dumps({"trials_planned": 9, "interrupted": True}))
    assert main(["report", str(out)]) == 0
    page = (out / "report.html").read_text()
    assert f"{len(keys)} trials of 9 planned" in page and "INTERRUPTED" in page


def test_trial_files_of_wrong_types_are_left_out_with_the_field_named(tmp_path, capsys):
    out, keys = _bench_folder(tmp_path)
    bad = pick("pliers", 1) | {"robot": "x"}
    (out / "trials" / f"{keys[1]}.json").write_text(json.dumps(bad))
    worse = pick("pliers", 2)
    worse["timings_s"]["setup"] = "x"
    (out / "trials" / f"{keys[2]}.json").write_text(json.dumps(worse))
    (out / "trials" / "huge.json").write_bytes(b" " * (2 * MB))
    assert main(["report", str(out), "--set", "report.max_json_mb=1"]) == 0
    err = capsys.readouterr().err
    line = next(line for line in err.splitlines() if "trial file(s)" in line)
    assert "left out 3" in line
    assert f"{keys[1]}.json (robot: input should be a valid dictionary, got 'x')" in line
    assert f"{keys[2]}.json (timings_s.setup: input should be a valid number, got 'x')" in line
    assert "huge.json (2.0 MB, larger than the limit of 1 MB)" in line
    assert (out / "report.html").read_text().count('id="t-') == 1


def test_a_trial_file_written_before_reports_had_a_kind_is_still_taken(tmp_path, capsys):
    out, keys = _bench_folder(tmp_path, n=1)
    legacy = pick("pliers", 0)
    del legacy["kind"], legacy["condition"]
    (out / "trials" / f"{keys[0]}.json").write_text(json.dumps(legacy))
    assert main(["report", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["trials"] == 1


def test_a_video_record_that_is_a_fifo_does_not_hang_and_the_video_stays(tmp_path):
    out, keys = _bench_folder(tmp_path, n=1)
    (out / "videos").mkdir()
    (out / "videos" / f"{keys[0]}.mp4").write_bytes(b"\x00\x00\x00\x18ftypmp42")
    os.mkfifo(out / "videos" / f"{keys[0]}.json")
    os.mkfifo(out / "videos" / f"{keys[0]}_poster.png")
    done = _report(out)
    assert done.returncode == 0, done.stderr
    assert '<source src="data:video/mp4;base64,' in (out / "report.html").read_text()
    assert f"videos/{keys[0]}.json (a FIFO)" in done.stderr and f"videos/{keys[0]}_poster.png (a FIFO)" in done.stderr


def test_a_copy_of_a_trial_file_counts_once_and_an_older_name_is_kept(tmp_path, capsys):
    out, keys = _bench_folder(tmp_path, n=2)
    (out / "trials" / "copy_of_first.json").write_text((out / "trials" / f"{keys[0]}.json").read_text())
    older = out / "trials" / "pliers.urdf_1.json"  # a name from before the trial keys changed
    (out / "trials" / f"{keys[1]}.json").rename(older)
    (out / "trials" / f"{keys[1]}.png").rename(older.with_suffix(".png"))
    assert main(["report", str(out), "--json"]) == 0
    done = json.loads(capsys.readouterr().out)
    assert done["trials"] == 2 and done["skipped"] == ["copy_of_first.json"]
    page = (out / "report.html").read_text()
    assert 'id="t-pliers.urdf_1"' in page and page.count('<img src="data:image/png') == 2
