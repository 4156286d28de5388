"""The objects' contact sheet: a grid of tiles, no empty tiles for a short list."""

from __future__ import annotations

import numpy as np

from pipeline.runs import sheet


def test_fewer_tiles_than_a_row_make_a_row_of_just_them(monkeypatch):
    monkeypatch.setattr(sheet, "_tile", lambda entry: np.zeros((50, sheet.TILE_WIDTH_PX, 3), np.uint8))
    three = sheet.contact_sheet([object()] * 3)
    seven = sheet.contact_sheet([object()] * 7)
    cell = sheet.TILE_WIDTH_PX + 4  # each tile with its 2 px frame
    assert three.shape[1] == 3 * cell  # no blank tiles beside them
    assert seven.shape[1] == sheet.SHEET_COLUMNS * cell and seven.shape[0] == 2 * (50 + 4)
