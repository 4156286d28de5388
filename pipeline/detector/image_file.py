"""An image file read only when it is safe to: its file, then its header, then its pixels.

A 1.6 MB PNG can declare 40,000 x 40,000 pixels (a decompression bomb): OpenCV would allocate
gigabytes before anything could refuse it, and cv2 has no header-only read. So the file must be a
regular file (not a folder, FIFO or device) within a size cap, and its width and height are read
from the format's own header (:func:`image_size`: PNG's IHDR, JPEG's SOF, BMP's DIB header, TIFF's
first IFD, WebP's VP8/VP8L/VP8X chunk, PNM's text header) and held to a pixel cap before
``cv2.imdecode`` sees the bytes. A format whose header is not parsed here is refused.
Sizes: width and height in pixels of the file; caps in MB of 2**20 bytes and in pixels.
"""

from __future__ import annotations

import os
import re
import stat
import struct
from pathlib import Path

from ..errors import ImageError

MB = 1024 * 1024
"""Bytes in a megabyte (``detector.image_max_mb``), as :mod:`pipeline.input_files` counts them."""

FORMATS = "PNG, JPEG, BMP, TIFF, WebP or PNM"
"""The formats :func:`image_size` reads the header of, for messages."""

_PNG = b"\x89PNG\r\n\x1a\n"
_JPEG_SOF = {0xC0, 0xC1, 0xC2, 0xC3, 0xC5, 0xC6, 0xC7, 0xC9, 0xCA, 0xCB, 0xCD, 0xCE, 0xCF}
_JPEG_STANDALONE = {0x01, *range(0xD0, 0xDA)}  # TEM, RSTn, SOI, EOI: no length field
_PNM = re.compile(rb"P[1-6](?:\s|#[^\n]*\n)+(\d+)(?:\s|#[^\n]*\n)+(\d+)")


def _png(data: bytes) -> tuple[int, int] | None:
    if len(data) < 24 or data[12:16] != b"IHDR":
        return None
    w, h = struct.unpack(">II", data[16:24])
    return int(w), int(h)


def _jpeg(data: bytes) -> tuple[int, int] | None:
    i = 2
    while i + 4 <= len(data):
        if data[i] != 0xFF:
            return None
        marker = data[i + 1]
        if marker == 0xFF:  # fill byte
            i += 1
            continue
        if marker in _JPEG_STANDALONE:
            i += 2
            continue
        (length,) = struct.unpack(">H", data[i + 2 : i + 4])
        if marker in _JPEG_SOF:
            if i + 9 > len(data):
                return None
            h, w = struct.unpack(">HH", data[i + 5 : i + 9])
            return int(w), int(h)
        if length < 2:
            return None
        i += 2 + length
    return None


def _bmp(data: bytes) -> tuple[int, int] | None:
    if len(data) < 26:
        return None
    (header,) = struct.unpack("<I", data[14:18])
    if header == 12:
        w, h = struct.unpack("<HH", data[18:22])
    else:
        w, h = struct.unpack("<ii", data[18:26])
    return abs(int(w)), abs(int(h))


def _tiff(data: bytes) -> tuple[int, int] | None:
    order = "<" if data[:2] == b"II" else ">"
    if len(data) < 8:
        return None
    (ifd,) = struct.unpack(order + "I", data[4:8])
    if ifd + 2 > len(data):
        return None
    (count,) = struct.unpack(order + "H", data[ifd : ifd + 2])
    size: dict[int, int] = {}
    for k in range(count):
        entry = data[ifd + 2 + 12 * k : ifd + 14 + 12 * k]
        if len(entry) < 12:
            return None
        tag, kind = struct.unpack(order + "HH", entry[:4])
        if tag in (256, 257):  # ImageWidth, ImageLength: SHORT or LONG
            fmt = order + ("H" if kind == 3 else "I")
            size[tag] = struct.unpack(fmt, entry[8 : 8 + struct.calcsize(fmt)])[0]
    if 256 not in size or 257 not in size:
        return None
    return int(size[256]), int(size[257])


def _webp(data: bytes) -> tuple[int, int] | None:
    chunk = data[12:16]
    if chunk == b"VP8 " and len(data) >= 30 and data[23:26] == b"\x9d\x01\x2a":
        w, h = struct.unpack("<HH", data[26:30])
        return int(w & 0x3FFF), int(h & 0x3FFF)
    if chunk == b"VP8L" and len(data) >= 25 and data[20] == 0x2F:
        (bits,) = struct.unpack("<I", data[21:25])
        return int((bits & 0x3FFF) + 1), int(((bits >> 14) & 0x3FFF) + 1)
    if chunk == b"VP8X" and len(data) >= 30:
        w = int.from_bytes(data[24:27], "little") + 1
        h = int.from_bytes(data[27:30], "little") + 1
        return w, h
    return None


def image_size(data: bytes) -> tuple[int, int] | None:
    """(width, height) in pixels from the header of an image file's bytes, or None when the format
    is not one of :data:`FORMATS` or its header is cut short or malformed."""
    try:
        if data.startswith(_PNG):
            return _png(data)
        if data.startswith(b"\xff\xd8"):
            return _jpeg(data)
        if data.startswith(b"BM"):
            return _bmp(data)
        if data[:4] in (b"II*\x00", b"MM\x00*"):
            return _tiff(data)
        if data[:4] == b"RIFF" and data[8:12] == b"WEBP":
            return _webp(data)
        m = _PNM.match(data[:1024])
        if m:
            return int(m.group(1)), int(m.group(2))
    except struct.error:
        return None
    return None


def read_image_bytes(path: Path, max_mb: float | None) -> bytes:
    """The bytes of the image file ``path``: a regular file (links followed), not empty, of at most
    ``max_mb`` MB (None: no size cap). Raises :class:`ImageError` with one line."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise ImageError(f"image not found: {path}") from None
    except OSError as exc:
        raise ImageError(f"cannot read image {path}: {exc.strerror or exc}") from None
    if stat.S_ISDIR(st.st_mode):
        raise ImageError(f"image {path} is a folder, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise ImageError(f"image {path} is not a regular file (a FIFO, a device or a socket)")
    if st.st_size == 0:
        raise ImageError(f"image file is empty: {path}")
    if max_mb is not None and st.st_size > max_mb * MB:
        raise ImageError(f"image {path} is {st.st_size / MB:.1f} MB, larger than detector.image_max_mb = {max_mb:g} MB")
    limit = -1 if max_mb is None else int(max_mb * MB) + 1
    try:
        with open(path, "rb") as f:
            data = f.read(limit)
    except OSError as exc:
        raise ImageError(f"cannot read image {path}: {exc.strerror or exc}") from None
    if max_mb is not None and len(data) > max_mb * MB:
        raise ImageError(f"image {path} grew past detector.image_max_mb = {max_mb:g} MB while read")
    return data


def check_image_size(data: bytes, name: str, max_pixels: int | None) -> tuple[int, int]:
    """(width, height) of the image in ``data`` (named ``name`` in messages) from its header, after
    checking it has pixels and at most ``max_pixels`` of them (None: no cap)."""
    size = image_size(data)
    if size is None:
        raise ImageError(f"not a readable image: {name} (no {FORMATS} header)")
    w, h = size
    if w == 0 or h == 0:
        raise ImageError(f"image {name} has no pixels ({w} x {h})")
    if max_pixels is not None and w * h > max_pixels:
        raise ImageError(
            f"image {name} is {w} x {h} px ({w * h:.3g} pixels), more than detector.image_max_pixels = "
            f"{max_pixels:.3g}: refused before decoding"
        )
    return w, h
