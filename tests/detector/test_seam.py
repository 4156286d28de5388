"""The detector seam: the three spellings of a detector, what it may return, and a detector that
raises, overruns or returns NaN recorded as its trial's failure."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np
import pytest

from pipeline.detector import baselines
from pipeline.detector.seam import (
    PAPER,
    DetectorFailure,
    DetectorView,
    Grasp,
    checked,
    detector_file,
    load_detector,
    names,
    run_detector,
)
from pipeline.errors import InputError

USER_DETECTOR = """
import numpy as np

def centroid(rgb, depth_m, mask):
    v, u = np.nonzero(mask)
    return [(float(u.mean()), float(v.mean()), 30.0, 0.05, 1.0)] if len(u) else []

def boom(rgb, depth_m, mask):
    raise RuntimeError("model weights missing")

def nan(rgb, depth_m, mask):
    return [(float("nan"), 10.0, 0.0, 0.05, 1.0)]

def slow(rgb, depth_m, mask):
    while True:
        sum(range(1000))

not_callable = 3
"""


@pytest.fixture(scope="module")
def user_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("outside_the_checkout") / "my_detector.py"
    path.write_text(USER_DETECTOR)
    return path


def _view(shape=(60, 80)) -> DetectorView:
    h, w = shape
    mask = np.zeros(shape, dtype=bool)
    mask[20:30, 10:50] = True
    K = np.array([[500.0, 0.0, w / 2 - 0.5], [0.0, 500.0, h / 2 - 0.5], [0.0, 0.0, 1.0]])
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[2, 3] = 0.5
    return DetectorView(
        rgb=np.zeros((h, w, 3), np.uint8),
        depth_m=np.full(shape, 0.5, np.float32),
        mask=mask,
        K=K,
        T_world_cam=T,
        table_z=0.0,
        max_opening_m=0.08,
        finger_width_m=0.02,
        finger_thickness_m=0.01,
    )


def test_the_three_spellings_load_a_detector(user_file: Path) -> None:
    assert load_detector(PAPER) is None  # the cell's own path
    assert load_detector("pca") is baselines.pca and load_detector("antipodal") is baselines.antipodal
    assert names()[:3] == ["paper", "pca", "antipodal"]
    module = load_detector("tests.detector.seam_fixture:centre")
    assert module is not None and module.__name__ == "centre"
    from_file = load_detector(f"{user_file}:centroid")
    assert from_file is not None and from_file.__name__ == "centroid"
    assert load_detector(f"{user_file}:centroid") is from_file  # imported once per process
    assert detector_file(f"{user_file}:centroid") == user_file and detector_file("pca") is None


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("nope", "unknown detector 'nope': one of paper, pca, antipodal"),
        ("no_such_module_xyz:fn", "cannot be imported: ModuleNotFoundError"),
        ("/no/such/file.py:fn", "detector file not found: /no/such/file.py"),
        ("tests.detector.seam_fixture:missing", "has no 'missing'"),
        (":fn", "expected module:callable"),
    ],
)
def test_a_detector_that_cannot_be_loaded_is_one_line(spec: str, message: str) -> None:
    with pytest.raises(InputError, match=message) as err:
        load_detector(spec)
    assert "\n" not in str(err.value)


def test_a_name_that_is_not_callable_is_refused(user_file: Path) -> None:
    with pytest.raises(InputError, match="'not_callable' is not callable"):
        load_detector(f"{user_file}:not_callable")


def test_the_user_callable_gets_plain_arrays_and_its_grasps_come_back_best_first(user_file: Path) -> None:
    view = _view()
    grasps, elapsed = run_detector(load_detector(f"{user_file}:centroid"), view, 5.0, 1000)
    assert grasps == [Grasp(29.5, 24.5, 30.0, 0.05, 1.0)] and elapsed >= 0.0
    rows = [(1, 1, 190.0, 0.2, 0.1), (2, 2, -10.0, 0.03, 0.9)]
    got = checked(rows, (60, 80), 0.08, 1000)
    assert [g.score for g in got] == [0.9, 0.1]
    assert got[0].angle_deg == pytest.approx(170.0) and got[1].angle_deg == pytest.approx(10.0)  # modulo 180
    assert got[1].opening_m == 0.08  # more than the gripper opens: clipped
    assert checked([], (60, 80), 0.08, 1000) == [] and checked(np.zeros((0, 5)), (60, 80), 0.08, 1000) == []
    assert checked((3, 4, 0, 0.05, 1), (60, 80), 0.08, 1000)[0].u == 3.0  # one row alone


@pytest.mark.parametrize(
    ("returned", "reason"),
    [
        (None, "returned None"),
        ("grasp", "not rows of u, v, angle_deg, opening_m, score"),
        ([(1, 2, 3)], "shape (1, 3)"),
        ([(1, 2, 0, float("inf"), 1)], "grasp 0: opening_m not finite"),
        ([(1, 2, 0, 0.05, 1), (90, 2, 0, 0.05, 1)], "grasp 1: centre (90.0, 2.0) outside the 80 x 60 image"),
        ([(1, 2, 0, -0.01, 1)], "opening -0.01 m is not above 0"),
    ],
)
def test_garbage_is_a_failure_with_its_reason(returned, reason: str) -> None:
    with pytest.raises(DetectorFailure, match=reason.replace("(", r"\(").replace(")", r"\)")):
        checked(returned, (60, 80), 0.08, 1000)


def test_a_raising_detector_is_a_failure_naming_the_exception(user_file: Path) -> None:
    with pytest.raises(DetectorFailure, match="raised RuntimeError: model weights missing"):
        run_detector(load_detector(f"{user_file}:boom"), _view(), 5.0, 1000)


@pytest.mark.parametrize(
    ("raised", "reason"),
    [(SystemExit(0), "raised SystemExit: 0"), (KeyboardInterrupt(), "raised KeyboardInterrupt")],
)
def test_a_detector_that_exits_fails_its_attempt_and_not_the_program(raised, reason: str) -> None:
    def leaves(rgb, depth_m, mask):
        raise raised

    with pytest.raises(DetectorFailure, match=reason):
        run_detector(leaves, _view(), 5.0, 1000)


def test_a_detectors_flood_of_grasps_is_cut_to_the_best_before_any_is_checked() -> None:
    rng = np.random.default_rng(0)
    rows = np.column_stack(
        [
            rng.uniform(0, 79, 10**6),
            rng.uniform(0, 59, 10**6),
            np.zeros(10**6),
            np.full(10**6, 0.05),
            rng.uniform(0, 1, 10**6),
        ]
    )
    rows[123_456, 4] = 2.0  # the best
    got = checked(rows, (60, 80), 0.08, 50)
    assert len(got) == 50 and got[0].score == 2.0 and got[0].u == pytest.approx(rows[123_456, 0])
    assert [g.score for g in got] == sorted((g.score for g in got), reverse=True)
    with pytest.raises(DetectorFailure, match="too large for a float"):
        checked([(1, 2, 0, 0.05, 10**400)], (60, 80), 0.08, 50)


def test_a_detector_returning_nan_is_a_failure(user_file: Path) -> None:
    with pytest.raises(DetectorFailure, match="grasp 0: u not finite"):
        run_detector(load_detector(f"{user_file}:nan"), _view(), 5.0, 1000)


def test_a_slow_detector_is_stopped_at_its_deadline_in_the_main_thread(user_file: Path) -> None:
    with pytest.raises(DetectorFailure, match=r"took more than 0.3 s"):
        run_detector(load_detector(f"{user_file}:slow"), _view(), 0.3, 1000)
    # The alarm is off again: a later long computation is not interrupted.
    time.sleep(0.4)


def test_a_slow_detector_off_the_main_thread_is_left_behind_at_its_deadline() -> None:
    def sleepy(rgb, depth_m, mask):
        time.sleep(1.0)
        return []

    out: dict[str, str] = {}

    def worker() -> None:
        try:
            run_detector(sleepy, _view(), 0.2, 1000)
        except DetectorFailure as exc:
            out["reason"] = str(exc)

    thread = threading.Thread(target=worker)
    thread.start()
    thread.join(5.0)
    assert out["reason"] == "took more than 0.2 s" and not thread.is_alive()


def test_a_callers_own_alarm_survives_the_detectors_deadline(user_file: Path) -> None:
    import signal

    fired: list[int] = []
    previous = signal.signal(signal.SIGALRM, lambda signum, frame: fired.append(signum))
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.6)
        run_detector(load_detector(f"{user_file}:centroid"), _view(), 5.0, 1000)
        assert signal.getitimer(signal.ITIMER_REAL)[0] > 0  # still armed
        time.sleep(0.8)
        assert fired == [signal.SIGALRM]
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)
