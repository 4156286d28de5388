"""The table top's print (``scene.table_texture``): procedural texture images and the textured mesh.

Table frame: origin at the centre of the table box, x and y along its sides (parallel to the
world's), z up; the top face is ``z = +hz``. The print covers the whole top face at a fixed metric
resolution (:data:`TEXELS_PER_M`), so one period of the pattern is ``scene.table_texture_scale_m``
on the table whatever the table size. Texture columns run along +x, texture rows along -y (the
image's first row is OpenGL's v = 1, the table's +y edge).

Prints, each a gray or colour albedo in [0, 1] multiplied by ``scene.table_rgba`` (the tint):

- ``checker``: squares of side ``scale`` alternating :data:`CHECKER_LIGHT` / :data:`CHECKER_DARK`;
  the seed shifts the pattern's phase in x and y.
- ``noise``: a printed speckle: smooth value noise with about two cells per ``scale`` (blobs about
  ``scale`` across), gray levels :data:`SPECKLE_MEAN` +- :data:`SPECKLE_CONTRAST` standard deviations.
- ``wood``: rings ``sin(2 pi t)`` of the distorted coordinate across the grain
  ``t = y / scale + WOOD_WARP * n(x, y)`` (n: smooth noise stretched along the grain, x), sharpened
  into thin dark late-wood lines, plus fine grain streaks; mixed between two browns.

Randomness comes from ``numpy.random.default_rng(scene.table_texture_seed)``, never from the run's
generator, so a textured table changes nothing else in a seeded run.

PyBullet's own box maps a texture unpredictably, so the table's visual is a mesh made here with
explicit texture coordinates: the top face is a grid of quads (TinyRenderer interpolates texture
coordinates affinely in screen space; small quads keep an oblique view's print straight), and each
side face repeats the texels of the top edge it meets, like a veneer folded over the edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ..settings import SceneSettings

NONE = "none"
"""``scene.table_texture`` of the plain table: a uniform ``table_rgba`` box, no texture."""

TEXELS_PER_M = 1000.0
"""Print resolution, texels per metre (1 mm texels; the mounted camera sees 0.7 mm per pixel)."""

MAX_TEXTURE_SIDE = 4096
"""Largest texture side, texels; a bigger table gets a coarser print."""

MESH_CELL_M = 0.05
"""Largest side of one quad of the top face's grid, metres."""

CHECKER_LIGHT = 1.0
CHECKER_DARK = 0.3
"""Albedo of the checker's light and dark squares."""

SPECKLE_MEAN = 0.7
SPECKLE_CONTRAST = 0.15
"""Speckle albedo: mean and the albedo change per standard deviation of the noise (clipped to [0, 1])."""

SPECKLE_CELLS_PER_PERIOD = 2.0
"""Value-noise cells per ``scale`` of the speckle."""

WOOD_LIGHT_RGB = (0.80, 0.62, 0.42)
WOOD_DARK_RGB = (0.52, 0.33, 0.18)
"""Early-wood and late-wood colours (RGB albedo)."""

WOOD_WARP = 0.8
"""Ring displacement across the grain, periods per standard deviation of the warp noise."""

WOOD_WARP_CELL_PERIODS = (1.5, 6.0)
"""Warp-noise cell size in periods, (across the grain y, along the grain x)."""

WOOD_RING_SHARPNESS = 3.0
"""Exponent narrowing the dark part of each ring (larger: thinner late-wood lines)."""

WOOD_GRAIN_CELL_PERIODS = (0.02, 0.5)
"""Fine-grain noise cell size in periods, (across y, along x): thin streaks along the grain."""

WOOD_GRAIN_SHARE = 0.25
"""Weight of the fine grain in the light/dark mix (the rings have the rest)."""


