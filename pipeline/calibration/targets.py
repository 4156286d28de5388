"""Calibration targets in the simulated cell: a checkerboard on a thin textured box, and flat markers.

Board frame: origin at the centre of the board's top face, x along the board's ``nx`` squares, y
along its ``ny`` squares, z up out of the printed face. The print has a one-square white margin;
its inner corners sit at ``((i - (nx - 2) / 2) * square, (j - (ny - 2) / 2) * square, 0)`` for
``i < nx - 1``, ``j < ny - 1``, a grid symmetric about the origin.

The board is a mesh made here with explicit texture coordinates (PyBullet's own box maps a texture
unpredictably): the top face carries the whole print, the other faces sample its white margin.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ..frames import make_T
from ..sim.world import World

MARGIN_SQUARES = 1
"""White squares printed around the checker pattern on each side."""

SUBDIVISIONS = 2
"""Mesh quads per printed square along each side of the board's top face."""

WHITE_UV = (0.5 / 1000.0, 0.5 / 1000.0)
"""Texture coordinate inside the white margin, used by the board's edge and bottom faces."""

MARKER_RGBA = (0.05, 0.05, 0.05, 1.0)
"""Colour of the flat markers (near black on the white table)."""


@dataclass(frozen=True)
class Board:
    """A checkerboard target in a world.

    Attributes:
        body: PyBullet body id.
        squares: (nx, ny) squares of the pattern.
        square_m: side of one square, metres.
        thickness_m: board thickness, metres.
    """

    body: int
    squares: tuple[int, int]
    square_m: float
    thickness_m: float

    @property
    def inner_corners(self) -> tuple[int, int]:
        """(columns, rows) of inner corners, OpenCV's ``patternSize``."""
        return self.squares[0] - 1, self.squares[1] - 1

    @property
    def half_extents_m(self) -> np.ndarray:
        """(3,) half size of the board box, metres."""
        nx, ny = self.squares
        m = 2 * MARGIN_SQUARES
        return np.array([(nx + m) * self.square_m / 2, (ny + m) * self.square_m / 2, self.thickness_m / 2])

    def corners_board(self) -> np.ndarray:
        """(N, 3) inner corners in the board frame, metres, x fastest (row-major as OpenCV lists them)."""
        cx, cy = self.inner_corners
        i, j = np.meshgrid(np.arange(cx), np.arange(cy))
        x = (i.reshape(-1) - (cx - 1) / 2.0) * self.square_m
        y = (j.reshape(-1) - (cy - 1) / 2.0) * self.square_m
        return np.stack([x, y, np.zeros_like(x)], axis=1)

    def outline_board(self) -> np.ndarray:
        """(4, 3) corners of the printed face in the board frame, metres."""
        hx, hy, _ = self.half_extents_m
        return np.array([[-hx, -hy, 0.0], [hx, -hy, 0.0], [hx, hy, 0.0], [-hx, hy, 0.0]])

    def T_body_board(self) -> np.ndarray:
        """(4, 4) board frame (top face centre) in the body frame (box centre)."""
        return make_T(t=[0.0, 0.0, self.thickness_m / 2])


def checker_texture(squares: tuple[int, int], px_per_square: int) -> np.ndarray:
    """(H, W, 3) uint8 BGR print: ``squares`` black/white squares plus a white margin.

    Texture columns run along board x, texture rows along board -y (OpenGL: row 0 is v = 1).
    """
    nx, ny = squares
    m = MARGIN_SQUARES
    img = np.full(((ny + 2 * m) * px_per_square, (nx + 2 * m) * px_per_square, 3), 255, np.uint8)
    for j in range(ny):
        for i in range(nx):
            if (i + j) % 2 == 0:
                r, c = (j + m) * px_per_square, (i + m) * px_per_square
                img[r : r + px_per_square, c : c + px_per_square] = 0
    return img


