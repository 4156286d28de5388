"""A LeRobot v3.0 dataset written from recorded episodes, without torch (the format as LeRobot
0.6's own writer leaves it: docs/episodes.md).

The dataset is built in a hidden folder beside ``out`` and renamed to ``out`` when it is complete
(an existing ``out`` is refused), so a crash or Ctrl-C never leaves a half dataset under the name.
Each camera's frames go into one H.264 mp4 per ``record.max_frames_per_video`` frames, episode after
episode at a constant rate: frame k of an episode sits at ``from_timestamp + k / fps`` exactly, as
LeRobot's decoder requires (its tolerance is 0.1 ms). The tables (:mod:`.lerobot_tables`) and the
statistics (:mod:`.lerobot_stats`) are written at :meth:`LeRobotWriter.close`.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..settings import RecordSettings
from .lerobot_stats import image_stats, pooled, to_json, vector_stats
from .lerobot_tables import DEFAULT_FEATURES, data_table, episodes_table, tasks_table, write_table
from .recorder import Episode

CODEBASE_VERSION = "v3.0"
DATA_PATH = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
VIDEO_PATH = "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
EPISODES_PATH = "meta/episodes/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
VIDEO_CODEC = "libx264"


def image_key(camera: str) -> str:
    """The dataset feature of a camera's frames."""
    return f"observation.images.{camera}"


def check_new_dataset(out: Path, record: RecordSettings) -> int:
    """The dataset's frame rate (whole frames a second, as LeRobot's ``fps``); InputError when
    ``out`` exists (a dataset is never overwritten) or ``record.fps`` is not whole."""
    if Path(out).exists():
        raise InputError(f"{out}: already exists (a dataset is never overwritten; give another --out)")
    fps = int(round(record.fps))
    if abs(fps - record.fps) > 1e-9:
        raise InputError(f"record.fps = {record.fps:g}: a LeRobot dataset's rate is a whole number of frames a second")
    return fps


class _Video:
    """One camera's mp4s: frames appended episode by episode, a new file past ``max_frames``."""

    def __init__(self, root: Path, key: str, size: int, fps: int, s: RecordSettings):
        self.root, self.key, self.size, self.fps, self.s = root, key, size, fps, s
        self.file_index, self.frames_in_file = 0, 0
        self._writer: Any = None

    def _open(self) -> None:
        import imageio_ffmpeg

        path = self.root / VIDEO_PATH.format(video_key=self.key, chunk_index=0, file_index=self.file_index)
        path.parent.mkdir(parents=True, exist_ok=True)
        self._writer = imageio_ffmpeg.write_frames(
            str(path),
            (self.size, self.size),
            fps=self.fps,
            codec=VIDEO_CODEC,
            pix_fmt_out="yuv420p",
            quality=None,
            macro_block_size=2,
            output_params=["-crf", str(self.s.video_crf), "-g", str(self.s.video_gop), "-movflags", "+faststart"],
            ffmpeg_log_level="error",
        )
        self._writer.send(None)

    def add(self, frames: np.ndarray) -> tuple[int, float, float]:
        """Append one episode's (T, size, size, 3) uint8 RGB frames: (file index, from, to seconds)."""
        if self._writer is not None and self.frames_in_file + len(frames) > self.s.max_frames_per_video:
            self.close()
            self.file_index += 1
            self.frames_in_file = 0
        if self._writer is None:
            self._open()
        start = self.frames_in_file
        for frame in frames:
            self._writer.send(np.ascontiguousarray(frame))
        self.frames_in_file += len(frames)
        return self.file_index, start / self.fps, self.frames_in_file / self.fps

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None


