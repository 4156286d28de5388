"""A held-out set of objects that nobody here shaped, and the benches that judge the cell on them.

``python -m tools.heldout build [--set heldout|dev] [--out DIR]`` finds (or fetches) the files and
writes ``DIR/<set>/objects.txt`` (one path a line) and ``manifest.json`` (each object's source and
what is odd about it). ``python -m tools.heldout pick|clear ...`` runs the benches of issue 31 on
them (``pickdemo bench`` and ``pickdemo clear`` as a user would call them) and prints the figures.

Where the objects come from, as their publishers ship them (physics, colours and all):

* **pybullet_data** (installed with pybullet): the ``random_urdfs`` blobs (a seeded draw of 1000;
  every one has ``ixx = iyy = 1 kg m^2, izz = 0`` for 0.1 kg and ``contact_erp`` 1) and the named
  objects that fit an 80 mm gripper (duck, lego brick, jenga block, domino, small cube, block; their
  inertia is 1 kg m^2 about each axis, for 0.025-0.1 kg);
* **robosuite's** object meshes (``pip download robosuite``, the wheel's ``models/assets/objects``;
  not installed): bread, can, lemon, milk, cereal box and bottle, each written as a plain URDF the
  way a user converts an MJCF (its mesh, its density times the mesh volume, its sliding friction,
  the mean colour of its texture, no rolling friction);
* **made for this test** (not by the project's builders): plain URDFs of table-coloured boxes
  (white and light grey on the white table) and lying round things (a rod, a roll, a bottle of two
  ``<cylinder>``s), none with rolling friction.

The ``dev`` set draws other blobs and other sizes, to debug on; the ``heldout`` set is never tuned
on. Which object is in which set is fixed by :data:`SET_SEEDS`, not by how the cell does on it.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import zipfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import cast

import numpy as np

from tools.stamp import stamp

SET_SEEDS = {"heldout": 31031, "dev": 4242}
"""The seed that draws each set's blobs and test sizes."""

N_BLOBS = 16
"""random_urdfs blobs per set (of 1000)."""

PYBULLET_NAMED = (
    "duck_vhacd.urdf",
    "lego/lego.urdf",
    "jenga/jenga.urdf",
    "domino/domino.urdf",
    "cube_small.urdf",
    "block.urdf",
)
"""pybullet_data objects that fit a Panda's 80 mm opening (teddy, mug, soccer ball are wider)."""

ROBOSUITE = {  # name: (mesh, MJCF scale, density kg/m^3, sliding friction, texture)
    "bread": ("bread.stl", (0.8, 0.8, 0.8), 50.0, 0.95, "bread.png"),
    "can": ("can.stl", (1.0, 1.0, 1.0), 100.0, 0.95, "can.png"),
    "lemon": ("lemon.stl", (1.5, 1.0, 1.0), 50.0, 0.95, "lemon.png"),
    "milk": ("milk.stl", (0.9, 0.9, 0.9), 100.0, 0.95, "ceramic.png"),
    "cereal": ("cereal.stl", (1.0, 1.0, 1.0), 150.0, 0.95, "cereal.png"),
    "bottle": ("bottle.stl", (1.0, 1.0, 1.0), 50.0, 0.95, "glass.png"),
}
"""robosuite's objects (models/assets/objects/<name>.xml) as its MJCF gives them."""

ROBOSUITE_VERSION = "1.5.2"


def _pybullet_data() -> Path:
    import pybullet_data

    return Path(pybullet_data.getDataPath())


def _fetch_robosuite(cache: Path) -> Path:
    """robosuite's object assets, unpacked from its wheel (downloaded once into ``cache``)."""
    root = cache / f"robosuite-{ROBOSUITE_VERSION}"
    assets = root / "robosuite/models/assets/objects"
    textures = {f"robosuite/models/assets/textures/{t[4]}" for t in ROBOSUITE.values()}
    if assets.is_dir() and all((root / t).is_file() for t in textures):
        return assets
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(
            [sys.executable, "-m", "pip", "download", "--no-deps", "-q", "-d", tmp, f"robosuite=={ROBOSUITE_VERSION}"],
            check=True,
        )
        (wheel,) = Path(tmp).glob("robosuite-*.whl")
        with zipfile.ZipFile(wheel) as z:
            for name in z.namelist():
                if name in textures or (name.startswith("robosuite/models/assets/objects/") and not name.endswith("/")):
                    z.extract(name, root)
    return assets


