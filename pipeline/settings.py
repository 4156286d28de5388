"""Validated, typed settings loaded from ``configs/*.yaml`` plus ``--set section.key=value`` overrides.

Every tunable number of the pipeline lives in a config file and is described by one field here;
code reads it from the :class:`Settings` it is handed, never from a literal of its own.
Validation errors become :class:`~pipeline.errors.ConfigError` with a one-line message that names
the key and the allowed range.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import yaml
from pydantic import AliasChoices, BaseModel, ConfigDict, Field, ValidationError, model_validator

from .errors import ConfigError

REPO_ROOT = Path(__file__).resolve().parent.parent
CONFIG_DIR = REPO_ROOT / "configs"
DEFAULT_CONFIG = CONFIG_DIR / "default.yaml"


class Section(BaseModel):
    """Base of every config section: immutable, unknown keys refused."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class DetectorSettings(Section):
    """The grasp detector's parameters (the paper's step 1 and Table 1).

    Percentages are given in percent, angles in degrees, sizes in *work-frame* pixels. The paper's
    own names (``grade``, ``inc_max``, ``pmax``, ``pmin``, ``pg``, ``wh``) are accepted as aliases.
    """

    work_size: int = Field(220, ge=16, le=2048, description="side of the square work image, px")
    threshold: float = Field(0.9, gt=0.0, lt=1.0, description="gray level (0-1) above which a pixel is background")
    A: int = Field(50, ge=3, description="box rows: gripper opening plus tip thickness, work px")
    B: int = Field(30, ge=1, description="box columns: finger width, work px")
    stride: int = Field(10, ge=1, le=1000, description="box displacement between cuts, work px")
    grade_deg: float = Field(5.0, gt=0.0, lt=180.0, validation_alias=AliasChoices("grade_deg", "grade"))
    inc_max_deg: float = Field(15.0, ge=0.0, le=90.0, validation_alias=AliasChoices("inc_max_deg", "inc_max"))
    pmax_pct: float = Field(90.0, ge=0.0, le=100.0, validation_alias=AliasChoices("pmax_pct", "pmax"))
    pmin_pct: float = Field(20.0, ge=0.0, le=100.0, validation_alias=AliasChoices("pmin_pct", "pmin"))
    pg_pct: float = Field(10.0, gt=0.0, lt=50.0, validation_alias=AliasChoices("pg_pct", "pg"))
    wh_pct: float = Field(98.0, ge=0.0, le=100.0, validation_alias=AliasChoices("wh_pct", "wh"))
    top_k_area: int = Field(10, ge=1, description="step 15: how many largest-S2 cuts compete on |inc|")

    @model_validator(mode="after")
    def _check_relations(self) -> "DetectorSettings":
        if self.pmin_pct >= self.pmax_pct:
            raise ValueError(
                f"pmin_pct = {self.pmin_pct:g}: must be less than pmax_pct ({self.pmax_pct:g})"
            )
        for name in ("A", "B"):
            value = getattr(self, name)
            if value > self.work_size:
                raise ValueError(f"{name} = {value}: must be at most work_size ({self.work_size})")
        if 2 * self.tip_rows >= self.A:
            raise ValueError(
                f"pg_pct = {self.pg_pct:g}: the tips (2 x {self.tip_rows} rows) leave no gap in A = {self.A}"
            )
        return self

    @property
    def tip_rows(self) -> int:
        """fp of Eq. 6: rows per tip, ``A * Pg`` rounded half up, at least 1."""
        return max(1, math.floor(self.A * self.pg_pct / 100.0 + 0.5))

    @property
    def angles_deg(self) -> tuple[float, ...]:
        """Steps 4-5: every multiple of Grade in [0, 180)."""
        count = math.ceil(180.0 / self.grade_deg - 1e-9)
        return tuple(k * self.grade_deg for k in range(count))


class Settings(Section):
    """All settings of one run. Sections mirror the pipeline's modules."""

    detector: DetectorSettings = DetectorSettings()


def _format_error(err: ValidationError) -> str:
    first = err.errors()[0]
    loc = ".".join(str(p) for p in first["loc"])
    if first["type"] == "extra_forbidden":
        return f"{loc}: unknown key"
    msg = first["msg"].removeprefix("Value error, ")
    if first["type"] in ("value_error", "assertion_error"):
        # Cross-field checks name their own key first: "pmin_pct = 95: must be ...".
        return f"{loc}.{msg}" if loc else msg
    value = first.get("input")
    shown = f" = {value!r}" if not isinstance(value, dict) else ""
    return f"{loc}{shown}: {msg}"


def _read_yaml(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise ConfigError(f"config file not found: {path}")
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        raise ConfigError(f"config file {path} is not valid YAML{where}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"config file {path} must hold a mapping of sections")
    return data


def _aliases(model: type[BaseModel]) -> dict[str, str]:
    """Alternative key -> field name for one section model (e.g. the paper's ``grade``)."""
    out: dict[str, str] = {}
    for name, info in model.model_fields.items():
        alias = info.validation_alias
        if isinstance(alias, AliasChoices):
            out.update({a: name for a in alias.choices if isinstance(a, str) and a != name})
    return out


def _section_model(parts: list[str]) -> type[BaseModel] | None:
    model: type[BaseModel] = Settings
    for part in parts:
        info = model.model_fields.get(part)
        ann = info.annotation if info is not None else None
        if not (isinstance(ann, type) and issubclass(ann, BaseModel)):
            return None
        model = ann
    return model


def _canonical_keys(data: dict[str, Any], parts: list[str] | None = None) -> None:
    """Rename alias keys to field names in place, section by section."""
    parts = parts or []
    model = _section_model(parts)
    if model is None:
        return
    aliases = _aliases(model)
    for key in list(data):
        if key in aliases:
            data[aliases[key]] = data.pop(key)
    for key, value in data.items():
        if isinstance(value, dict):
            _canonical_keys(value, parts + [key])


def _apply_override(data: dict[str, Any], item: str) -> None:
    key, sep, raw = item.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set {item!r}: expected section.key=value")
    parts = key.strip().split(".")
    node = data
    for part in parts[:-1]:
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise ConfigError(f"--set {key}: {part} is not a section")
        node = child
    model = _section_model(parts[:-1])
    leaf = _aliases(model).get(parts[-1], parts[-1]) if model is not None else parts[-1]
    try:
        node[leaf] = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError:
        raise ConfigError(f"--set {key}: cannot parse value {raw!r}") from None


def load_settings(path: str | Path | None = None, overrides: list[str] | tuple[str, ...] = ()) -> Settings:
    """Read a YAML config (default ``configs/default.yaml``), apply ``--set`` overrides, validate.

    Raises:
        ConfigError: missing or unreadable file, unknown key, value out of range.
    """
    data = _read_yaml(Path(path) if path is not None else DEFAULT_CONFIG)
    _canonical_keys(data)
    for item in overrides:
        _apply_override(data, item)
    return validate_settings(data)


def validate_settings(data: dict[str, Any]) -> Settings:
    """Validate a plain mapping into :class:`Settings` (``ConfigError`` on failure)."""
    try:
        return Settings.model_validate(data)
    except ValidationError as err:
        raise ConfigError(_format_error(err)) from None
