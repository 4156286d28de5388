"""The measurement tools (tools/) run and print their figures, at tiny sizes."""

from __future__ import annotations

import pytest

from tools import detector_benchmark, env_agreement, step10_study


def test_the_detector_benchmark_prints_a_ratio_table(capsys):
    code = detector_benchmark.main(
        ["--shapes", "pliers", "--grades", "10", "--strides", "8", "--repeat", "1", "--ref-repeat", "1"]
    )
    out = capsys.readouterr().out
    assert code in (0, None) and "pliers" in out and "fast" in out


def test_the_step10_study_prints_both_inclinations(capsys):
    step10_study.main()
    out = capsys.readouterr().out
    assert "edges" in out and "ellipse" in out


@pytest.mark.slow
def test_the_environment_agreement_tool_prints_its_verdict(capsys):
    code = env_agreement.main(["--objects", "pliers", "--trials", "1", "--first-seed", "15200"])
    out = capsys.readouterr().out
    assert code == 0 and "agree: 1/1 trials" in out
