"""trials.csv and the trial table's rows: one flat row per trial, loadable by a csv reader."""

from __future__ import annotations

import csv
import io

from pipeline.runs.trials_table import CLEAR_COLUMNS, PICK_COLUMNS, csv_text, reason_kind, trial_rows, write_csv

from .report_data import clear, errored, key, pick


def _items(reports):
    return [(key(r), r) for r in reports]


def test_every_trial_is_a_row_with_flat_columns():
    reports = [pick("a", 0), pick("a", 1, ok=False, reason="placed 57 mm from the target"), errored("b", 0)]
    columns, rows = trial_rows(_items(reports))
    assert columns[: len(PICK_COLUMNS)] == list(PICK_COLUMNS)
    assert [c for c in columns if c.endswith("_ms")] == [
        "capture_ms",
        "perceive_ms",
        "detect_ms",
        "plan_ms",
        "execute_ms",
        "total_wall_ms",
    ]
    assert [r["key"] for r in rows] == ["a_0", "a_1", "b_0"]
    assert rows[1]["failure_kind"] == "placed # mm from the target" and rows[0]["failure_kind"] is None
    assert rows[1]["attempts"] == 1 and rows[0]["n_candidates"] == 100
    assert rows[2]["success"] is False and rows[2]["n_candidates"] is None and rows[2]["capture_ms"] is None
    assert rows[2]["total_wall_ms"] == 100.0  # 0.1 s
    assert all(not isinstance(v, dict | list) for r in rows for v in r.values())  # flat


def test_csv_loads_back_one_row_per_trial():
    reports = [pick("a", s, ok=s % 3 != 0, condition="x=1") for s in range(7)] + [errored("b", 9)]
    columns, rows = trial_rows(_items(reports))
    text = csv_text(columns, rows)
    back = list(csv.DictReader(io.StringIO(text)))
    assert len(back) == len(reports)
    assert list(back[0]) == columns
    assert [b["success"] for b in back] == [str(r["success"]) for r in reports]
    assert back[-1]["failure_reason"] == "error: RuntimeError: boom" and back[-1]["capture_ms"] == ""
    assert float(back[1]["execute_ms"]) == 510.0


def test_clearing_scenes_get_their_own_columns():
    columns, rows = trial_rows(
        _items([clear(0), clear(1, cleared=1), errored("clear:pile:catalog:3", 2, kind="clear")])
    )
    assert columns[: len(CLEAR_COLUMNS)] == list(CLEAR_COLUMNS)
    assert rows[0]["objects"] == "o0;o1;o2" and rows[0]["success"] is True
    assert (rows[1]["n_cleared"], rows[1]["successful_picks"], rows[1]["attempts"]) == (1, 1, 3)
    assert rows[2]["success"] is False and rows[2]["n_objects"] is None


def test_write_csv_is_atomic(tmp_path):
    columns, rows = trial_rows(_items([pick("a", 0)]))
    path = write_csv(tmp_path / "trials.csv", columns, rows)
    assert path.read_text().splitlines()[0].startswith("key,condition,object")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trials.csv"]


def test_reason_kind():
    assert reason_kind("placed 5 mm from the target") == reason_kind("placed 1234 mm from the target")
    assert reason_kind(None) == "unknown"
