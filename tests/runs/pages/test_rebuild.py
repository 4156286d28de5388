"""pickdemo report DIR: report.html and trials.csv built again from a bench folder or a run folder."""

from __future__ import annotations

import csv
import json

from pipeline.cli import main
from pipeline.runs.bench import run_bench
from pipeline.runs.trial_plan import trials_for


def test_report_rebuilds_a_bench_folder(settings, tmp_path, fake_runner, capsys):
    out = tmp_path / "bench"
    run_bench(settings, trials_for(["a", "b"], 3), out, workers=1)
    first = (out / "trials.csv").read_text()
    (out / "report.html").unlink()
    (out / "trials.csv").unlink()
    (out / "trials" / "b_2.json").write_text("{ truncated")
    assert main(["report", str(out), "--json"]) == 0
    done = json.loads(capsys.readouterr().out)
    assert done["kind"] == "bench" and done["trials"] == 5 and done["skipped"] == ["b_2.json"]
    rows = list(csv.DictReader((out / "trials.csv").open()))
    assert [r["key"] for r in rows] == ["a_0", "b_0", "a_1", "b_1", "a_2"]  # bench order
    assert first.splitlines()[:5] == (out / "trials.csv").read_text().splitlines()[:5]
    page = (out / "report.html").read_text()
    assert page.count('id="t-') == 5


def test_report_rebuilds_a_run_folder(tmp_path, capsys):
    from ..report_data import pick

    (tmp_path / "report.json").write_text(json.dumps(pick("pliers", 3)))
    assert main(["report", str(tmp_path)]) == 0
    assert "report.html" in capsys.readouterr().err
    assert "pliers, 3" in (tmp_path / "report.html").read_text()


def test_a_calibrate_folder_gets_its_own_page(tmp_path):
    import json

    from pipeline.runs.pages.rebuild import rebuild
    from pipeline.settings import load_settings

    report = {
        "passed": False,
        "failures": ["touch_max_mm"],
        "limits": {"touch_max_mm": 2.0, "reprojection_rms_px": 0.1},
        "touch_max_mm": 2.5,
        "reprojection_rms_px": 0.04,
    }
    (tmp_path / "report.json").write_text(json.dumps(report))
    (tmp_path / "calibration.png").write_bytes(b"\\x89PNG\\r\\n\\x1a\\n")
    out = rebuild(tmp_path, load_settings().report)
    page = (tmp_path / "report.html").read_text()
    assert out["kind"] == "calibrate"
    assert "<title>pickdemo calibrate:" in page and "FAILED: touch_max_mm" in page and "None" not in page
    assert page.count("<img") == 1 and "calibration.png" in page
