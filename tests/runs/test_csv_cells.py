"""CSV cells a spreadsheet would run are escaped in every CSV the project writes; numbers stay numbers."""

from __future__ import annotations

import csv
import io
import json

import pytest

from pipeline.csv_cells import safe_cell, safe_row, unescape_cell
from pipeline.runs.pages.bench_page import write_bench_report
from pipeline.runs.trial import trial_of

from .report_data import pick

INJECTION = "=cmd|' /C calc'!A0"


@pytest.mark.parametrize(
    ("value", "cell"),
    [
        ("=1+1", "'=1+1"),
        (INJECTION, "'" + INJECTION),
        ("+SUM(A1)", "'+SUM(A1)"),
        ("-2+3", "'-2+3"),
        ("@SUM(1)", "'@SUM(1)"),
        ("\t=1", "'\t=1"),
        ("\r=1", "'\r=1"),
        ("-", "'-"),
        ("-inf", "'-inf"),
        ("pliers", "pliers"),
        ("a=b", "a=b"),
        ("", ""),
        ("-1.5", "-1.5"),
        ("+3e-4", "+3e-4"),
        ("-.5", "-.5"),
        (-1.5, -1.5),
        (-3, -3),
        (True, True),
        (None, None),
    ],
)
def test_safe_cell(value, cell):
    assert safe_cell(value) == cell
    if isinstance(value, str):
        assert unescape_cell(cell) == value


def test_a_leading_quote_is_doubled_so_every_string_reads_back_exactly():
    assert safe_cell("'quoted") == "''quoted" and unescape_cell("''quoted") == "'quoted"
    assert safe_cell("'=1") == "''=1" and unescape_cell(safe_cell("'=1")) == "'=1"
    assert safe_row(["=1", 2, "-2"]) == ["'=1", 2, "-2"]


def test_trials_csv_escapes_an_object_named_like_a_formula(tmp_path, settings):
    reports = [pick("=1+1", 1, ok=False, reason='=HYPERLINK("http://x")'), pick(INJECTION, 2)]
    reports[1]["score"]["place_error_mm"] = -1.5
    items = [(trial_of(r).key, r) for r in reports]
    _, path = write_bench_report(tmp_path, items, {}, settings.report, "videos")
    rows = list(csv.DictReader(path.open(newline="")))
    assert rows[0]["object"] == "'=1+1" and rows[0]["object_ref"] == "'=1+1"
    assert rows[0]["failure_reason"] == '\'=HYPERLINK("http://x")'
    assert rows[1]["object"] == "'" + INJECTION
    assert rows[1]["place_error_mm"] == "-1.5" and rows[1]["seed"] == "2"  # numbers stay numbers
    text = path.read_text()
    assert not any(cell.startswith(("=", "+", "@")) for row in csv.reader(io.StringIO(text)) for cell in row)


def test_the_dataset_csv_files_escape_formula_cells(tmp_path):
    from pipeline.dataset.writer import _write_index, write_scene

    grasp = {
        "index": 0,
        "source": "@paper",
        "u": -1.5,
        "v": 2.0,
        "angle_deg": 10.0,
        "opening_m": 0.02,
        "opening_px": 10.0,
        "jaw_px": 5.0,
        "score": -0.25,
        "grasp_success": False,
        "success": False,
        "failure_reason": "-cmd",
    }
    report = {"key": "=1+1_3", "object": "=1+1", "seed": 3, "grasps": [grasp]}
    write_scene(tmp_path, json.loads(json.dumps(report)))
    labels = list(csv.DictReader((tmp_path / "scenes" / "=1+1_3" / "=1+1_3_labels.csv").open(newline="")))
    assert labels[0]["source"] == "'@paper" and labels[0]["failure_reason"] == "'-cmd"
    assert labels[0]["u"] == "-1.5" and labels[0]["score"] == "-0.25"
    _write_index(tmp_path, [report])
    index = list(csv.DictReader((tmp_path / "index.csv").open(newline="")))
    assert index[0]["key"] == "'=1+1_3" and index[0]["object"] == "'=1+1" and index[0]["seed"] == "3"
