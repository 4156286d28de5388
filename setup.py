"""Build hook: the wheel carries the checkout's data folders as package data.

``configs/``, ``robots/`` and ``objects/`` stay at the top level of the checkout, where they are
edited; building a wheel copies the files that ship (``pipeline.resources.SHIPPED``) into
``pipeline/_data/``, where :func:`pipeline.resources.data_root` finds them. All other metadata is
in pyproject.toml.
"""

import importlib.util
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent


def _resources():
    # Loaded by file path: importing the package would need its dependencies at build time.
    spec = importlib.util.spec_from_file_location("_pickdemo_resources", ROOT / "pipeline" / "resources.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class BuildPyWithData(build_py):
    """build_py, then the shipped data into ``<build_lib>/pipeline/_data`` (not for editable
    installs, which read the checkout's folders directly)."""

    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):
            return
        res = _resources()
        copied = res.copy_shipped(ROOT, Path(self.build_lib) / res.PACKAGE / res.DATA_SUBDIR)
        if not copied:
            raise SystemExit("setup.py: no data files found to ship (configs/, robots/, objects/)")


setup(cmdclass={"build_py": BuildPyWithData})
