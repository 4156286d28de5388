"""report.html of a run folder: the pictures it holds, its key figures, its attempts and its video."""

from __future__ import annotations

import html
import re

import cv2
import numpy as np

from pipeline.runs.pages.run_page import run_page, write_run_page

from ..report_data import clear, pick


def _folder(tmp_path, names):
    for n in names:
        if n.endswith(".svg"):
            (tmp_path / n).write_text('<svg xmlns="http://www.w3.org/2000/svg" width="12" height="10"/>')
        else:
            cv2.imwrite(str(tmp_path / n), np.full((10, 12, 3), 128, np.uint8))
    return tmp_path


def test_pictures_in_order_with_attempts_after_the_grasp(tmp_path):
    folder = _folder(
        tmp_path, ["trajectory.svg", "camera.png", "grasp.png", "attempt_2.png", "attempt_1.png", "attempt_10.png"]
    )
    report = pick("pliers", 7, ok=True, first=False) | {"faults": ["nudge"]}
    page = run_page(folder, report, 16)
    alts = [
        html.unescape(a) for a in re.findall(r'<img src="data:image/(?:png|svg\+xml);base64,[^"]+" alt="([^"]+)"', page)
    ]
    assert alts[0] == "what the camera saw" and alts[-1].startswith("joint position")
    assert [a for a in alts if a.startswith("attempt")] == [
        "attempt 1's detection",
        "attempt 2's detection",
        "attempt 10's detection",
    ]
    assert "SUCCESS" in page and "Attempts" in page and "nudge" in page and "<video" not in page


def test_a_failed_run_and_its_embedded_video(tmp_path):
    (tmp_path / "video.mp4").write_bytes(b"\x00\x00\x00\x18ftypmp42")
    page = run_page(tmp_path, pick("pliers", 1, ok=False, reason="object not lifted"), 16)
    assert "FAILED: object not lifted" in page
    assert '<source src="data:video/mp4;base64,' in page
    linked = run_page(tmp_path, pick("pliers", 1), 1e-9)
    assert '<source src="video.mp4"' in linked


def test_clearing_run_page(tmp_path):
    folder = _folder(tmp_path, ["picks.png"])
    path = write_run_page(folder, clear(3, cleared=2), 16)
    page = html.unescape(path.read_text())
    assert "Picks" in page and "2 of 3" in page and "every pick's detection" in page
    assert page.count('<tr class="fail">') == 1  # the third pick
    assert sorted(p.name for p in tmp_path.iterdir()) == ["picks.png", "report.html"]