def _texture_rgb(path: Path) -> tuple[float, float, float]:
    import cv2

    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        return (0.5, 0.5, 0.5)
    b, g, r = img.reshape(-1, 3).mean(axis=0) / 255.0
    return (float(r), float(g), float(b))


def _link(
    name: str, visual: tuple[str, str], collision: tuple[str, str], mass: float, inertia, rgba, friction: float
) -> str:
    ixx, iyy, izz = inertia
    return f"""<robot name="{name}">
  <link name="{name}">
    <contact><lateral_friction value="{friction:.4g}"/></contact>
    <inertial><origin xyz="0 0 0"/><mass value="{mass:.6g}"/>
      <inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/></inertial>
    <visual><origin xyz="0 0 0" rpy="{visual[1]}"/><geometry>{visual[0]}</geometry>
      <material name="c"><color rgba="{" ".join(f"{c:.3g}" for c in rgba)}"/></material></visual>
    <collision><origin xyz="0 0 0" rpy="{collision[1]}"/><geometry>{collision[0]}</geometry></collision>
  </link>
</robot>
"""


def _robosuite_urdfs(assets: Path, out: Path) -> list[tuple[Path, str]]:
    import trimesh

    made = []
    for name, (mesh_file, scale, density, friction, texture) in ROBOSUITE.items():
        mesh = cast("trimesh.Trimesh", trimesh.load(assets / "meshes" / mesh_file, force="mesh"))
        mesh.apply_scale(scale)
        solid = mesh if mesh.is_watertight else mesh.convex_hull
        mass = density * solid.volume
        com = solid.center_mass
        mesh.apply_translation(-com)
        inertia = np.diag(solid.moment_inertia) * density  # trimesh: unit density, about the centre of mass
        target = out / f"rs_{name}"
        target.mkdir(parents=True, exist_ok=True)
        mesh.export(target / f"rs_{name}.stl")
        rgba = (*_texture_rgb(assets.parent / "textures" / texture), 1.0)
        geo = (f'<mesh filename="rs_{name}.stl"/>', "0 0 0")
        (target / f"rs_{name}.urdf").write_text(_link(f"rs_{name}", geo, geo, mass, inertia, rgba, friction))
        made.append((target / f"rs_{name}.urdf", f"robosuite {name}: {mass * 1000:.0f} g, density {density:g}"))
    return made