@dataclass(frozen=True)
class TexelGrid:
    """Where each texel of the print lies on the top face.

    Attributes:
        size_xy_m: (2,) table top size along x and y, metres.
        shape: (rows, cols) of the texture image.
    """

    size_xy_m: tuple[float, float]
    shape: tuple[int, int]

    @classmethod
    def for_table(cls, size_xy_m: tuple[float, float]) -> TexelGrid:
        """The grid at :data:`TEXELS_PER_M` (coarser if a side would exceed :data:`MAX_TEXTURE_SIDE`)."""
        sx, sy = (float(s) for s in size_xy_m)
        density = min(TEXELS_PER_M, MAX_TEXTURE_SIDE / max(sx, sy))
        return cls(size_xy_m=(sx, sy), shape=(max(1, round(sy * density)), max(1, round(sx * density))))

    @property
    def texel_m(self) -> tuple[float, float]:
        """(along x, along y) size of one texel, metres."""
        return self.size_xy_m[0] / self.shape[1], self.size_xy_m[1] / self.shape[0]

    def centres_m(self) -> tuple[np.ndarray, np.ndarray]:
        """Texel centres in the table frame: x (1, cols) and y (rows, 1), metres (row 0 at +y)."""
        (sx, sy), (rows, cols) = self.size_xy_m, self.shape
        x = -sx / 2 + (np.arange(cols) + 0.5) * self.texel_m[0]
        y = sy / 2 - (np.arange(rows) + 0.5) * self.texel_m[1]
        return x[None, :].astype(np.float32), y[:, None].astype(np.float32)


def value_noise(rng: np.random.Generator, shape: tuple[int, int], cell_texels: tuple[float, float]) -> np.ndarray:
    """(rows, cols) float32 smooth noise, zero mean and unit standard deviation.

    Standard normal values on a coarse lattice of ``cell_texels`` = (rows, cols) texels per cell,
    interpolated bicubically.
    """
    rows, cols = shape
    cy, cx = (max(1.0, float(c)) for c in cell_texels)
    coarse = rng.standard_normal((math.ceil(rows / cy) + 2, math.ceil(cols / cx) + 2)).astype(np.float32)
    full = cv2.resize(coarse, (round(coarse.shape[1] * cx), round(coarse.shape[0] * cy)), interpolation=cv2.INTER_CUBIC)
    field = full[:rows, :cols]
    return (field - field.mean()) / max(float(field.std()), 1e-12)


def checker_albedo(grid: TexelGrid, scale_m: float, rng: np.random.Generator) -> np.ndarray:
    """(rows, cols) gray albedo: squares of side ``scale_m`` with a random phase."""
    x, y = grid.centres_m()
    ox, oy = rng.uniform(0.0, 2.0 * scale_m, size=2)
    parity = (np.floor((x + ox) / scale_m) + np.floor((y + oy) / scale_m)) % 2
    return np.where(parity == 0, np.float32(CHECKER_LIGHT), np.float32(CHECKER_DARK))


def speckle_albedo(grid: TexelGrid, scale_m: float, rng: np.random.Generator) -> np.ndarray:
    """(rows, cols) gray albedo: smooth speckle, blobs about ``scale_m`` across."""
    cell = scale_m / SPECKLE_CELLS_PER_PERIOD
    z = value_noise(rng, grid.shape, (cell / grid.texel_m[1], cell / grid.texel_m[0]))
    return np.clip(np.float32(SPECKLE_MEAN) + np.float32(SPECKLE_CONTRAST) * z, 0.0, 1.0)


def wood_albedo(grid: TexelGrid, scale_m: float, rng: np.random.Generator) -> np.ndarray:
    """(rows, cols, 3) RGB albedo: rings ``scale_m`` apart across y, grain along x."""
    _, y = grid.centres_m()
    tx, ty = grid.texel_m
    warp_rows, warp_cols = WOOD_WARP_CELL_PERIODS
    grain_rows, grain_cols = WOOD_GRAIN_CELL_PERIODS
    warp = value_noise(rng, grid.shape, (warp_rows * scale_m / ty, warp_cols * scale_m / tx))
    grain = value_noise(rng, grid.shape, (grain_rows * scale_m / ty, grain_cols * scale_m / tx))
    f32 = np.float32
    t = y / f32(scale_m) + f32(WOOD_WARP) * warp + f32(rng.uniform())
    rings = (f32(0.5) + f32(0.5) * np.sin(f32(2.0 * np.pi) * t)) ** f32(WOOD_RING_SHARPNESS)
    dark = np.clip(
        f32(1.0 - WOOD_GRAIN_SHARE) * rings + f32(WOOD_GRAIN_SHARE) * (f32(0.5) + f32(0.25) * grain), 0.0, 1.0
    )
    light, darker = np.asarray(WOOD_LIGHT_RGB, np.float32), np.asarray(WOOD_DARK_RGB, np.float32)
    return light + (darker - light) * dark[..., None]


PRINTS = {"checker": checker_albedo, "noise": speckle_albedo, "wood": wood_albedo}
"""``scene.table_texture`` -> albedo function (grid, scale_m, rng) -> (rows, cols) or (rows, cols, 3)."""


