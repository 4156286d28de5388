"""Where a robot spec's files are: its URDF, its SRDF and the meshes ``package://`` names.

- ``arm.distribution`` (a pip distribution): ``share_dir`` inside it, or without one the
  distribution's own package folder (``cmeel.prefix/share/<name>`` for example-robot-data);
- ``arm.urdf`` as ``package://<pkg>/<path>`` or ``<distribution>:<path>``: found in the installed
  distributions (:func:`pipeline.resources.installed_file`);
- a file URDF: as given (made absolute from the spec's folder), ``package://`` from
  ``arm.package_dir`` (default: the URDF's folder's parent).

A ``package://`` mesh that folder does not hold is looked up in the installed distributions, so a
spec never needs an absolute path into one machine's environment.
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path, PurePosixPath

from .. import resources
from ..errors import ConfigError
from .spec import RobotSpec

PACKAGE_PREFIX = "package://"


def share_root(spec: RobotSpec) -> Path:
    """The folder ``package://`` URIs resolve into first (module notes; a URI it does not hold is
    looked up in the installed distributions, :func:`pipeline.resources.installed_file`):

    - ``arm.distribution``: its ``share_dir``, or without one the distribution's own package folder
      (``cmeel.prefix/share/<name>`` for example-robot-data);
    - an ``arm.urdf`` of the form ``package://<pkg>/<path>`` or ``<distribution>:<path>``: that
      package's folder holding the file;
    - a file URDF: ``arm.package_dir`` (default: the URDF's folder's parent)."""
    arm = spec.arm
    if arm.distribution is not None:
        if arm.share_dir is None:
            folders = resources.package_folders(arm.distribution)
            if not folders:
                raise ConfigError(f"robot {spec.name}: pip distribution {arm.distribution!r} is not installed")
            return folders[0]
        try:
            dist = importlib.metadata.distribution(arm.distribution)
        except importlib.metadata.PackageNotFoundError:
            raise ConfigError(f"robot {spec.name}: pip distribution {arm.distribution!r} is not installed") from None
        root = Path(str(dist.locate_file(arm.share_dir)))
        if not root.is_dir():
            raise ConfigError(f"robot {spec.name}: {arm.share_dir} not found in {arm.distribution}")
        return root
    split = resources.split_installed(arm.urdf)
    if split is not None:
        path = _installed(spec, arm.urdf)
        rest = PurePosixPath(split[1])
        return path.parents[len(rest.parts) - 1] if arm.package_dir is None else Path(arm.package_dir)
    root = Path(arm.package_dir) if arm.package_dir else Path(arm.urdf).parent.parent
    if not root.is_dir():
        raise ConfigError(f"robot {spec.name}: package folder not found: {root}")
    return root


def _installed(spec: RobotSpec, ref: str) -> Path:
    path = resources.installed_file(ref)
    if path is None:
        name = (resources.split_installed(ref) or ("?", ""))[0]
        where = "is not installed" if not resources.package_folders(name) else "does not hold it"
        raise ConfigError(f"robot {spec.name}: {ref} not found: package {name!r} {where}")
    return path


def arm_file(spec: RobotSpec, root: Path, relative: str) -> Path:
    """A file the arm names (``urdf``, ``srdf``): inside ``root`` for a distribution, in an installed
    distribution for ``package://`` or ``<distribution>:`` references, else as given."""
    if spec.arm.distribution is not None:
        return root / relative
    if resources.split_installed(relative) is not None:
        return _installed(spec, relative)
    return Path(relative)


def resolve_package_uri(uri: str, root: Path) -> str:
    """``package://<pkg>/a/b`` -> ``<root>/a/b`` (absolute) when that file exists, else the file in
    the installed distributions (:func:`pipeline.resources.installed_file`), else ``<root>/a/b``
    (reported missing by the caller); other paths are returned unchanged."""
    if not uri.startswith(PACKAGE_PREFIX):
        return uri
    _, _, rest = uri[len(PACKAGE_PREFIX) :].partition("/")
    local = root / rest
    if local.exists():
        return str(local)
    found = resources.installed_file(uri)
    return str(local if found is None else found)


__all__ = ["PACKAGE_PREFIX", "arm_file", "resolve_package_uri", "share_root"]