def _box_inertia(m: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    return (m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12)


def _made_for_test(out: Path, rng: np.random.Generator) -> list[tuple[Path, str]]:
    """Table-coloured boxes and lying cylinders, plain URDFs with sizes drawn by ``rng``."""
    made = []
    boxes = {
        "white_box": ((0.100, 0.030, 0.020), (1.0, 1.0, 1.0)),
        "grey_bar": ((0.12, 0.022, 0.018), (0.82, 0.82, 0.82)),
    }
    for name, (nominal, rgb) in boxes.items():
        size = tuple(float(s * rng.uniform(0.9, 1.1)) for s in nominal)
        mass = 700.0 * float(np.prod(size))
        geo = (f'<box size="{size[0]:.4f} {size[1]:.4f} {size[2]:.4f}"/>', "0 0 0")
        path = out / name / f"{name}.urdf"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(_link(name, geo, geo, mass, _box_inertia(mass, *size), (*rgb, 1.0), 0.8))
        made.append(
            (path, f"made for this test: {name} {size[0] * 1000:.0f} x {size[1] * 1000:.0f} x {size[2] * 1000:.0f} mm")
        )
    lying = "1.5708 0 0"
    cyl = {
        "test_rod": (float(rng.uniform(0.005, 0.007)), float(rng.uniform(0.10, 0.14)), 7800.0),
        "test_roll": (float(rng.uniform(0.016, 0.02)), float(rng.uniform(0.08, 0.11)), 400.0),
    }
    for name, (r, length, density) in cyl.items():
        mass = density * np.pi * r * r * length
        ia = mass * (3 * r * r + length * length) / 12
        geo = (f'<cylinder radius="{r:.4f}" length="{length:.4f}"/>', lying)
        path = out / name / f"{name}.urdf"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(_link(name, geo, geo, mass, (ia, mass * r * r / 2, ia), (0.3, 0.3, 0.35, 1.0), 0.6))
        made.append((path, f"made for this test: lying cylinder r {r * 1000:.1f} mm, {length * 1000:.0f} mm"))
    r_body, l_body = float(rng.uniform(0.026, 0.032)), float(rng.uniform(0.12, 0.15))
    r_neck, l_neck = 0.011, 0.04
    m_body, m_neck = 0.25, 0.02
    x_neck = (l_body + l_neck) / 2
    x_com = m_neck * x_neck / (m_body + m_neck)
    ia = m_body * r_body**2 / 2
    it = m_body * (3 * r_body**2 + l_body**2) / 12 + m_body * x_com**2 + m_neck * (x_neck - x_com) ** 2
    path = out / "test_bottle" / "test_bottle.urdf"
    path.parent.mkdir(parents=True, exist_ok=True)
    shapes = [(0.0, r_body, l_body, "0.75 0.35 0.1 1"), (x_neck, r_neck, l_neck, "0.1 0.1 0.6 1")]
    parts = "".join(
        f"""    <visual><origin xyz="{x:.4f} 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="{r:.4f}" length="{ln:.4f}"/></geometry>
      <material name="m{k}"><color rgba="{rgba}"/></material></visual>
    <collision><origin xyz="{x:.4f} 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="{r:.4f}" length="{ln:.4f}"/></geometry></collision>
"""
        for k, (x, r, ln, rgba) in enumerate(shapes)
    )
    path.write_text(f"""<robot name="test_bottle">
  <link name="bottle">
    <inertial><origin xyz="{x_com:.4f} 0 0"/><mass value="{m_body + m_neck}"/>
      <inertia ixx="{ia:.4g}" ixy="0" ixz="0" iyy="{it:.4g}" iyz="0" izz="{it:.4g}"/></inertial>
{parts}  </link>
</robot>
""")
    made.append((path, f"made for this test: lying bottle r {r_body * 1000:.0f} mm x {l_body * 1000:.0f} mm"))
    return made


def _dev_meshes(out: Path, rng: np.random.Generator) -> list[tuple[Path, str]]:
    """Kinds the held-out set has from robosuite, made here to debug on (other sizes and masses): a
    rounded fruit, a tall light standing bottle, a carton with a thin fin on top, two flakes on their edges, a flask with a conical shoulder and a loaf, as plain mesh URDFs with no rolling
    friction."""
    import trimesh

    made = []
    fruit = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    fruit.apply_scale([float(rng.uniform(0.025, 0.03)), 0.021, 0.02])
    body = trimesh.creation.cylinder(radius=0.03, height=0.13, sections=48)
    neck = trimesh.creation.cylinder(radius=0.012, height=0.05, sections=32)
    neck.apply_translation([0, 0, 0.09])
    bottle = cast("trimesh.Trimesh", trimesh.util.concatenate([body, neck]))
    bottle.apply_translation([0, 0, -bottle.center_mass[2]])
    tall = trimesh.creation.cylinder(radius=0.026, height=0.15, sections=48)
    tall_neck = trimesh.creation.cylinder(radius=0.01, height=0.03, sections=32)
    tall_neck.apply_translation([0, 0, 0.09])
    tall_bottle = cast("trimesh.Trimesh", trimesh.util.concatenate([tall, tall_neck]))
    tall_bottle.apply_translation([0, 0, -tall_bottle.center_mass[2]])
    carton = trimesh.creation.box(extents=[0.042, 0.042, 0.17])
    gable = trimesh.creation.box(extents=[0.048, 0.048, 0.13])  # a carton with its sealed fin on top
    fin = trimesh.creation.box(extents=[0.0016, 0.046, 0.012])
    fin.apply_translation([0, 0, 0.071])
    gable = cast("trimesh.Trimesh", trimesh.util.concatenate([gable, fin]))
    gable.apply_translation([0, 0, -gable.center_mass[2]])
    loaf = trimesh.creation.box(extents=[0.075, 0.055, 0.045])
    loaf = loaf.subdivide().subdivide()
    flake = trimesh.creation.box(extents=[0.002, 0.019, 0.017])  # a thin flake standing on its edge
    chip = trimesh.creation.box(extents=[0.0012, 0.012, 0.012])  # a smaller one: 1.2 mm, 12 mm square
    # A flask: its body, a conical shoulder and a neck, turned from its profile (radius, height).
    profile = [(0.0, 0.0), (0.032, 0.0), (0.032, 0.11), (0.012, 0.14), (0.012, 0.165), (0.0, 0.165)]
    flask = trimesh.creation.revolve(np.array(profile), sections=48)
    flask.apply_translation([0, 0, -flask.center_mass[2]])
    meshes: tuple[tuple[str, trimesh.Trimesh, float, tuple[float, ...]], ...] = (
        ("dev_fruit", fruit, 300.0, (0.9, 0.6, 0.2, 1.0)),
        ("dev_bottle", bottle, 60.0, (0.2, 0.7, 0.3, 1.0)),
        ("dev_loaf", loaf, 80.0, (0.7, 0.5, 0.3, 1.0)),
        ("dev_fruit_light", fruit, 40.0, (0.9, 0.8, 0.2, 1.0)),  # a few grams, as MJCF densities give
        ("dev_loaf_light", loaf, 30.0, (0.8, 0.6, 0.4, 1.0)),
        ("dev_tall_bottle", tall_bottle, 40.0, (0.3, 0.6, 0.9, 1.0)),  # standing, 18 cm, about 13 g
        ("dev_carton", carton, 90.0, (0.95, 0.95, 0.93, 1.0)),  # standing, 17 cm, near-white
        ("dev_gable", gable, 60.0, (0.85, 0.3, 0.3, 1.0)),  # standing, 14 cm, a 1.6 mm fin on top
        ("dev_flake", flake, 800.0, (0.3, 0.5, 0.8, 1.0)),  # standing on a 2 mm edge, 17 mm tall
        ("dev_chip", chip, 7800.0, (0.5, 0.5, 0.55, 1.0)),  # standing on a 1.2 mm edge, 12 mm tall, steel grey
        ("dev_flask", flask, 40.0, (0.6, 0.8, 0.7, 1.0)),  # standing, 16.5 cm, a conical shoulder, about 17 g
    )
    for name, mesh, density, rgba in meshes:
        target = out / name
        target.mkdir(parents=True, exist_ok=True)
        mesh.export(target / f"{name}.stl")
        mass = density * mesh.convex_hull.volume
        inertia = np.diag(mesh.convex_hull.moment_inertia) * density
        geo = (f'<mesh filename="{name}.stl"/>', "0 0 0")
        (target / f"{name}.urdf").write_text(_link(name, geo, geo, mass, inertia, rgba, 0.9))
        made.append((target / f"{name}.urdf", f"made to debug on: {name} {mass * 1000:.0f} g"))
    return made


def build(which: str, out: Path, cache: Path) -> list[dict]:
    """Find or make the set's objects; write ``out/objects.txt`` and ``out/manifest.json``."""
    rng = np.random.default_rng(SET_SEEDS[which])
    data = _pybullet_data()
    other = "dev" if which == "heldout" else "heldout"
    taken = set(np.random.default_rng(SET_SEEDS[other]).choice(1000, N_BLOBS, replace=False).tolist())
    pool = [i for i in range(1000) if i not in taken]
    blobs = sorted(int(pool[k]) for k in rng.choice(len(pool), N_BLOBS, replace=False))
    entries: list[tuple[Path, str]] = []
    for i in blobs:
        entries.append((data / "random_urdfs" / f"{i:03d}" / f"{i:03d}.urdf", "pybullet_data random_urdfs (izz = 0)"))
    if which == "heldout":
        entries += [(data / rel, "pybullet_data (inertia 1 kg m^2 each axis)") for rel in PYBULLET_NAMED]
        entries += _robosuite_urdfs(_fetch_robosuite(cache), out / "robosuite")
    else:
        entries += _dev_meshes(out / "dev_meshes", rng)
    entries += _made_for_test(out / "made", rng)
    manifest = [{"path": str(p), "note": note} for p, note in entries]
    out.mkdir(parents=True, exist_ok=True)
    (out / "objects.txt").write_text("".join(f"{p}\n" for p, _ in entries))
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1))
    return manifest


