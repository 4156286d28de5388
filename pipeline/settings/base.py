"""The base of every config section and the value types several sections share."""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field


class Section(BaseModel):
    """Base of every config section: immutable, unknown keys refused."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True, allow_inf_nan=False)


Vec3 = tuple[float, float, float]
Rgba = tuple[
    Annotated[float, Field(ge=0.0, le=1.0)],
    Annotated[float, Field(ge=0.0, le=1.0)],
    Annotated[float, Field(ge=0.0, le=1.0)],
    Annotated[float, Field(ge=0.0, le=1.0)],
]
"""A colour: red, green, blue, alpha, each in [0, 1]."""

GridCount = Annotated[int, Field(ge=1, le=50)]
"""Markers along one side of the calibration grid."""
BoardCount = Annotated[int, Field(ge=4, le=50)]
"""Checkerboard squares along one side: OpenCV's corner finder needs at least 3 inner corners."""
