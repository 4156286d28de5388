"""pipeline.resources: where the shipped data lives, in a checkout and in a staged (installed-like) package."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from pipeline import resources
from pipeline.objects import catalog
from pipeline.settings import default_config, load_settings


def test_a_checkout_reads_its_top_level_folders():
    root = resources.data_root()
    assert resources.in_checkout()
    assert root == Path(resources.__file__).resolve().parent.parent
    assert default_config() == root / "configs" / "default.yaml"
    assert catalog.specs_dir() == root / "objects" / "specs"


def test_the_shipped_files_are_the_configs_robots_specs_and_images_and_not_the_cache():
    rel = {p.as_posix() for p in resources.shipped_files(resources.data_root())}
    assert "configs/default.yaml" in rel and "robots/panda.yaml" in rel and "objects/README.md" in rel
    specs = {f"objects/specs/{n}.yaml" for n in catalog.names()}
    assert specs <= rel and len(specs) >= 10
    assert "objects/images/scissors.png" in rel
    assert not any(p.startswith("objects/build") or p.endswith(".py") for p in rel)


def test_the_object_cache_follows_the_environment_variable(monkeypatch, tmp_path):
    monkeypatch.setenv(resources.CACHE_ENV, str(tmp_path / "c"))
    assert resources.cache_root() == tmp_path / "c"
    assert catalog.build_dir() == tmp_path / "c"
    monkeypatch.delenv(resources.CACHE_ENV)
    assert resources.cache_root() == resources.data_root() / "objects" / "build"  # a checkout


def test_locate_prefers_a_shipped_file_then_the_current_directory(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    assert resources.locate("robots/panda.yaml") == resources.data_root() / "robots" / "panda.yaml"
    (tmp_path / "mine.yaml").write_text("x: 1\n")
    assert resources.locate("mine.yaml") == tmp_path / "mine.yaml"
    assert resources.locate(tmp_path / "abs.yaml") == tmp_path / "abs.yaml"


def _python(code: str, pythonpath: Path, cwd: Path, env_extra: dict[str, str] | None = None) -> str:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"} | {"PYTHONPATH": str(pythonpath)}
    env |= env_extra or {}
    # -S keeps the checkout's editable install (a site-packages .pth) off the path: only the staged copy.
    done = subprocess.run(
        [sys.executable, "-S", "-c", code], cwd=cwd, env=env, capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_a_staged_package_carries_its_data_and_needs_no_checkout(tmp_path):
    staged = resources.stage_package(tmp_path / "stage")
    assert staged == tmp_path / "stage" / "pipeline"
    assert (staged / resources.DATA_SUBDIR / "configs" / "default.yaml").is_file()
    assert not list(staged.rglob("__pycache__"))
    shipped = {p.as_posix() for p in resources.shipped_files(resources.data_root())}
    assert {p.as_posix() for p in resources.shipped_files(staged / resources.DATA_SUBDIR)} == shipped
    # Only the standard library is needed to find the data: the staged copy answers for itself.
    out = _python(
        "import json, pipeline.resources as r; "
        "print(json.dumps([str(r.data_root()), r.in_checkout(), str(r.cache_root())]))",
        tmp_path / "stage",
        tmp_path,
        {"XDG_CACHE_HOME": str(tmp_path / "xdg")},
    )
    root, in_checkout, cache = json.loads(out)
    assert Path(root) == staged / resources.DATA_SUBDIR and not in_checkout
    assert Path(cache) == tmp_path / "xdg" / "pickdemo"


def test_a_missing_data_folder_is_a_config_error_not_a_traceback(tmp_path):
    staged = resources.stage_package(tmp_path / "stage")
    (staged / resources.DATA_SUBDIR / "configs" / "default.yaml").unlink()
    code = (
        "import pipeline.resources as r\n"
        "try:\n    r.data_root()\nexcept r.DataNotFound as e:\n    print('missing:', e)\n"
    )
    assert "configs/default.yaml" in _python(code, tmp_path / "stage", tmp_path)


def test_settings_load_from_any_directory(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    assert load_settings().robot.description == "robots/panda.yaml"


@pytest.mark.parametrize("name", ["configs", "robots", "objects"])
def test_every_shipped_folder_is_listed(name):
    assert name in resources.SHIPPED and (resources.data_root() / name).is_dir()