def _objects(out: Path, only: str | None) -> list[str]:
    paths = (out / "objects.txt").read_text().split()
    return [p for p in paths if only is None or any(k in Path(p).stem for k in only.split(","))]


def _pickdemo() -> str:
    exe = Path(sys.executable).parent / "pickdemo"
    return str(exe) if exe.exists() else "pickdemo"


def _stamp(folder: Path, argv: list[str]) -> None:
    """``folder/stamp.json``: the commit, date, cores and command a bench's figures come from."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "stamp.json").write_text(json.dumps(stamp("heldout", argv), indent=1))


def pick(args: argparse.Namespace) -> int:
    objs = _objects(args.out / args.set, args.only)
    _stamp(args.bench_out, args.argv)
    cmd = [_pickdemo(), "bench", "--objects", ",".join(objs), "--trials", str(args.trials)]
    cmd += ["--first-seed", str(args.first_seed), "--out", str(args.bench_out), "--json", *args.extra]
    print(" ".join(cmd[:2]), f"... {len(objs)} objects x {args.trials} seeds from {args.first_seed}", file=sys.stderr)
    return subprocess.run(cmd, check=False).returncode


def _clear_scene(args: argparse.Namespace, objs: list[str], seed: int) -> dict:
    rng = np.random.default_rng(seed)
    chosen = [objs[k] for k in rng.choice(len(objs), args.count, replace=False)]
    cmd = [_pickdemo(), "clear", "--objects", ",".join(chosen), "--layout", args.layout, "--seed", str(seed)]
    cmd += ["--out", str(args.bench_out), "--json", *args.extra]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    try:
        return json.loads(proc.stdout)
    except json.JSONDecodeError:
        return {"error": proc.stderr.strip().splitlines()[-1:] or ["no output"], "seed": seed, "n_objects": args.count}


def clear(args: argparse.Namespace) -> int:
    objs = _objects(args.out / args.set, args.only)
    _stamp(args.bench_out, args.argv)
    seeds = range(args.first_seed, args.first_seed + args.scenes)
    with ThreadPoolExecutor(args.workers) as pool:
        reports = list(pool.map(lambda s: _clear_scene(args, objs, s), seeds))
    n = sum(r.get("n_objects", 0) for r in reports)
    cleared = sum(r.get("n_cleared", 0) for r in reports)
    in_hand = sum(1 for r in reports for p in r.get("picks", []) if (p.get("release") or {}).get("held_after_release"))
    out = {
        "layout": args.layout,
        "scenes": len(reports),
        "objects": n,
        "cleared": cleared,
        "percent_cleared": 100.0 * cleared / max(n, 1),
        "left_in_hand_after_release": in_hand,
        "errors": [r for r in reports if "error" in r],
        "end_reasons": sorted({r.get("failure_reason") or "" for r in reports}),
        "pick_failures": sorted(
            {p.get("reason") or "" for r in reports for p in r.get("picks", []) if not p.get("success")}
        ),
        "grasp_attempts": sum(r.get("attempts", 0) for r in reports),
    }
    args.bench_out.mkdir(parents=True, exist_ok=True)
    (args.bench_out / f"clear_{args.layout}_summary.json").write_text(json.dumps(out | {"reports": reports}, indent=1))
    print(json.dumps(out, indent=1))
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.heldout", description=__doc__.splitlines()[0])
    ap.add_argument("command", choices=("build", "pick", "clear", "table"))
    ap.add_argument("--set", default="heldout", choices=tuple(SET_SEEDS))
    ap.add_argument("--out", type=Path, default=Path("logs/heldout"), help="where the sets are built")
    ap.add_argument("--cache", type=Path, default=Path.home() / ".cache" / "pickdemo-heldout")
    ap.add_argument("--only", help="comma-separated parts of file stems to keep")
    ap.add_argument("--trials", type=int, default=3)
    ap.add_argument("--first-seed", type=int, default=25000)
    ap.add_argument("--scenes", type=int, default=30)
    ap.add_argument("--count", type=int, default=5)
    ap.add_argument("--layout", default="scattered", choices=("scattered", "packed", "pile"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--bench-out", type=Path, default=None)
    args, extra = ap.parse_known_args(argv)  # the rest go to pickdemo (after --)
    args.extra = [a for a in extra if a != "--"]
    args.argv = list(sys.argv[1:] if argv is None else argv)
    if args.command == "build":
        target = args.out / args.set
        shutil.rmtree(target, ignore_errors=True)
        manifest = build(args.set, target, args.cache)
        print(f"{len(manifest)} objects in {target}/objects.txt", file=sys.stderr)
        return 0
    if args.command == "table":
        print(table(args.bench_out or Path("logs/acceptance")))
        return 0
    args.bench_out = args.bench_out or Path("logs") / f"heldout_{args.set}_{args.command}_{args.first_seed}"
    return pick(args) if args.command == "pick" else clear(args)


def table(root: Path) -> str:
    """Markdown tables of the benches under ``root``: each pick bench's ``summary.json`` and each
    clearing run's ``clear_<layout>_summary.json``, with the stamp they were run under."""
    import statistics

    picks, clears = [], []
    for folder in sorted(p for p in root.iterdir() if p.is_dir()):
        stamp = json.loads((folder / "stamp.json").read_text()) if (folder / "stamp.json").is_file() else {}
        if (folder / "summary.json").is_file():
            o = json.loads((folder / "summary.json").read_text())["overall"]
            errors = []
            for f in (folder / "trials").glob("*.json"):
                r = json.loads(f.read_text())
                if r.get("success"):
                    errors.append(r["place_error_mm"])
            p95 = statistics.quantiles(errors, n=20)[-1] if len(errors) >= 2 else None
            rate = f"{o['success']}/{o['trials']} ({100 * o['success'] / o['trials']:.1f} %)"
            med = o["median_place_error_mm"]
            picks.append(
                f"| {folder.name} | {rate} | {'-' if med is None else f'{med:.2f}'} | {'-' if p95 is None else f'{p95:.2f}'} "
                f"| {o.get('set_backs', '-')} | {o.get('drops', '-')} | {o.get('left_in_hand_after_release', '-')} "
                f"| {stamp.get('commit', '?')} | `{stamp.get('command', '?')}` |"
            )
        for f in sorted(folder.glob("clear_*_summary.json")):
            c = json.loads(f.read_text())
            stamp_c = stamp
            clears.append(
                f"| {c['layout']} | {c['scenes']} | {c['cleared']}/{c['objects']} ({c['percent_cleared']:.1f} %) "
                f"| {c['grasp_attempts']} | {c['left_in_hand_after_release']} | {stamp_c.get('commit', '?')} |"
            )
    out = [
        "| bench | placed within 1 cm | median mm | p95 mm | set back | dropped | left in hand | commit | command |",
        "|---|---|---|---|---|---|---|---|---|",
        *picks,
    ]
    if clears:
        out += [
            "",
            "| clearing | scenes | cleared | grasps | left in hand after a release | commit |",
            "|---|---|---|---|---|---|",
            *clears,
        ]
    return "\n".join(out)


if __name__ == "__main__":
    sys.exit(main())
