"""Atomic writes: parent folders created, no temporary file left behind, an existing file replaced
in one rename or left intact when the write fails at any point (serialising, writing, renaming)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import cv2
import numpy as np
import pytest

from pipeline import atomic
from pipeline.errors import InputError

OLD = '{"old": true}\n'


def names(folder: Path) -> list[str]:
    """Every entry of ``folder``, hidden ones (the temporary files) included."""
    return sorted(p.name for p in folder.iterdir())


@pytest.fixture
def old_file(tmp_path) -> Path:
    path = tmp_path / "out" / "report.json"
    path.parent.mkdir()
    path.write_text(OLD)
    return path


def assert_untouched(path: Path) -> None:
    assert path.read_text() == OLD
    assert names(path.parent) == [path.name]  # no temporary file either


# --- writing -----------------------------------------------------------------------------------------


def test_write_json_creates_the_parent_folders_and_leaves_only_the_file(tmp_path):
    path = tmp_path / "a" / "b" / "c.json"
    data = {"f32": np.float32(0.5), "i64": np.int64(3), "arr": np.arange(3), "path": Path("/x/y"), "ok": np.bool_(True)}
    assert atomic.write_json(path, data) == path
    assert names(path.parent) == ["c.json"]
    text = path.read_text()
    assert text.endswith("}\n")
    assert json.loads(text) == {"f32": 0.5, "i64": 3, "arr": [0, 1, 2], "path": "/x/y", "ok": True}


def test_written_files_get_the_usual_permissions_not_mkstemps_0600(tmp_path):
    umask = os.umask(0)
    os.umask(umask)
    path = atomic.write_text(tmp_path / "t.txt", "x")
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask


def test_an_existing_file_is_replaced_by_a_rename(old_file):
    with old_file.open() as reader:  # a reader of the old file keeps reading the old file
        inode = os.stat(old_file).st_ino
        atomic.write_json(old_file, {"new": 1})
        assert reader.read() == OLD
    assert json.loads(old_file.read_text()) == {"new": 1}
    assert os.stat(old_file).st_ino != inode  # a new file renamed over the old one, not rewritten in place
    assert names(old_file.parent) == ["report.json"]


def test_the_temporary_file_is_in_the_target_folder(tmp_path, monkeypatch):
    # os.replace is only atomic within one file system: the temporary file must sit beside the target.
    renames = []
    real = os.replace
    monkeypatch.setattr(os, "replace", lambda a, b: (renames.append((Path(a), Path(b))), real(a, b))[1])
    path = atomic.write_text(tmp_path / "sub" / "t.txt", "x")
    ((src, dst),) = renames
    assert dst == path and src.parent == path.parent and src.name.startswith(".t.txt.")


def test_a_folder_that_cannot_be_created_is_an_input_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(InputError, match="cannot create folder"):
        atomic.write_json(blocker / "sub" / "x.json", {})


# --- failures leave the old file -------------------------------------------------------------------


def test_serialiser_failure_leaves_the_old_file(old_file, monkeypatch):
    def boom(*args, **kwargs):
        raise ValueError("serialiser failed")

    monkeypatch.setattr(atomic.json, "dumps", boom)
    with pytest.raises(ValueError, match="serialiser failed"):
        atomic.write_json(old_file, {"new": 1})
    assert_untouched(old_file)


def test_unserialisable_data_leaves_the_old_file(old_file):
    with pytest.raises(TypeError, match="not JSON serialisable: object"):
        atomic.write_json(old_file, {"new": object()})
    assert_untouched(old_file)


@pytest.mark.parametrize("error", [OSError(28, "No space left on device"), KeyboardInterrupt()])
def test_failure_halfway_through_writing_leaves_the_old_file(old_file, monkeypatch, error):
    written = []

    def half_then_fail(self, data):
        with open(self, "wb") as f:
            f.write(data[: len(data) // 2])
        written.append(self)
        raise error

    monkeypatch.setattr(Path, "write_bytes", half_then_fail)
    with pytest.raises(type(error)):
        atomic.write_json(old_file, {"new": "x" * 1000})
    monkeypatch.undo()
    assert written and written[0] != old_file  # the half-written file was the temporary one ...
    assert_untouched(old_file)  # ... and it is gone


def test_failure_to_rename_leaves_the_old_file(old_file, monkeypatch):
    def fail(src, dst):
        raise OSError(18, "Invalid cross-device link")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(InputError, match="cannot write"):
        atomic.write_json(old_file, {"new": 1})
    monkeypatch.undo()
    assert_untouched(old_file)


# --- images and figures ----------------------------------------------------------------------------


def test_write_image_round_trips_gray_and_bgr_and_replaces(tmp_path):
    gray = (np.arange(48, dtype=np.uint8) * 5).reshape(6, 8)
    bgr = np.dstack([gray, 255 - gray, np.full_like(gray, 7)])
    path = tmp_path / "pics" / "img.png"
    atomic.write_image(path, gray)
    np.testing.assert_array_equal(cv2.imread(str(path), cv2.IMREAD_UNCHANGED), gray)
    atomic.write_image(path, bgr)
    np.testing.assert_array_equal(cv2.imread(str(path), cv2.IMREAD_UNCHANGED), bgr)
    assert names(path.parent) == ["img.png"]


def test_image_encoder_failure_leaves_the_old_file(old_file, monkeypatch):
    target = old_file.with_name("img.png")
    target.write_text(OLD)
    old_file.unlink()
    monkeypatch.setattr(atomic.cv2, "imencode", lambda ext, img: (False, None))
    with pytest.raises(InputError, match="cannot encode an image"):
        atomic.write_image(target, np.zeros((4, 4), np.uint8))
    assert_untouched(target)


def test_an_unknown_image_suffix_is_an_input_error(tmp_path):
    with pytest.raises(InputError):
        atomic.write_image(tmp_path / "img.xyz", np.zeros((4, 4), np.uint8))


@pytest.fixture
def figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(2, 1.5))
    ax.plot([0, 1], [1, 0])
    yield fig
    plt.close(fig)


def test_write_figure_takes_the_format_from_the_suffix(tmp_path, figure):
    png = atomic.write_figure(tmp_path / "f" / "plot.png", figure, dpi=50)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert cv2.imread(str(png)).shape[:2] == (75, 100)  # 2 x 1.5 in at 50 dpi
    svg = atomic.write_figure(tmp_path / "f" / "plot.svg", figure)
    assert b"<svg" in svg.read_bytes()[:500]
    assert names(png.parent) == ["plot.png", "plot.svg"]


def test_figure_failure_halfway_leaves_the_old_file(old_file):
    target = old_file.with_name("plot.png")
    target.write_text(OLD)
    old_file.unlink()

    class Broken:
        def savefig(self, path, **kwargs):
            Path(path).write_bytes(b"\x89PNG half")
            raise RuntimeError("renderer failed")

    with pytest.raises(RuntimeError, match="renderer failed"):
        atomic.write_figure(target, Broken())
    assert_untouched(target)


def test_ctrl_c_right_after_the_temporary_file_is_created_leaves_nothing(tmp_path, monkeypatch):
    """A SIGINT that arrives while mkstemp creates the temporary file (before its name is known to
    the writer) is raised once the writer owns the file, which it then removes."""
    import os
    import signal
    import tempfile

    from pipeline import atomic

    real = tempfile.mkstemp

    def interrupted_mkstemp(*args, **kwargs):
        out = real(*args, **kwargs)
        os.kill(os.getpid(), signal.SIGINT)  # delivered here without the hold
        return out

    monkeypatch.setattr(tempfile, "mkstemp", interrupted_mkstemp)
    with pytest.raises(KeyboardInterrupt):
        atomic.write_text(tmp_path / "report.json", "{}")
    assert list(tmp_path.iterdir()) == []


def test_the_temporaries_of_cut_off_writes_are_removed_and_nothing_else(tmp_path):
    from pipeline.atomic import remove_temporaries

    (tmp_path / "a_1.json").write_text("{}")
    (tmp_path / ".a_2.json.k3j_x9.json").write_text("{")  # a write cut off by a kill
    (tmp_path / ".gitignore").write_text("*")
    removed = remove_temporaries(tmp_path)
    assert [p.name for p in removed] == [".a_2.json.k3j_x9.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == [".gitignore", "a_1.json"]


def test_an_output_folder_is_checked_by_writing_in_it_and_left_as_it_was(tmp_path, monkeypatch):
    import errno
    import tempfile as tempfile_module

    from pipeline.atomic import check_output_dir
    from pipeline.errors import InputError

    target = tmp_path / "a" / "b"
    assert check_output_dir(target, "--out") == target
    assert not (tmp_path / "a").exists()  # the folders made to try it are gone again

    def read_only(*args, **kwargs):
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(tempfile_module, "mkstemp", read_only)
    with pytest.raises(InputError, match=r"--out .*: cannot write there \(Read-only file system\)"):
        check_output_dir(tmp_path / "c", "--out")
    assert not (tmp_path / "c").exists()


def test_a_ctrl_c_inside_a_deferred_block_acts_at_its_end():
    import signal

    reached_the_end = False
    with pytest.raises(KeyboardInterrupt):
        with atomic.ctrl_c_deferred():
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(1000):  # the handler runs between bytecodes: plenty of chances here
                pass
            reached_the_end = True
    assert reached_the_end
    with atomic.ctrl_c_deferred():  # no Ctrl-C: nothing happens, the handler is back
        pass
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


FORK_INTERRUPTED = """
import os, signal, sys
from pipeline.runs.trial import Trial
from pipeline.runs.workers import run_in_workers
os.register_at_fork(after_in_parent=lambda: os.kill(os.getpid(), signal.SIGINT))  # Ctrl-C at the fork
try:
    for _ in run_in_workers({}, [Trial("a", 0)], 1, lambda data, trial: {"ok": True}, lambda trial, why: {}):
        pass
except KeyboardInterrupt:
    sys.exit(130)
sys.exit(0)
"""


def test_a_ctrl_c_while_a_bench_worker_is_forked_is_not_lost():
    """Raised inside the fork's at-fork hooks, it would be printed ("Exception ignored") and lost."""
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-c", FORK_INTERRUPTED], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 130, (proc.returncode, proc.stderr[-500:])
    assert "Exception ignored" not in proc.stderr
