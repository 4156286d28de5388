"""``pickdemo objects list|build|check|sheet|generate``: the objects, their files and their checks.

* ``list``: registered names with size, mass, holes and whether the cache is current.
* ``build [NAME ...] [--force]``: generate (or reuse) meshes and URDFs in the object cache (``objects/build/`` in a checkout).
* ``check [NAME|PATH ...]``: verify objects (all registered ones by default); exit 1 if any fails.
* ``sheet [--out PNG]``: contact sheet of every object as the camera sees it, with the detector's grasp.
* ``generate [--count N] [--seed S] [--out PNG]``: build the seeded random primitives
  ``primitive_S`` .. ``primitive_<S+N-1>`` (:mod:`pipeline.objects.primitives`) and list them; with
  ``--out``, also their contact sheet.

Objects are named like ``--object`` everywhere: a registered name, ``primitive_<N>``, a ``.urdf``
path, or an ``.obj``/``.stl`` path scaled by ``--scale`` (default ``objects.mesh_scale``).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

from .. import atomic
from ..errors import EXIT_OK, EXIT_TASK_FAILED, InputError
from .common import add_config_arguments, info, print_json, settings_from

NAME = "objects"
ACTIONS = ("list", "build", "check", "sheet", "generate")
DEFAULT_SHEET = Path("logs") / "objects_contact_sheet.png"
#: ``generate``: how many primitives, from which seed, unless given.
DEFAULT_GENERATE_COUNT = 10
DEFAULT_GENERATE_SEED = 0


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("action", choices=ACTIONS, help="what to do")
    p.add_argument("objects", nargs="*", metavar="NAME|PATH", help="objects (default: every registered one)")
    p.add_argument(
        "--object",
        dest="extra",
        action="append",
        default=[],
        metavar="NAME|PATH",
        help="an object: registered name, URDF, or OBJ/STL mesh (repeatable)",
    )
    p.add_argument("--scale", type=float, metavar="S", help="metres per unit of an OBJ/STL mesh (objects.mesh_scale)")
    p.add_argument("--force", action="store_true", help="build: rebuild even if the cache is current")
    p.add_argument(
        "--out", metavar="PNG", help=f"sheet: output image (default {DEFAULT_SHEET}); generate: contact sheet"
    )
    p.add_argument(
        "--count",
        type=int,
        default=DEFAULT_GENERATE_COUNT,
        metavar="N",
        help=f"generate: how many primitives (default {DEFAULT_GENERATE_COUNT})",
    )
    p.add_argument(
        "--seed",
        type=int,
        default=DEFAULT_GENERATE_SEED,
        metavar="S",
        help=f"generate: the first seed (default {DEFAULT_GENERATE_SEED})",
    )
    add_config_arguments(p)
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def _settings(args: argparse.Namespace):
    settings = settings_from(args)
    if args.scale is not None:
        if not 0 < args.scale <= 1000:  # also NaN and inf
            raise InputError(f"--scale {args.scale:g}: must be positive, at most 1000 (metres per mesh unit)")
        settings = settings.model_copy(
            update={"objects": settings.objects.model_copy(update={"mesh_scale": args.scale})}
        )
    return settings


def _refs(args: argparse.Namespace) -> list[str]:
    from ..objects import names

    refs = list(args.objects) + list(args.extra)
    return refs or list(names())


def run(args: argparse.Namespace) -> int:
    if args.out is not None and args.action in ("sheet", "generate"):
        atomic.check_output_file(args.out, "--out", atomic.IMAGE_SUFFIXES)
    settings = _settings(args)
    actions = {"list": _list, "build": _build, "check": _check, "sheet": _sheet, "generate": _generate}
    return actions[args.action](args, settings)


def _list(args, settings) -> int:
    from ..objects import PAPER_OBJECTS, catalog
    from ..objects.cache import cached

    rows: list[dict[str, Any]] = []
    for name in catalog.names():
        spec = catalog.spec(name)
        hit = cached(spec, catalog.build_dir())
        rows.append(
            {
                "name": name,
                "description": spec.description,
                "paper": name in PAPER_OBJECTS,
                "thickness_m": spec.thickness_m,
                "built": hit is not None,
                "mass_kg": hit.mass_kg if hit else None,
                "holes": hit.n_holes if hit else None,
                "hash": spec.content_hash()[:12],
            }
        )
    if args.json:
        print_json({"objects": rows, "count": len(rows)})
        return EXIT_OK
    print(f"{'name':16s} {'paper':5s} {'t mm':>5s} {'mass g':>7s} {'holes':>5s}  description")
    for r in rows:
        mass = f"{r['mass_kg'] * 1000:7.1f}" if r["mass_kg"] is not None else f"{'-':>7s}"
        holes = f"{r['holes']:5d}" if r["holes"] is not None else "    -"
        print(
            f"{r['name']:16s} {'yes' if r['paper'] else '':5s} {r['thickness_m'] * 1000:5.1f} {mass} {holes}  {r['description']}"
        )
    unbuilt = [r["name"] for r in rows if not r["built"]]
    if unbuilt:  # their mass and holes come from the built meshes
        print(
            f"-: not built yet ({len(unbuilt)}); `pickdemo objects build` builds them (a run builds its object itself)"
        )
    return EXIT_OK


def _build(args, settings) -> int:
    from ..objects import catalog
    from ..objects.cache import build
    from ..objects.source import resolve

    t0 = time.perf_counter()
    out = []
    for ref in _refs(args):
        if ref in catalog.names():
            asset, built = build(catalog.spec(ref), catalog.build_dir(), force=args.force)
        else:
            asset, built = resolve(ref, settings.objects), False
        out.append(asset.summary() | {"rebuilt": built})
        if not args.json:
            state = "built " if built else "cached" if asset.source == "catalog" else "ready "
            info(f"{asset.name:16s} {state}  {asset.urdf_path}")
    elapsed = time.perf_counter() - t0
    if args.json:
        print_json({"objects": out, "time_s": elapsed})
    else:
        info(f"{len(out)} objects ready in {elapsed:.2f} s")
    return EXIT_OK


def _check(args, settings) -> int:
    from ..objects.checks import new_world, robot_hand, verify
    from ..objects.source import resolve

    t0 = time.perf_counter()
    hand = robot_hand(settings)
    reports = []
    with new_world(settings, supersample=1) as world:
        for ref in _refs(args):
            asset = resolve(ref, settings.objects)
            spec = _spec_of(ref, asset)
            reports.append(verify(asset, spec, settings, world, hand))
            if not args.json:
                r = reports[-1]
                info(f"checked {r.name}: {'ok' if r.passed else 'FAILED: ' + '; '.join(r.failures)}")
    passed = all(r.passed for r in reports)
    elapsed = time.perf_counter() - t0
    if args.json:
        print_json(
            {"passed": passed, "objects": [r.to_json() for r in reports], "time_s": elapsed, "hand": asdict(hand)}
        )
    else:
        _print_table(reports)
        print(f"{sum(r.passed for r in reports)}/{len(reports)} objects pass ({elapsed:.1f} s)")
    return EXIT_OK if passed else EXIT_TASK_FAILED


def _spec_of(ref: str, asset):
    """The spec an asset was built from (registered or a .yaml path), else None."""
    from ..objects import catalog
    from ..objects.spec import load_spec

    if asset.source != "catalog":
        return None
    return catalog.spec(ref) if ref in catalog.names() else load_spec(Path(ref))


def _fmt(report, name: str, scale: float, spec: str) -> str:
    item = report.item(name)
    if item is None or item.value is None:
        return "-"
    return format(item.value * scale, spec)


def _print_table(reports) -> None:
    head = (
        f"{'object':16s} {'mass g':>7s} {'pieces':>6s} {'holes':>5s} {'rays':>4s} {'finger':>6s} "
        f"{'narrow mm':>9s} {'settle s':>8s} {'drift mm':>8s} {'IoU':>6s}  result"
    )
    print(head)
    for r in reports:
        mass = r.summary.get("mass_kg")
        print(
            f"{r.name:16s} {f'{mass * 1000:.1f}' if mass else '-':>7s} {r.summary['collision_pieces']:6d} "
            f"{r.summary['holes']:5d} {_fmt(r, 'hole_rays', 1, '.0f'):>4s} {_fmt(r, 'finger_holes', 1, '.0f'):>6s} "
            f"{_fmt(r, 'grip_section', 1000, '.1f'):>9s} {_fmt(r, 'settle', 1, '.3f'):>8s} "
            f"{_fmt(r, 'drift', 1000, '.3f'):>8s} "
            f"{_fmt(r, 'mask_iou', 1, '.4f'):>6s}  {'ok' if r.passed else 'FAIL ' + '; '.join(r.failures)}"
        )


def _write_sheet(assets, settings, out: Path):
    """Lay each asset under the camera, detect, and write the contact sheet to ``out``; the entries."""
    from ..objects.checks import new_world
    from ..runs.sheet import capture_detections, contact_sheet

    with new_world(settings) as world:
        entries = capture_detections(world, assets, settings)
    atomic.write_image(out, contact_sheet(entries))
    return entries


def _sheet(args, settings) -> int:
    from ..objects.source import resolve

    assets = [resolve(ref, settings.objects) for ref in _refs(args)]
    out = Path(args.out) if args.out else DEFAULT_SHEET
    entries = _write_sheet(assets, settings, out)
    found = {e.name: e.grasp.found for e in entries}
    if args.json:
        print_json({"sheet": str(out), "objects": [{"name": e.name} | e.grasp.to_json() for e in entries]})
    else:
        info(
            f"contact sheet of {len(entries)} objects written to {out} "
            f"(grasp found for {sum(found.values())}/{len(found)})"
        )
    return EXIT_OK


def _generate(args, settings) -> int:
    from ..objects import primitives

    if args.objects or args.extra:
        raise InputError("generate takes no object names (use --count N --seed S)")
    if args.count < 1:
        raise InputError(f"--count {args.count}: must be at least 1")
    if args.seed < 0:
        raise InputError(f"--seed {args.seed}: must be a non-negative integer")
    t0 = time.perf_counter()
    rows, assets = [], []
    root = primitives.primitives_dir()
    for seed in range(args.seed, args.seed + args.count):
        spec = primitives.generate(seed)
        asset, built = primitives.build(spec, root)
        assets.append(asset)
        rows.append(spec.to_json() | {"urdf": str(asset.urdf_path), "hash": asset.content_hash[:12], "rebuilt": built})
    elapsed = time.perf_counter() - t0
    out = Path(args.out) if args.out else None
    if out is not None:
        _write_sheet(assets, settings, out)
        info(f"contact sheet of {len(assets)} primitives written to {out}")
    if args.json:
        print_json(
            {
                "objects": rows,
                "count": len(rows),
                "first_seed": args.seed,
                "sheet": None if out is None else str(out),
                "time_s": elapsed,
            }
        )
        return EXIT_OK
    _print_primitives(rows)
    info(f"{len(rows)} primitives ready in {elapsed:.2f} s under {root}")
    return EXIT_OK


def _print_primitives(rows: list[dict]) -> None:
    print(
        f"{'name':16s} {'kind':9s} {'pose':8s} {'section mm':>10s} {'length mm':>9s} {'height mm':>9s} "
        f"{'mass g':>7s}  colour"
    )
    for r in rows:
        rgb = "#" + "".join(f"{round(c * 255):02x}" for c in r["rgba"][:3])
        print(
            f"{r['name']:16s} {r['kind']:9s} {r['pose']:8s} {r['section_m'] * 1000:10.1f} "
            f"{r['length_m'] * 1000:9.1f} {r['height_m'] * 1000:9.1f} {r['mass_kg'] * 1000:7.1f}  {r['colour']} {rgb}"
        )
