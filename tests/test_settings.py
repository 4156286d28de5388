"""Settings: the paper's Table 1 defaults, overrides, and one-line refusals of bad values."""

from __future__ import annotations

import pytest

from pipeline.errors import ConfigError
from pipeline.settings import load_settings


def test_defaults_are_table_1():
    p = load_settings().detector
    assert (p.pmax_pct, p.pmin_pct, p.grade_deg, p.inc_max_deg, p.pg_pct, p.wh_pct) == (90, 20, 5, 15, 10, 98)
    assert (p.work_size, p.A, p.B, p.stride, p.threshold) == (220, 50, 30, 10, 0.9)
    assert p.tip_rows == 5
    assert len(p.angles_deg) == 36 and p.angles_deg[-1] == 175


def test_override_by_paper_name_and_by_field_name():
    assert load_settings(overrides=["detector.grade=10"]).detector.grade_deg == 10
    assert load_settings(overrides=["detector.grade_deg=20"]).detector.grade_deg == 20


def test_angles_cover_half_turn_for_non_divisor_grade():
    p = load_settings(overrides=["detector.grade=7"]).detector
    assert p.angles_deg[-1] == 175 and len(p.angles_deg) == 26


@pytest.mark.parametrize(
    "override, needle",
    [
        ("detector.pmin=95", "detector.pmin_pct = 95: must be less than pmax_pct"),
        ("detector.pmax=120", "detector.pmax_pct = 120"),
        ("detector.wh=-1", "detector.wh_pct = -1"),
        ("detector.grade=0", "detector.grade_deg = 0"),
        ("detector.grade=180", "detector.grade_deg = 180"),
        ("detector.A=0", "detector.A = 0"),
        ("detector.B=-3", "detector.B = -3"),
        ("detector.A=500", "detector.A = 500: must be at most work_size"),
        ("detector.pg=49", "leave no gap"),
        ("detector.stride=abc", "detector.stride = 'abc'"),
        ("detector.colour=3", "detector.colour: unknown key"),
        ("nosection.x=1", "nosection: unknown key"),
        ("detector.grade", "expected section.key=value"),
    ],
)
def test_bad_values_are_refused_with_one_line(override, needle):
    with pytest.raises(ConfigError) as exc:
        load_settings(overrides=[override])
    msg = str(exc.value)
    assert needle in msg
    assert "\n" not in msg


def test_bad_config_files(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        load_settings(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("detector: [1, 2\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_settings(bad)
    scalar = tmp_path / "scalar.yaml"
    scalar.write_text("42\n")
    with pytest.raises(ConfigError, match="mapping"):
        load_settings(scalar)


def test_settings_are_frozen():
    s = load_settings()
    with pytest.raises(Exception):
        s.detector.A = 10


def test_default_yaml_and_model_defaults_agree():
    # configs/default.yaml documents every value; the models' defaults apply when a key is left out.
    # They must not drift apart.
    from pipeline.settings import Settings

    assert load_settings().model_dump() == Settings().model_dump()
