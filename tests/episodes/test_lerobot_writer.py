"""The LeRobot v3.0 writer: a round trip of synthetic episodes, the episodes table's offsets, the
statistics against numpy, the tasks table as pandas reads it, and an existing folder refused."""

from __future__ import annotations

import json

import numpy as np
import pyarrow.parquet as pq
import pytest

from pipeline.episodes.lerobot_reader import episodes, read_episode, read_info, tasks
from pipeline.episodes.lerobot_stats import image_stats, pooled, vector_stats
from pipeline.episodes.lerobot_writer import LeRobotWriter
from pipeline.episodes.recorder import Episode
from pipeline.errors import InputError
from pipeline.settings import load_settings

NAMES = ("j1.pos", "j2.pos", "gripper.pos")
SIZE = 32


def _episode(rng, n: int, task: str, seed: int, success: bool = True) -> Episode:
    # Frames: smooth colour fields (a codec keeps them within a few grey levels) that change with k.
    yy, xx = np.mgrid[0:SIZE, 0:SIZE]
    frames = np.stack(
        [np.stack([(xx * 4 + 16 * k) % 256, (yy * 4 + 32 * k) % 256, np.full_like(xx, 128)], -1) for k in range(n)]
    ).astype(np.uint8)
    state = rng.normal(size=(n, len(NAMES))).astype(np.float32)
    return Episode(
        frames={"top": frames, "wrist": frames[:, ::-1].copy()},
        state=state,
        action=state + 0.5,
        task=task,
        names=NAMES,
        seed=seed,
        object_ref="pliers",
        success=success,
        failure_reason=None if success else "object not lifted",
        place_error_mm=1.5 if success else None,
    )


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    settings = load_settings(overrides=[f"record.image_size_px={SIZE}", "record.max_frames_per_video=100"])
    rng = np.random.default_rng(3)
    eps = [_episode(rng, n, t, s) for n, t, s in ((40, "pick a", 1), (25, "pick b", 2), (50, "pick a", 3))]
    out = tmp_path_factory.mktemp("ds") / "set"
    with LeRobotWriter(out, "toy", NAMES, ("top", "wrist"), settings.record, {"command": ["test"]}) as w:
        for ep in eps:
            w.add(ep)
    return out, eps


def test_every_episode_reads_back_as_written(dataset):
    out, eps = dataset
    info = read_info(out)
    assert info["codebase_version"] == "v3.0" and info["total_episodes"] == 3 and info["total_frames"] == 115
    for k, ep in enumerate(eps):
        back = read_episode(out, k)
        assert back.task == ep.task
        np.testing.assert_array_equal(back.state, ep.state)
        np.testing.assert_array_equal(back.action, ep.action)
        np.testing.assert_allclose(back.timestamp, np.arange(ep.length) / 30.0, atol=1e-6)
        assert back.done.tolist() == [False] * (ep.length - 1) + [True]
        for cam in ("top", "wrist"):
            frames = back.frames[f"observation.images.{cam}"]
            assert frames.shape == ep.frames[cam].shape
            err = np.abs(frames.astype(int) - ep.frames[cam].astype(int))
            assert err.mean() < 4.0  # the codec's loss; a frame shifted by one costs 16 levels a pixel


def test_the_episodes_table_gives_each_episode_its_rows_and_video_span(dataset):
    out, eps = dataset
    rows = episodes(out)
    frm = 0
    for k, (row, ep) in enumerate(zip(rows, eps, strict=True)):
        assert row["episode_index"] == k and row["length"] == ep.length
        assert (row["dataset_from_index"], row["dataset_to_index"]) == (frm, frm + ep.length)
        frm += ep.length
        assert row["pickdemo/seed"] == ep.seed and row["pickdemo/success"] is True
    # max_frames_per_video = 100: the third episode (40 + 25 + 50 > 100) starts file 1 at 0 s.
    top = "videos/observation.images.top"
    assert [r[f"{top}/file_index"] for r in rows] == [0, 0, 1]
    assert [r[f"{top}/from_timestamp"] for r in rows] == pytest.approx([0.0, 40 / 30, 0.0])
    assert [r[f"{top}/to_timestamp"] for r in rows] == pytest.approx([40 / 30, 65 / 30, 50 / 30])
    data = pq.read_table(out / "data" / "chunk-000" / "file-000.parquet")
    assert data.column("index").to_pylist() == list(range(115))
    info = read_info(out)
    assert data.column_names == [k for k, f in info["features"].items() if f["dtype"] != "video"]


def test_the_statistics_are_numpys(dataset):
    out, eps = dataset
    stats = json.loads((out / "meta" / "stats.json").read_text())
    state = np.concatenate([e.state for e in eps]).astype(np.float64)
    np.testing.assert_allclose(stats["observation.state"]["mean"], state.mean(axis=0), rtol=1e-9)
    np.testing.assert_allclose(stats["observation.state"]["std"], state.std(axis=0), rtol=1e-9)
    np.testing.assert_allclose(stats["observation.state"]["q50"], np.quantile(state, 0.5, axis=0), rtol=1e-9)
    assert stats["index"]["max"] == [114] and stats["index"]["count"] == [115]
    assert np.asarray(stats["observation.images.top"]["mean"]).shape == (3, 1, 1)
    # Pooled image stats: the pooled mean and std equal those of the frames read together.
    parts = [image_stats(e.frames["top"]) for e in eps]
    both = pooled(parts)
    pix = np.concatenate([e.frames["top"][::5, ::4, ::4].reshape(-1, 3) for e in eps]).astype(np.float64) / 255
    np.testing.assert_allclose(both["mean"].reshape(-1), pix.mean(axis=0), rtol=1e-9)
    np.testing.assert_allclose(both["std"].reshape(-1), pix.std(axis=0), rtol=1e-9, atol=1e-7)
    v = vector_stats(np.arange(10.0))
    assert v["min"].tolist() == [0.0] and v["count"].tolist() == [10]


def test_the_tasks_table_has_the_task_as_its_pandas_index(dataset):
    out, _ = dataset
    assert tasks(out) == ["pick a", "pick b"]
    meta = json.loads(pq.read_schema(out / "meta" / "tasks.parquet").metadata[b"pandas"])
    assert meta["index_columns"] == ["task"]


def test_an_existing_folder_is_refused_and_a_failed_write_leaves_nothing(tmp_path):
    settings = load_settings(overrides=[f"record.image_size_px={SIZE}"])
    (tmp_path / "taken").mkdir()
    with pytest.raises(InputError, match="already exists"):
        LeRobotWriter(tmp_path / "taken", "toy", NAMES, ("top",), settings.record)
    with pytest.raises(RuntimeError):
        with LeRobotWriter(tmp_path / "new", "toy", NAMES, ("top",), settings.record) as w:
            w.add(_episode(np.random.default_rng(0), 5, "t", 0))
            raise RuntimeError("stopped")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken"]
