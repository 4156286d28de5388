"""The parquet tables of a LeRobot v3.0 dataset, built with pyarrow (no pandas, no torch).

* ``data/chunk-000/file-000.parquet``: one row a frame, the columns exactly the non-video features of
  ``meta/info.json`` (vectors as ``fixed_size_list<float32>[D]``), in global ``index`` order;
* ``meta/episodes/chunk-000/file-000.parquet``: one row an episode (its data and video files and
  offsets, its statistics as ``stats/<feature>/<stat>``, and the cell's own outcome as
  ``pickdemo/<field>`` columns, which LeRobot's loader carries along unread);
* ``meta/tasks.parquet``: ``task_index`` and ``task``, with the pandas metadata that makes the task
  string the index when pandas reads it (LeRobot looks tasks up as ``tasks.iloc[i].name``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

DEFAULT_FEATURES = {
    "timestamp": {"dtype": "float32", "shape": [1], "names": None},
    "frame_index": {"dtype": "int64", "shape": [1], "names": None},
    "episode_index": {"dtype": "int64", "shape": [1], "names": None},
    "index": {"dtype": "int64", "shape": [1], "names": None},
    "task_index": {"dtype": "int64", "shape": [1], "names": None},
}
"""The features every LeRobot dataset has, after its own (LeRobot's ``DEFAULT_FEATURES``)."""


def _vectors(values: np.ndarray) -> pa.Array:
    v = np.ascontiguousarray(values, dtype=np.float32)
    return pa.FixedSizeListArray.from_arrays(pa.array(v.reshape(-1)), v.shape[1])


def data_table(columns: dict[str, np.ndarray], features: dict[str, dict]) -> pa.Table:
    """The frames' table: ``columns`` (feature -> (N,) or (N, D) array) in ``features``' order
    (video features left out: they are in the mp4s)."""
    arrays, names = [], []
    for key, f in features.items():
        if f["dtype"] == "video":
            continue
        values = columns[key]
        if f["shape"] == [1]:
            arrays.append(pa.array(np.asarray(values).reshape(-1).astype(f["dtype"])))
        else:
            arrays.append(_vectors(values))
        names.append(key)
    return pa.Table.from_arrays(arrays, names=names)


def episodes_table(rows: list[dict[str, Any]]) -> pa.Table:
    """The episodes' table from one dict a row (stats as nested lists; ``None`` allowed)."""
    return pa.Table.from_pylist(rows)


def tasks_table(tasks: list[str]) -> pa.Table:
    """``task_index`` (row i is task i) and ``task``, the task string as the pandas index."""
    table = pa.table({"task_index": pa.array(range(len(tasks)), pa.int64()), "task": pa.array(tasks, pa.string())})
    pandas_meta = {
        "index_columns": ["task"],
        "column_indexes": [
            {"name": None, "field_name": None, "pandas_type": "unicode", "numpy_type": "object", "metadata": None}
        ],
        "columns": [
            {
                "name": "task_index",
                "field_name": "task_index",
                "pandas_type": "int64",
                "numpy_type": "int64",
                "metadata": None,
            },
            {"name": "task", "field_name": "task", "pandas_type": "unicode", "numpy_type": "object", "metadata": None},
        ],
        "creator": {"library": "pyarrow", "version": pa.__version__},
        "pandas_version": "2.3.3",
    }
    return table.replace_schema_metadata({b"pandas": json.dumps(pandas_meta).encode()})


def write_table(table: pa.Table, path: Path) -> None:
    """Write ``table`` to ``path`` (snappy, as LeRobot's writer), making its folder."""
    path.parent.mkdir(parents=True, exist_ok=True)
    pq.write_table(table, path, compression="snappy")


__all__ = ["DEFAULT_FEATURES", "data_table", "episodes_table", "tasks_table", "write_table"]