def _box_mesh(hx: float, hy: float, hz: float, cells: tuple[int, int]):
    """Vertices, indices, uvs and normals of a box whose top face (``cells`` quads) spans the whole texture."""
    verts: list[list[float]] = []
    uvs: list[list[float]] = []
    normals: list[list[int]] = []
    idx: list[int] = []

    def face(corners, uv, n):
        base = len(verts)
        verts.extend(corners)
        uvs.extend(uv)
        normals.extend([n] * 4)
        idx.extend([base, base + 1, base + 2, base, base + 2, base + 3])

    white = [list(WHITE_UV)] * 4
    # The top face as a grid of quads: TinyRenderer interpolates texture coordinates affinely inside
    # a triangle, so a tilted two-triangle face would bend the print; with a vertex on every square
    # corner the printed corners are exact.
    nu, nv = cells
    for a in range(nu):
        for c in range(nv):
            u0, u1, v0, v1 = a / nu, (a + 1) / nu, c / nv, (c + 1) / nv
            x0, x1, y0, y1 = -hx + 2 * hx * u0, -hx + 2 * hx * u1, -hy + 2 * hy * v0, -hy + 2 * hy * v1
            face(
                [[x0, y0, hz], [x1, y0, hz], [x1, y1, hz], [x0, y1, hz]],
                [[u0, v0], [u1, v0], [u1, v1], [u0, v1]],
                [0, 0, 1],
            )
    face([[-hx, -hy, -hz], [-hx, hy, -hz], [hx, hy, -hz], [hx, -hy, -hz]], white, [0, 0, -1])
    face([[-hx, -hy, -hz], [hx, -hy, -hz], [hx, -hy, hz], [-hx, -hy, hz]], white, [0, -1, 0])
    face([[hx, hy, -hz], [-hx, hy, -hz], [-hx, hy, hz], [hx, hy, hz]], white, [0, 1, 0])
    face([[hx, -hy, -hz], [hx, hy, -hz], [hx, hy, hz], [hx, -hy, hz]], white, [1, 0, 0])
    face([[-hx, hy, -hz], [-hx, -hy, -hz], [-hx, -hy, hz], [-hx, hy, hz]], white, [-1, 0, 0])
    return verts, idx, uvs, normals


def add_board(
    world: World, squares: tuple[int, int], square_m: float, thickness_m: float, px_per_square: int, texture_dir: Path
) -> Board:
    """Create a (visual-only, static) checkerboard body; its texture PNG is written into ``texture_dir``."""
    nx, ny = squares
    board = Board(body=-1, squares=(nx, ny), square_m=float(square_m), thickness_m=float(thickness_m))
    hx, hy, hz = (float(h) for h in board.half_extents_m)
    cells = (SUBDIVISIONS * (nx + 2 * MARGIN_SQUARES), SUBDIVISIONS * (ny + 2 * MARGIN_SQUARES))
    verts, idx, uvs, normals = _box_mesh(hx, hy, hz, cells)
    body = world.add_visual_mesh(verts, idx, uvs, normals)
    path = Path(texture_dir) / "checkerboard.png"
    cv2.imwrite(str(path), checker_texture(board.squares, px_per_square))
    world.set_texture(body, path)
    return Board(body=body, squares=board.squares, square_m=board.square_m, thickness_m=board.thickness_m)


def place_board(world: World, board: Board, T_world_board: np.ndarray) -> None:
    """Put the board's printed face (board frame) at ``T_world_board``."""
    world.set_body_pose(board.body, T_world_board @ np.linalg.inv(board.T_body_board()))


def add_marker(world: World, centre_top_world: np.ndarray, size_m: float, height_m: float) -> int:
    """A flat square marker (visual only) whose top face is centred at ``centre_top_world``."""
    c = np.asarray(centre_top_world, dtype=float) - [0.0, 0.0, height_m / 2]
    return world.add_box([size_m / 2, size_m / 2, height_m / 2], make_T(t=c), rgba=MARKER_RGBA, collide=False)
