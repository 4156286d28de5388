"""Shared fixtures."""

from __future__ import annotations

import pytest

from pipeline.settings import DetectorSettings, load_settings


@pytest.fixture
def detector_params() -> DetectorSettings:
    """The default detector settings (the paper's Table 1, A = 50, B = 30, stride 10)."""
    return load_settings().detector


def with_params(base: DetectorSettings, **changes) -> DetectorSettings:
    """A validated copy of ``base`` with some values changed."""
    return DetectorSettings.model_validate(base.model_dump() | changes)
