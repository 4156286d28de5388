"""The on-disk cache of measured robot descriptions: same result hit or miss, no yourdfpy on a hit,
never stale, never an error."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from pipeline.resources import CACHE_ENV
from pipeline.robot import description_cache
from pipeline.robot.description import load_description, urdf_model
from pipeline.robot.spec import load_spec

PANDA = "robots/panda.yaml"


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    return tmp_path / "robots"


def test_a_cached_description_is_the_measured_one_to_the_last_bit(cache):
    spec = load_spec(PANDA)
    fresh = load_description(spec)
    assert len(list(cache.glob("*.json"))) == 1
    again = load_description(spec)
    assert again.gripper == fresh.gripper and dict(again.joints) == dict(fresh.joints)
    assert again.urdf_xml == fresh.urdf_xml
    assert again.joint_limits("panda_joint4") == fresh.joint_limits("panda_joint4")


def test_a_start_with_a_warm_cache_imports_neither_yourdfpy_nor_trimesh(cache):
    load_description(load_spec(PANDA))  # warm
    code = (
        "import sys\n"
        "from pipeline.robot.description import load_robot_description\n"
        f"d = load_robot_description({PANDA!r})\n"
        "assert d.gripper.max_opening_m > 0.07\n"
        "print(sorted(m for m in ('yourdfpy', 'trimesh', 'scipy') if m in sys.modules))\n"
    )
    env = dict(os.environ, **{CACHE_ENV: str(cache.parent)})
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.strip() == "[]"


def test_a_changed_spec_or_mesh_is_measured_again(cache, tmp_path):
    spec = load_spec(PANDA)
    desc = load_description(spec)
    key = description_cache.key(spec.model_dump_json(), desc.root, desc.root / spec.arm.urdf)
    assert description_cache.read(key) is not None
    other = spec.model_copy(update={"name": "panda_copy"})
    assert description_cache.key(other.model_dump_json(), desc.root, desc.root / spec.arm.urdf) != key
    (entry_file,) = cache.glob("*.json")
    stored = json.loads(entry_file.read_text())
    mesh = next(iter(stored["meshes"]))
    stored["meshes"][mesh][1] += 1  # the mesh file's time as if it had been rewritten
    entry_file.write_text(json.dumps(stored))
    assert description_cache.read(key) is None
    assert load_description(spec).gripper == desc.gripper  # measured again and stored afresh
    assert description_cache.read(key) is not None


def test_a_corrupt_entry_or_an_unwritable_cache_is_only_a_slower_start(cache, monkeypatch, tmp_path):
    spec = load_spec(PANDA)
    desc = load_description(spec)
    (entry_file,) = cache.glob("*.json")
    entry_file.write_text("{not json")
    assert load_description(spec).gripper == desc.gripper
    blocked = tmp_path / "file"
    blocked.write_text("a file where the cache folder would be")
    monkeypatch.setenv(CACHE_ENV, str(blocked))
    assert load_description(spec).gripper == desc.gripper


def test_the_yourdfpy_model_is_still_there_for_code_that_walks_links():
    urdf = urdf_model(load_description(load_spec(PANDA)))
    assert "panda_hand" in urdf.link_map and "panda_finger_joint1" in urdf.joint_map