class LeRobotWriter:
    """Episodes in, a LeRobot v3.0 dataset out (module notes).

    Args:
        out: the dataset's folder (must not exist).
        robot_type: ``meta/info.json``'s robot type.
        names: the state and action dimensions (``<joint>.pos``, ``gripper.pos``).
        cameras: camera names (:mod:`.cameras`), one video feature each.
        record: the recording settings (rate, image size, encoder).
        extra: written as ``meta/pickdemo.json`` (the command, the commit).
    """

    def __init__(
        self,
        out: Path,
        robot_type: str,
        names: tuple[str, ...],
        cameras: tuple[str, ...],
        record: RecordSettings,
        extra: dict | None = None,
    ):
        self.out = Path(out)
        self.fps = check_new_dataset(self.out, record)
        self.tmp = self.out.with_name(f".{self.out.name}.partial-{os.getpid()}")
        shutil.rmtree(self.tmp, ignore_errors=True)
        self.tmp.mkdir(parents=True)
        self.robot_type, self.names, self.cameras, self.record = robot_type, names, cameras, record
        self.extra = extra or {}
        size = record.image_size_px
        self.videos = [_Video(self.tmp, image_key(c), size, self.fps, record) for c in cameras]
        self.features: dict[str, dict] = {
            "observation.state": {"dtype": "float32", "shape": [len(names)], "names": list(names)},
            "action": {"dtype": "float32", "shape": [len(names)], "names": list(names)},
        }
        for c in cameras:
            self.features[image_key(c)] = {
                "dtype": "video",
                "shape": [size, size, 3],
                "names": ["height", "width", "channels"],
                "info": {
                    "video.height": size,
                    "video.width": size,
                    "video.codec": "h264",
                    "video.pix_fmt": "yuv420p",
                    "video.fps": self.fps,
                    "video.channels": 3,
                    "video.g": record.video_gop,
                    "video.crf": record.video_crf,
                    "has_audio": False,
                    "is_depth_map": False,
                },
            }
        self.features["next.done"] = {"dtype": "bool", "shape": [1], "names": None}
        self.features |= DEFAULT_FEATURES
        self.tasks: list[str] = []
        self.columns: dict[str, list[np.ndarray]] = {k: [] for k, f in self.features.items() if f["dtype"] != "video"}
        self.rows: list[dict[str, Any]] = []
        self._stats: list[dict[str, dict[str, np.ndarray]]] = []
        self.frames = 0

    def add(self, ep: Episode) -> int:
        """Append one episode (at least one frame); its episode index."""
        if ep.length == 0:
            raise ValueError("an episode without frames")
        if ep.names != self.names:
            raise ValueError(f"episode dimensions {ep.names} differ from the dataset's {self.names}")
        k, n = len(self.rows), ep.length
        if ep.task not in self.tasks:
            self.tasks.append(ep.task)
        frame_index = np.arange(n, dtype=np.int64)
        cols = {
            "observation.state": ep.state.astype(np.float32),
            "action": ep.action.astype(np.float32),
            "next.done": frame_index == n - 1,
            "timestamp": (frame_index / self.fps).astype(np.float32),
            "frame_index": frame_index,
            "episode_index": np.full(n, k, np.int64),
            "index": self.frames + frame_index,
            "task_index": np.full(n, self.tasks.index(ep.task), np.int64),
        }
        for key, values in cols.items():
            self.columns[key].append(values)
        row: dict[str, Any] = {
            "episode_index": k,
            "tasks": [ep.task],
            "length": n,
            "data/chunk_index": 0,
            "data/file_index": 0,
            "dataset_from_index": self.frames,
            "dataset_to_index": self.frames + n,
        }
        stats: dict[str, dict[str, np.ndarray]] = {}
        for camera, video in zip(self.cameras, self.videos, strict=True):
            frames = ep.frames[camera]
            if len(frames) != n:
                raise ValueError(f"camera {camera}: {len(frames)} frames for {n} states")
            file_index, t0, t1 = video.add(frames)
            key = image_key(camera)
            row |= {
                f"videos/{key}/chunk_index": 0,
                f"videos/{key}/file_index": file_index,
                f"videos/{key}/from_timestamp": t0,
                f"videos/{key}/to_timestamp": t1,
            }
            stats[key] = image_stats(frames)
        for key, values in cols.items():
            stats[key] = vector_stats(np.asarray(values, dtype=np.float64))  # next.done as 0/1
        for feature, s in stats.items():
            for stat, value in s.items():
                row[f"stats/{feature}/{stat}"] = np.asarray(value).tolist()
        row |= {"meta/episodes/chunk_index": 0, "meta/episodes/file_index": 0}
        row |= {
            "pickdemo/object_ref": ep.object_ref,
            "pickdemo/seed": ep.seed,
            "pickdemo/success": ep.success,
            "pickdemo/failure_reason": ep.failure_reason,
            "pickdemo/place_error_mm": ep.place_error_mm,
        }
        self.rows.append(row)
        self._stats.append(stats)
        self.frames += n
        return k

    def __enter__(self) -> LeRobotWriter:
        return self

    def __exit__(self, exc_type, *_: object) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

    def abort(self) -> None:
        """Drop the hidden folder (nothing under ``out`` was written)."""
        for video in self.videos:
            try:
                video.close()
            except Exception:  # noqa: BLE001 - the encoder is being torn down anyway
                pass
        shutil.rmtree(self.tmp, ignore_errors=True)

    def close(self) -> Path:
        """Write the tables, the statistics and ``meta/info.json``; move the dataset to ``out``."""
        if not self.rows:
            self.abort()
            raise InputError("no episode to write (every one failed; --keep-failures keeps them)")
        for video in self.videos:
            video.close()
        columns = {k: np.concatenate(v) for k, v in self.columns.items()}
        write_table(data_table(columns, self.features), self.tmp / DATA_PATH.format(chunk_index=0, file_index=0))
        write_table(episodes_table(self.rows), self.tmp / EPISODES_PATH.format(chunk_index=0, file_index=0))
        write_table(tasks_table(self.tasks), self.tmp / "meta" / "tasks.parquet")
        stats = {k: pooled([s[k] for s in self._stats]) for k in self._stats[0]}
        for k in ("observation.state", "action"):  # vectors: exact over every frame
            stats[k] = vector_stats(columns[k])
        (self.tmp / "meta" / "stats.json").write_text(json.dumps(to_json(stats), indent=1))
        info = {
            "codebase_version": CODEBASE_VERSION,
            "robot_type": self.robot_type,
            "total_episodes": len(self.rows),
            "total_frames": self.frames,
            "total_tasks": len(self.tasks),
            "chunks_size": 1000,
            "data_files_size_in_mb": 100,
            "video_files_size_in_mb": 200,
            "fps": self.fps,
            "splits": {"train": f"0:{len(self.rows)}"},
            "data_path": DATA_PATH,
            "video_path": VIDEO_PATH if self.cameras else None,
            "features": self.features,
        }
        (self.tmp / "meta" / "info.json").write_text(json.dumps(info, indent=1))
        (self.tmp / "meta" / "pickdemo.json").write_text(json.dumps(self.extra, indent=1))
        os.replace(self.tmp, self.out)
        return self.out


__all__ = ["CODEBASE_VERSION", "LeRobotWriter", "check_new_dataset", "image_key"]
