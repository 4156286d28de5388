"""The wheel: built from the checkout, installed into a clean venv, run from an empty directory.

This is the install a user (or a cluster node) gets from ``pip install pickdemo-*.whl``: no
checkout, no configs/ beside it. It needs the package index (or pip's cache) for the dependencies.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import venv
import zipfile
from pathlib import Path

import pytest

from pipeline import resources

pytestmark = pytest.mark.slow
CHECKOUT = Path(resources.__file__).resolve().parent.parent
PIP_TIMEOUT_S = 900


def _run(cmd: list[str], cwd: Path, env: dict[str, str], timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(wheel path, the clean venv's bin folder, an environment without the checkout on any path)."""
    tmp = tmp_path_factory.mktemp("wheel")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", resources.CACHE_ENV)}
    env |= {"HOME": str(tmp / "home"), "XDG_CACHE_HOME": str(tmp / "xdg"), "PIP_CACHE_DIR": _pip_cache()}
    built = _run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp / "dist"), str(CHECKOUT)],
        tmp,
        env,
        PIP_TIMEOUT_S,
    )
    assert built.returncode == 0, built.stderr
    (wheel,) = (tmp / "dist").glob("pickdemo-*.whl")
    venv.create(tmp / "venv", with_pip=True)
    bin_dir = tmp / "venv" / "bin"
    done = _run([str(bin_dir / "python"), "-m", "pip", "install", "-q", str(wheel)], tmp, env, PIP_TIMEOUT_S)
    assert done.returncode == 0, done.stderr
    return wheel, bin_dir, env


def _pip_cache() -> str:
    """The pip cache of the user running the tests (the clean venv reuses downloaded wheels)."""
    out = subprocess.run([sys.executable, "-m", "pip", "cache", "dir"], capture_output=True, text=True)
    return out.stdout.strip() or str(Path.home() / ".cache" / "pip")


def test_the_wheel_carries_the_data_and_nothing_of_the_checkout_besides(installed):
    wheel, _, _ = installed
    names = set(zipfile.ZipFile(wheel).namelist())
    shipped = {f"pipeline/{resources.DATA_SUBDIR}/{p.as_posix()}" for p in resources.shipped_files(CHECKOUT)}
    assert shipped <= names
    tops = {n.split("/")[0] for n in names}
    assert tops == {"pipeline", next(t for t in tops if t.endswith(".dist-info"))}
    assert not any("/build/" in n or n.startswith("tests/") for n in names)


def test_run_and_bench_work_from_an_empty_directory(installed, tmp_path):
    _, bin_dir, env = installed
    cwd = tmp_path / "empty"
    cwd.mkdir()
    where = _run([str(bin_dir / "python"), "-c", "import pipeline.resources as r; print(r.data_root())"], cwd, env)
    assert where.returncode == 0 and "site-packages" in where.stdout, where.stderr
    run = _run([str(bin_dir / "pickdemo"), "run", "--seed", "0", "--json"], cwd, env)
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout)
    assert report["success"] is True
    assert Path(report["log_dir"]).parent == cwd / "logs" and (Path(report["log_dir"]) / "report.json").is_file()
    out = cwd / "bench"
    bench = _run(
        [str(bin_dir / "pickdemo"), "bench", "--objects", "scalpel,pliers", "--trials", "1", "--workers", "2"]
        + ["--out", str(out), "--json"],
        cwd,
        env,
    )
    assert bench.returncode == 0, bench.stderr
    summary = json.loads(bench.stdout)
    assert summary["overall"]["trials"] == 2 and len(list((out / "trials").glob("*.json"))) == 2
    # Generated object files went to the user cache, not into site-packages.
    assert list((Path(env["XDG_CACHE_HOME"]) / "pickdemo").glob("scalpel-*"))
    assert not list(Path(where.stdout.strip()).glob("objects/build"))


def test_the_shipped_examples_resolve_from_an_empty_directory(installed, tmp_path):
    """The README's example paths name the shipped files when the current folder has none."""
    _, bin_dir, env = installed
    cwd = tmp_path / "empty2"
    cwd.mkdir()
    pickdemo = str(bin_dir / "pickdemo")
    detect = _run([pickdemo, "detect", "objects/images/pliers.png", "--json"], cwd, env)
    assert detect.returncode == 0 and json.loads(detect.stdout)["found"], detect.stderr
    spec = _run([pickdemo, "run", "--object", "objects/specs/pliers.yaml", "--json"], cwd, env)
    assert spec.returncode in (0, 1) and "not found" not in spec.stderr, spec.stderr
    config = _run([pickdemo, "detect", "objects/images/pliers.png", "--config", "configs/default.yaml"], cwd, env)
    assert config.returncode == 0, config.stderr


def test_every_shipped_robot_finds_its_meshes_in_the_installed_packages(installed, tmp_path):
    """Each shipped spec (its URDF and meshes inside example-robot-data or the wheel) passes every
    check of the cell, from an empty folder: no spec needs an absolute path."""
    _, bin_dir, env = installed
    cwd = tmp_path / "empty3"
    cwd.mkdir()
    for name in resources.shipped_robots():
        check = _run([str(bin_dir / "pickdemo"), "robots", "check", name], cwd, env)
        assert check.returncode == 0 and "all checks passed" in check.stdout, (name, check.stdout, check.stderr)


@pytest.mark.parametrize(
    "urdf",
    ["package://ur_description/urdf/ur3_robot.urdf", "package://kinova_description/robots/kinova.urdf"],
)
def test_a_generated_spec_finds_its_meshes_in_the_installed_packages(installed, tmp_path, urdf):
    """``robots init`` from a package path, in the wheel's venv and an empty folder: the spec it
    writes names no absolute path, and every check passes from another empty folder."""
    _, bin_dir, env = installed
    cwd, other = tmp_path / "empty4", tmp_path / "empty5"
    cwd.mkdir()
    other.mkdir()
    init = _run([str(bin_dir / "pickdemo"), "robots", "init", urdf, "--out", "arm.yaml"], cwd, env)
    assert init.returncode == 0, init.stderr
    text = (cwd / "arm.yaml").read_text()
    assert str(tmp_path) not in text and "site-packages" not in text, text
    (other / "arm.yaml").write_text(text)
    check = _run([str(bin_dir / "pickdemo"), "robots", "check", "arm.yaml"], other, env)
    assert check.returncode == 0 and "PASS meshes" in check.stdout, (check.stdout, check.stderr)
