"""The ChArUco board of the hand-eye calibration: its definition, its print in the World, its detection.

Board frame (OpenCV's, ``cv2.aruco.CharucoBoard``): origin at the outer top-left corner of the
checker pattern as printed (the white margin outside it is not part of the pattern), x along the
``nx`` columns, y along the ``ny`` rows (down the printed image), z = x cross y, *into* the board
(away from a viewer of the print). Inner corner ``id = j (nx - 1) + i`` sits at
``((i + 1) s, (j + 1) s, 0)`` for square side ``s``; metres.

The print is a texture on a thin box made as a mesh with explicit texture coordinates
(:func:`pipeline.calibration.targets.add_board`'s mesh), a one-square white margin around the
pattern. Detection is OpenCV 5's ``cv2.aruco.CharucoDetector`` (markers, then the chessboard corners
between them, interpolated and sub-pixel refined); only the corners found are returned, with their
ids, so a board partly out of view still gives a pose (``solvePnP``). Pixels: camera image,
pixel-centre convention (:mod:`pipeline.frames`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ..errors import InputError
from ..frames import invert_T, make_T
from ..settings import CalibrationSettings
from ..sim.world import World
from .targets import _box_mesh

MARGIN_SQUARES = 1
"""White squares printed around the pattern on each side (the quiet zone the marker detector needs)."""

SUBDIVISIONS = 2
"""Mesh quads per printed square along each side of the board's face (TinyRenderer's affine texture
interpolation bends a print across large triangles)."""

R_BODY_BOARD = np.diag([1.0, -1.0, -1.0])
"""The board frame in the box body's frame: board x = body x, board y = body -y (texture rows run
down the body's -y), board z = body -z (into the board; the print is on the body's +z face)."""


@dataclass(frozen=True)
class CharucoSpec:
    """A ChArUco board as printed.

    Attributes:
        squares: (nx, ny) squares of the pattern (columns, rows).
        square_m: side of one square, metres.
        marker_m: side of one ArUco marker, metres.
        dictionary: OpenCV predefined dictionary name (``DICT_5X5_100``).
    """

    squares: tuple[int, int]
    square_m: float
    marker_m: float
    dictionary: str

    @classmethod
    def from_settings(cls, c: CalibrationSettings) -> CharucoSpec:
        nx, ny = c.handeye_board_squares
        return cls((int(nx), int(ny)), c.handeye_square_m, c.handeye_marker_m, c.handeye_dictionary)

    def cv_board(self) -> cv2.aruco.CharucoBoard:
        """OpenCV's board (InputError: an unknown dictionary, or one with fewer markers than the board needs)."""
        nx, ny = self.squares
        try:
            dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, self.dictionary))
        except (AttributeError, cv2.error):
            raise InputError(f"ChArUco dictionary {self.dictionary!r}: not one of OpenCV's") from None
        markers, available = (nx * ny) // 2, len(dictionary.bytesList)
        if markers > available:
            raise InputError(
                f"ChArUco board {nx} x {ny} needs {markers} markers, {self.dictionary} has {available}: "
                "use fewer squares or a larger dictionary (calibration.handeye_board_squares, handeye_dictionary)"
            )
        return cv2.aruco.CharucoBoard((nx, ny), self.square_m, self.marker_m, dictionary)

    @property
    def size_m(self) -> tuple[float, float]:
        """(width, height) of the checker pattern, metres (the margin not counted)."""
        return self.squares[0] * self.square_m, self.squares[1] * self.square_m

    @property
    def n_corners(self) -> int:
        return (self.squares[0] - 1) * (self.squares[1] - 1)

    def corners_board(self) -> np.ndarray:
        """(N, 3) inner corners in the board frame, metres, by id."""
        return np.asarray(self.cv_board().getChessboardCorners(), dtype=float).reshape(-1, 3)

    def outline_board(self) -> np.ndarray:
        """(4, 3) corners of the printed face (margin included) in the board frame, metres."""
        w, h = self.size_m
        m = MARGIN_SQUARES * self.square_m
        return np.array([[-m, -m, 0.0], [w + m, -m, 0.0], [w + m, h + m, 0.0], [-m, h + m, 0.0]])

    def centre_board(self) -> np.ndarray:
        """(3,) the pattern's centre in the board frame, metres."""
        w, h = self.size_m
        return np.array([w / 2.0, h / 2.0, 0.0])

    def to_json(self) -> dict:
        return {
            "squares": list(self.squares),
            "square_m": self.square_m,
            "marker_m": self.marker_m,
            "dictionary": self.dictionary,
            "frame": "OpenCV CharucoBoard: origin at the pattern's top-left corner, x along columns, z into the board",
        }


