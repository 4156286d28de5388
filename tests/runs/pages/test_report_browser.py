"""report.html in a real browser: Chromium (Debian's /usr/bin/chromium) driven by Playwright opens
a real bench's page and a run's page from disk and checks what a person would see: no console or
page errors, one table row per trial, every picture decoded, the H.264 video playable.

Playwright's own browser download is not reachable here, so the system Chromium is launched; ``make
test`` (what .ci/run runs) installs it when it is missing. Without it these tests fail, they do not skip.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",  # the tests run as root
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]
H264 = 'video/mp4; codecs="avc1.42E01E"'
REPO = Path(__file__).resolve().parents[3]
BENCH_OBJECTS, BENCH_SEEDS = ("pliers", "scalpel"), 2

pytestmark = pytest.mark.slow


def _pickdemo(*args: str) -> subprocess.CompletedProcess:
    proc = subprocess.run(
        [sys.executable, "-m", "pipeline", *args], cwd=REPO, capture_output=True, text=True, timeout=600
    )
    assert proc.returncode in (0, 1), proc.stderr[-3000:]
    return proc


@pytest.fixture(scope="module")
def browser():
    if not CHROMIUM.is_file():
        pytest.fail(
            f"{CHROMIUM} is missing: install Debian's chromium (make test installs it: apt-get install chromium)"
        )
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.fail("playwright is missing: pip install -e '.[dev]' installs it")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), headless=True, args=CHROMIUM_ARGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def bench_dir(tmp_path_factory) -> Path:
    """A tiny real bench (2 objects x 2 seeds, 2 workers) with one re-run video."""
    out = tmp_path_factory.mktemp("browser") / "bench"
    _pickdemo(
        "bench", "--objects", ",".join(BENCH_OBJECTS), "--trials", str(BENCH_SEEDS), "--workers", "2",
        "--out", str(out), "--videos", "1",
    )  # fmt: skip
    return out


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    """A real pickdemo run folder with its video."""
    parent = tmp_path_factory.mktemp("browser_run")
    _pickdemo("run", "--object", "scissors_open", "--seed", "1", "--video", "--out", str(parent))
    (folder,) = parent.iterdir()
    return folder


def _open(browser, page_path: Path):
    """The page loaded from disk, with the console errors and page errors seen while loading."""
    page = browser.new_page()
    errors: list[str] = []
    page.on("console", lambda m: errors.append(f"console: {m.text}") if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: errors.append(f"request failed: {r.url[:80]}"))
    page.goto(page_path.resolve().as_uri(), wait_until="load")
    return page, errors


IMAGES = "() => Array.from(document.images).map(i => [i.alt, i.complete, i.naturalWidth])"
VIDEO = """async (type) => {
  const v = document.querySelector('video');
  if (!v) return null;
  const can = v.canPlayType(type);
  if (v.readyState < 1) {
    await new Promise((resolve, reject) => {
      v.addEventListener('loadedmetadata', resolve, {once: true});
      v.addEventListener('error', () => reject(new Error('video error ' + (v.error && v.error.code))), {once: true});
      v.load();
      setTimeout(() => reject(new Error('no loadedmetadata in 20 s')), 20000);
    });
  }
  return {readyState: v.readyState, duration: v.duration, width: v.videoWidth, can: can};
}"""


def _check_pictures_and_video(page) -> None:
    images = page.evaluate(IMAGES)
    assert images, "no <img> on the page"
    assert all(complete and width > 0 for _, complete, width in images), [i for i in images if not i[2]]
    video = page.evaluate(VIDEO, H264)
    assert video is not None, "no <video> on the page"
    assert video["can"] in ("probably", "maybe"), video
    assert video["readyState"] >= 1 and video["duration"] > 0 and video["width"] > 0, video


def test_bench_report_in_chromium(browser, bench_dir):
    page, errors = _open(browser, bench_dir / "report.html")
    try:
        rows = page.evaluate("() => document.querySelectorAll('#trials tbody tr').length")
        assert rows == len(BENCH_OBJECTS) * BENCH_SEEDS
        _check_pictures_and_video(page)
        tiles = page.evaluate("() => document.querySelectorAll('.gallery .tile img').length")
        assert tiles == len(BENCH_OBJECTS) * BENCH_SEEDS  # every trial has its overlay (under the caps)
        assert page.evaluate("() => document.querySelectorAll('#objects img').length") == 1
        # four trials: the stage times are a table, without a box plot (STAGE_CHART_MIN_SAMPLES)
        assert page.evaluate("() => document.querySelectorAll('#stages img').length") == 0
        assert page.evaluate("() => document.querySelectorAll('#stages table').length") == 1
    finally:
        page.close()
    assert errors == []


def test_bench_video_rerun_reproduces_the_trial(bench_dir):
    (record,) = sorted((bench_dir / "videos").glob("*.json"))
    rerun = json.loads(record.read_text())
    trial = json.loads((bench_dir / "trials" / record.name).read_text())
    assert rerun["success"] == trial["success"] == rerun["recorded_success"]
    assert rerun["failure_reason"] == trial["failure_reason"]
    if trial["score"] is not None:  # the same cycle, number for number
        assert rerun["place_error_mm"] == pytest.approx(trial["score"]["place_error_mm"], abs=1e-9)
    rows = (bench_dir / "trials.csv").read_text().splitlines()
    assert len(rows) == 1 + len(BENCH_OBJECTS) * BENCH_SEEDS
    assert len(list((bench_dir / "trials").glob("*.png"))) == len(BENCH_OBJECTS) * BENCH_SEEDS


def test_run_report_in_chromium(browser, run_dir):
    page, errors = _open(browser, run_dir / "report.html")
    try:
        _check_pictures_and_video(page)
        alts = page.evaluate("() => Array.from(document.images).map(i => i.alt)")
        assert len(alts) >= 4  # camera, binary, grasp, trajectory (and any attempts)
    finally:
        page.close()
    assert errors == []


def test_chromium_is_the_one_make_test_installs():
    """``make test`` (which .ci/run calls) installs Debian's chromium before the suite when it is missing."""
    done = subprocess.run(["make", "-n", "test"], cwd=REPO, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert "apt-get install -y -qq chromium" in done.stdout
    assert shutil.which("chromium") is not None or CHROMIUM.is_file()
