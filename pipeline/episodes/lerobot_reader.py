"""A LeRobot v3.0 dataset read back without torch: its info, its episodes' table, and one episode's
rows and frames (``pickdemo record``'s datasets, or any of the format with H.264/AV1 videos).

Every file is read as handed over by a user: a regular file inside the dataset, within a size
cap (:data:`MAX_TABLE_MB`), parsed with one-line errors (:class:`~pipeline.errors.InputError`).
A video is decoded from the episode's ``from_timestamp`` for ``length`` frames by ffmpeg
(imageio-ffmpeg's binary).
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import InputError
from ..input_files import read_bytes, read_json_object
from .lerobot_writer import DATA_PATH, EPISODES_PATH, VIDEO_PATH

MAX_TABLE_MB = 2048.0
"""Largest parquet table or info file read, MB."""


@dataclass(frozen=True)
class DatasetEpisode:
    """One episode as stored.

    Attributes:
        index: its episode index.
        task: its task sentence.
        state, action: (T, D) float32.
        timestamp: (T,) float32 seconds from the episode's start.
        done: (T,) bool ``next.done``.
        frames: per camera feature key, (T, H, W, 3) uint8 RGB (only the keys asked for).
        row: its row of the episodes table (offsets, stats, the cell's ``pickdemo/*`` outcome).
    """

    index: int
    task: str
    state: np.ndarray
    action: np.ndarray
    timestamp: np.ndarray
    done: np.ndarray
    frames: dict[str, np.ndarray]
    row: dict[str, Any]


def _table(path: Path) -> pa.Table:
    data = read_bytes(path, MAX_TABLE_MB, "parquet table")
    try:
        return pq.read_table(io.BytesIO(data))
    except (pa.ArrowException, OSError) as exc:
        raise InputError(f"parquet table {path}: cannot read it ({exc})") from None


def read_info(root: Path) -> dict[str, Any]:
    """``meta/info.json``, checked for the keys this reader uses."""
    info = read_json_object(Path(root) / "meta" / "info.json", 16.0, "dataset info")
    for key in ("codebase_version", "fps", "features", "total_episodes", "total_frames"):
        if key not in info:
            raise InputError(f"dataset info {root}/meta/info.json: no {key!r}")
    if not str(info["codebase_version"]).startswith("v3."):
        raise InputError(f"dataset {root}: format {info['codebase_version']}, not v3.x")
    return info


def episodes(root: Path) -> list[dict[str, Any]]:
    """The episodes table's rows, in episode order."""
    rows = _table(Path(root) / EPISODES_PATH.format(chunk_index=0, file_index=0)).to_pylist()
    return sorted(rows, key=lambda r: r["episode_index"])


def tasks(root: Path) -> list[str]:
    """The task sentences, by task index."""
    t = _table(Path(root) / "meta" / "tasks.parquet").to_pydict()
    order = np.argsort(t["task_index"])
    return [t["task"][i] for i in order]


def decode(path: Path, from_s: float, n: int, size: tuple[int, int]) -> np.ndarray:
    """(n, H, W, 3) uint8 RGB frames of ``path`` from ``from_s`` seconds on."""
    import imageio_ffmpeg

    if not path.is_file() or path.is_symlink():
        raise InputError(f"video {path}: not a regular file of the dataset")
    frames = imageio_ffmpeg.read_frames(
        str(path), input_params=["-ss", f"{from_s:.6f}"], output_params=["-frames:v", str(n)]
    )
    meta = next(frames)
    w, h = meta["size"]
    if (w, h) != size:
        raise InputError(f"video {path}: {w} x {h} px, the dataset says {size[0]} x {size[1]}")
    out = [np.frombuffer(f, np.uint8).reshape(h, w, 3) for f in frames]
    if len(out) != n:
        raise InputError(f"video {path}: {len(out)} frames from {from_s:.3f} s, the episode has {n}")
    return np.stack(out)


def read_episode(root: Path, k: int, cameras: tuple[str, ...] | None = None) -> DatasetEpisode:
    """Episode ``k`` of the dataset at ``root``, with the frames of the camera feature keys
    ``cameras`` (default: every video feature)."""
    root = Path(root)
    info = read_info(root)
    rows = episodes(root)
    if not 0 <= k < len(rows):
        raise InputError(f"dataset {root}: no episode {k} (it has {len(rows)})")
    row = rows[k]
    data = _table(root / DATA_PATH.format(chunk_index=row["data/chunk_index"], file_index=row["data/file_index"]))
    part = data.slice(row["dataset_from_index"], row["length"]).to_pydict()
    videos = [key for key, f in info["features"].items() if f["dtype"] == "video"]
    frames = {}
    for key in videos if cameras is None else cameras:
        f = info["features"][key]
        path = root / VIDEO_PATH.format(
            video_key=key, chunk_index=row[f"videos/{key}/chunk_index"], file_index=row[f"videos/{key}/file_index"]
        )
        frames[key] = decode(path, row[f"videos/{key}/from_timestamp"], row["length"], (f["shape"][1], f["shape"][0]))
    return DatasetEpisode(
        index=k,
        task=tasks(root)[part["task_index"][0]],
        state=np.asarray(part["observation.state"], np.float32),
        action=np.asarray(part["action"], np.float32),
        timestamp=np.asarray(part["timestamp"], np.float32),
        done=np.asarray(part["next.done"], bool),
        frames=frames,
        row=row,
    )


__all__ = ["DatasetEpisode", "decode", "episodes", "read_episode", "read_info", "tasks"]
