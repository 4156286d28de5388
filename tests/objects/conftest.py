"""Fixtures for the object tests: a private build folder, a headless world, the hand (``settings``
comes from tests/conftest.py)."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.objects import catalog
from pipeline.objects.cache import build
from pipeline.objects.checks import new_world, robot_hand


@pytest.fixture(scope="session")
def build_root(tmp_path_factory):
    """Every registered object built once into a private folder (tests never touch objects/build)."""
    root = tmp_path_factory.mktemp("objects_build")
    for name in catalog.names():
        build(catalog.spec(name), root)
    return root


@pytest.fixture(scope="session")
def assets(build_root):
    return {name: build(catalog.spec(name), build_root)[0] for name in catalog.names()}


@pytest.fixture(scope="module")
def world(settings):
    w = new_world(settings, supersample=1)
    yield w
    w.close()


@pytest.fixture(scope="session")
def hand(settings):
    return robot_hand(settings)


@pytest.fixture
def rng():
    return np.random.default_rng(7)
