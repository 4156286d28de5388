"""Property tests (hypothesis): any text survives a CSV cell exactly and never starts a formula; any
JSON in a run report's or a trial file's fields gives ``pickdemo report`` exit 0 or 2, never a
traceback. The budget is fixed (:data:`EXAMPLES` per test, no deadline) so CI time stays bounded."""

from __future__ import annotations

import csv
import io
import json

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from pipeline.cli import main  # noqa: E402
from pipeline.csv_cells import FORMULA_STARTS, safe_cell, unescape_cell  # noqa: E402
from pipeline.runs.trial import trial_of  # noqa: E402

from .report_data import clear, pick  # noqa: E402

EXAMPLES = 60
"""Examples per property test (each a report page built in-process: a few ms)."""
BUDGET = settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    derandomize=True,
)

json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**30), max_value=10**30)
    | st.sampled_from([10**400, -(10**400), 2**63, 2**1024])
    | st.floats()
    | st.text(max_size=12),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=12,
)
"""Any JSON value, small."""

PICK_FIELDS = ["robot", "timings_s", "attempts", "score", "grasp", "limits", "faults", "object_physics", "seed"]
CLEAR_FIELDS = ["picks", "objects", "knocked_off", "n_cleared", "grasp_success_rate", "percent_cleared"]
NESTED = [
    ("score", "release"),
    ("score", "place_turn"),
    ("score", "unwanted_contacts"),
    ("grasp", "pixel"),
    ("grasp", "world"),
    ("limits", "respected"),
]


@BUDGET
@given(st.text(max_size=20))
def test_any_text_reads_back_exactly_and_starts_no_formula(text):
    buf = io.StringIO()
    csv.writer(buf).writerow([safe_cell(text), 1.5])
    cell = next(csv.reader(io.StringIO(buf.getvalue())))[0]
    assert unescape_cell(cell) == text
    if cell.startswith(FORMULA_STARTS):
        float(cell)  # only a plain number may start like a formula


def _one_line_or_ok(code: int, err: str) -> None:
    assert code in (0, 2), err
    assert "Traceback" not in err
    if code == 2:
        assert err.count("\n") == 1, err


@BUDGET
@given(field=st.sampled_from(PICK_FIELDS), value=json_values)
def test_any_value_in_a_pick_run_report_field_is_exit_0_or_2(tmp_path, capsys, field, value):
    (tmp_path / "report.json").write_text(json.dumps(pick("pliers", 3) | {field: value}))
    code = main(["report", str(tmp_path)])
    _one_line_or_ok(code, capsys.readouterr().err)


@BUDGET
@given(path=st.sampled_from(NESTED), value=json_values)
def test_any_value_in_a_nested_field_is_exit_0_or_2(tmp_path, capsys, path, value):
    report = pick("pliers", 3)
    outer, inner = path
    report[outer] = dict(report.get(outer) or {}) | {inner: value}
    (tmp_path / "report.json").write_text(json.dumps(report))
    _one_line_or_ok(main(["report", str(tmp_path)]), capsys.readouterr().err)


@BUDGET
@given(field=st.sampled_from(CLEAR_FIELDS), value=json_values)
def test_any_value_in_a_clear_run_report_field_is_exit_0_or_2(tmp_path, capsys, field, value):
    (tmp_path / "report.json").write_text(json.dumps(clear(4) | {field: value}))
    _one_line_or_ok(main(["report", str(tmp_path)]), capsys.readouterr().err)


@BUDGET
@given(field=st.sampled_from(PICK_FIELDS + ["success", "object", "condition"]), value=json_values)
def test_any_value_in_a_trial_file_is_taken_or_left_out(tmp_path, capsys, field, value):
    trials = tmp_path / "trials"
    trials.mkdir(exist_ok=True)
    for old in trials.iterdir():
        old.unlink()
    good = pick("pliers", 1)
    (trials / f"{trial_of(good).key}.json").write_text(json.dumps(good))
    edited = pick("pliers", 2) | {field: value}
    (trials / f"{trial_of(pick('pliers', 2)).key}.json").write_text(json.dumps(edited))
    assert main(["report", str(tmp_path), "--json"]) == 0
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    assert json.loads(out)["trials"] in (1, 2)


@settings(
    max_examples=EXAMPLES // 2,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    derandomize=True,
)
@given(field=st.sampled_from(CLEAR_FIELDS + ["n_objects", "layout", "end_reason"]), value=json_values)
def test_any_value_in_a_clearing_trial_file_is_taken_or_left_out(tmp_path, capsys, field, value):
    trials = tmp_path / "trials"
    trials.mkdir(exist_ok=True)
    for old in trials.iterdir():
        old.unlink()
    good, edited = clear(1), clear(2) | {field: value}
    for report in (good, edited):
        (trials / f"{trial_of(clear(report['seed'])).key}.json").write_text(json.dumps(report))
    assert main(["report", str(tmp_path), "--json"]) == 0
    out, err = capsys.readouterr()
    assert "Traceback" not in err and json.loads(out)["trials"] in (1, 2)


def test_more_cleared_than_objects_leaves_the_file_out(tmp_path, capsys):
    # Found by the property above (n_cleared 4 of 3 objects): the page's rate took 7 of 6 and raised.
    trials = tmp_path / "trials"
    trials.mkdir()
    for report in (clear(1), clear(2) | {"n_cleared": 4}):
        (trials / f"{trial_of(clear(report['seed'])).key}.json").write_text(json.dumps(report))
    assert main(["report", str(tmp_path), "--json"]) == 0
    out, err = capsys.readouterr()
    assert "Traceback" not in err and json.loads(out)["trials"] == 1
    assert "n_cleared" in err