def texture_image(scene: SceneSettings) -> np.ndarray:
    """(rows, cols, 3) uint8 BGR texture of the table top (for ``cv2.imwrite``): albedo x tint.

    Raises:
        ValueError: ``scene.table_texture`` is ``none`` or unknown.
    """
    if scene.table_texture not in PRINTS:
        raise ValueError(f"no texture for table_texture {scene.table_texture!r}")
    grid = TexelGrid.for_table(scene.table_size_m[:2])
    rng = np.random.default_rng(scene.table_texture_seed)
    albedo = PRINTS[scene.table_texture](grid, scene.table_texture_scale_m, rng)
    bgr = np.asarray(scene.table_rgba[2::-1], np.float32) * np.float32(255.0)
    texels = (albedo[..., None] if albedo.ndim == 2 else albedo[..., ::-1]) * bgr
    return np.rint(texels).astype(np.uint8)


@dataclass
class Mesh:
    """A triangle mesh as PyBullet's ``createVisualShape(GEOM_MESH, ...)`` takes it (table frame, metres).

    Attributes:
        vertices: (N, 3) positions; uvs: (N, 2) texture coordinates; normals: (N, 3) unit normals;
        indices: (3 M,) vertex indices, counter-clockwise seen from outside.
    """

    vertices: list[list[float]]
    uvs: list[list[float]]
    normals: list[list[float]]
    indices: list[int]

    def add_quad(self, corners: list[list[float]], uvs: list[list[float]], normal: list[float]) -> None:
        """Two triangles (0, 1, 2) and (0, 2, 3) of four corners given counter-clockwise from outside."""
        base = len(self.vertices)
        self.vertices.extend(corners)
        self.uvs.extend(uvs)
        self.normals.extend([normal] * 4)
        self.indices.extend([base, base + 1, base + 2, base, base + 2, base + 3])


def table_mesh(half_extents_m, cell_m: float = MESH_CELL_M) -> Mesh:
    """The table box with the print on its top face (u = 0..1 along x, v = 0..1 along y).

    Args:
        half_extents_m: (3,) half size of the box, metres; the box is centred on the origin.
        cell_m: largest side of a top-face quad, metres.
    """
    hx, hy, hz = (float(h) for h in half_extents_m)
    nu, nv = (max(1, math.ceil(2 * h / cell_m)) for h in (hx, hy))
    mesh = Mesh([], [], [], [])
    us, vs = np.linspace(0.0, 1.0, nu + 1), np.linspace(0.0, 1.0, nv + 1)
    xs, ys = (-hx + 2 * hx * us).tolist(), (-hy + 2 * hy * vs).tolist()
    us, vs = us.tolist(), vs.tolist()
    for a in range(nu):
        for c in range(nv):
            mesh.add_quad(
                [[xs[a], ys[c], hz], [xs[a + 1], ys[c], hz], [xs[a + 1], ys[c + 1], hz], [xs[a], ys[c + 1], hz]],
                [[us[a], vs[c]], [us[a + 1], vs[c]], [us[a + 1], vs[c + 1]], [us[a], vs[c + 1]]],
                [0.0, 0.0, 1.0],
            )
    mesh.add_quad(
        [[-hx, -hy, -hz], [-hx, hy, -hz], [hx, hy, -hz], [hx, -hy, -hz]],
        [[0, 0], [0, 1], [1, 1], [1, 0]],
        [0.0, 0.0, -1.0],
    )
    # Sides: each bottom corner takes the texture coordinate of the top corner above it.
    mesh.add_quad(
        [[-hx, -hy, -hz], [hx, -hy, -hz], [hx, -hy, hz], [-hx, -hy, hz]],
        [[0, 0], [1, 0], [1, 0], [0, 0]],
        [0.0, -1.0, 0.0],
    )
    mesh.add_quad(
        [[hx, hy, -hz], [-hx, hy, -hz], [-hx, hy, hz], [hx, hy, hz]], [[1, 1], [0, 1], [0, 1], [1, 1]], [0.0, 1.0, 0.0]
    )
    mesh.add_quad(
        [[hx, -hy, -hz], [hx, hy, -hz], [hx, hy, hz], [hx, -hy, hz]], [[1, 0], [1, 1], [1, 1], [1, 0]], [1.0, 0.0, 0.0]
    )
    mesh.add_quad(
        [[-hx, hy, -hz], [-hx, -hy, -hz], [-hx, -hy, hz], [-hx, hy, hz]],
        [[0, 1], [0, 0], [0, 0], [0, 1]],
        [-1.0, 0.0, 0.0],
    )
    return mesh