def board_image(spec: CharucoSpec, px_per_square: int) -> np.ndarray:
    """(H, W) uint8 print: the pattern, ``px_per_square`` texels a square, in a one-square white margin."""
    nx, ny = spec.squares
    m = MARGIN_SQUARES
    size = ((nx + 2 * m) * px_per_square, (ny + 2 * m) * px_per_square)
    return spec.cv_board().generateImage(size, marginSize=m * px_per_square, borderBits=1)


@dataclass(frozen=True)
class BoardBody:
    """The printed board in a world: its body and where the board frame sits on it."""

    body: int
    spec: CharucoSpec
    T_body_board: np.ndarray


def add_charuco_board(
    world: World, spec: CharucoSpec, thickness_m: float, px_per_square: int, texture_dir: Path
) -> BoardBody:
    """A visual-only (non-colliding, static) board body; its texture PNG is written into ``texture_dir``."""
    nx, ny = spec.squares
    m = MARGIN_SQUARES
    hx, hy, hz = (nx + 2 * m) * spec.square_m / 2, (ny + 2 * m) * spec.square_m / 2, thickness_m / 2
    cells = (SUBDIVISIONS * (nx + 2 * m), SUBDIVISIONS * (ny + 2 * m))
    verts, idx, uvs, normals = _box_mesh(hx, hy, hz, cells)
    body = world.add_visual_mesh(verts, idx, uvs, normals)
    path = Path(texture_dir) / "charuco.png"
    cv2.imwrite(str(path), board_image(spec, px_per_square))
    world.set_texture(body, path)
    T_body_board = make_T(R_BODY_BOARD, [-hx + m * spec.square_m, hy - m * spec.square_m, hz])
    return BoardBody(body=body, spec=spec, T_body_board=T_body_board)


def place_board(world: World, board: BoardBody, T_world_board: np.ndarray) -> None:
    """Put the board frame at ``T_world_board`` (4, 4)."""
    world.set_body_pose(board.body, T_world_board @ invert_T(board.T_body_board))


@dataclass(frozen=True)
class BoardDetection:
    """The ChArUco corners found in one image.

    Attributes:
        ids: (N,) corner ids.
        corners_px: (N, 2) camera pixels (u, v), pixel-centre convention.
        corners_board: (N, 3) the same corners in the board frame, metres.
    """

    ids: np.ndarray
    corners_px: np.ndarray
    corners_board: np.ndarray

    def __len__(self) -> int:
        return len(self.ids)


def _gray8(image: np.ndarray) -> np.ndarray:
    """(H, W) uint8 from a uint8 gray or RGB image, or a float gray image in [0, 1]."""
    img = np.asarray(image)
    if img.ndim == 3:
        img = cv2.cvtColor(img.astype(np.uint8), cv2.COLOR_RGB2GRAY)
    if img.dtype != np.uint8:
        img = np.clip(np.round(img * 255.0), 0, 255).astype(np.uint8)
    return img


def detect_board(image: np.ndarray, spec: CharucoSpec, min_corners: int) -> BoardDetection | None:
    """The board's inner corners in ``image`` ((H, W) gray, float [0, 1] or uint8, or (H, W, 3) RGB),
    or None when fewer than ``min_corners`` (at least 4, the PnP minimum) are found."""
    board = spec.cv_board()
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    detector = cv2.aruco.CharucoDetector(board, cv2.aruco.CharucoParameters(), params)
    corners, ids, _, _ = detector.detectBoard(_gray8(image))
    if ids is None or len(ids) < max(4, min_corners):
        return None
    found: np.ndarray = np.asarray(ids, dtype=np.int64).reshape(-1)
    return BoardDetection(
        ids=found,
        corners_px=np.asarray(corners, dtype=float).reshape(-1, 2),
        corners_board=spec.corners_board()[found],
    )


def board_pose(detection: BoardDetection, K: np.ndarray, dist: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """(T_cam_board (4, 4), reprojection RMS px) by ``solvePnP`` (iterative, Levenberg-Marquardt)."""
    coeffs = np.zeros(5) if dist is None else np.asarray(dist, dtype=float)
    obj, img = detection.corners_board, detection.corners_px
    ok, rvec, tvec = cv2.solvePnP(obj, img, np.asarray(K, dtype=float), coeffs, flags=cv2.SOLVEPNP_ITERATIVE)
    if not ok:
        raise InputError("solvePnP found no board pose")
    proj, _ = cv2.projectPoints(obj, rvec, tvec, np.asarray(K, dtype=float), coeffs)
    rms = float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - img) ** 2, axis=1))))
    return make_T(cv2.Rodrigues(rvec)[0], tvec.reshape(3)), rms


__all__ = [
    "BoardBody",
    "BoardDetection",
    "CharucoSpec",
    "add_charuco_board",
    "board_image",
    "board_pose",
    "detect_board",
    "place_board",
]
