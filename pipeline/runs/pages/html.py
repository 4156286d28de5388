"""Self-contained HTML: a page that opens from disk with no network.

Pictures and videos are data URIs (``data:image/png;base64,...``), plots SVG data URIs, the style
sheet is inline, and there is no script, no external font and no link out of the page. Every text
that comes from data goes through :func:`esc` (``html.escape``). The files embedded come from
:class:`~pipeline.input_files.FolderFiles`: regular files inside the folder only.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ...input_files import FolderFiles

STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 1.5em auto; max-width: 1200px;
       padding: 0 1em; color: #1a1a1a; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; } h2 { font-size: 1.2em; margin-top: 1.8em; border-bottom: 1px solid #ccc; }
p.note { color: #555; font-size: 0.9em; margin-top: 0.2em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0; }
th, td { border: 1px solid #ddd; padding: 2px 6px; text-align: right; white-space: nowrap; }
th { background: #f0f0f0; position: sticky; top: 0; }
td.text, th.text { text-align: left; white-space: normal; min-width: 9em; }
tr.fail td { background: #fde8e8; }
td.mark { color: #1b7f3b; text-align: center; } td.mark.bad { color: #b00020; font-weight: bold; }
.scroll { max-height: 36em; overflow: auto; border: 1px solid #ddd; display: inline-block; max-width: 100%; }
.figure { margin: 0.5em 0; } .figure img { max-width: 100%; height: auto; }
.gallery { display: flex; flex-wrap: wrap; gap: 6px; }
.tile { border: 3px solid #1b7f3b; padding: 2px; font-size: 0.75em; width: min-content; min-width: 110px; }
.tile div { overflow-wrap: break-word; }  /* keys wrap at their underscores (<wbr>), words whole */
.tile.fail { border-color: #b00020; } .tile img { display: block; height: 110px; width: auto; }
.tile a { color: inherit; text-decoration: none; }
.pictures { display: flex; flex-wrap: wrap; gap: 12px; align-items: flex-start; }
.pictures figure { margin: 0; } .pictures img { max-width: 560px; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.8em; color: #444; max-width: 560px; }
video { max-width: 100%; border: 1px solid #ddd; }
.ok { color: #1b7f3b; font-weight: bold; } .bad { color: #b00020; font-weight: bold; }
"""


def esc(value: object) -> str:
    """``value`` as text safe inside HTML (quotes too); None as an empty string."""
    return "" if value is None else html.escape(str(value), quote=True)


def data_uri(mime: str, data: bytes) -> str:
    """``data:<mime>;base64,...``."""
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def image(png: bytes, alt: str, mime: str = "image/png", title: str | None = None) -> str:
    """An ``<img>`` holding the picture itself."""
    extra = f' title="{esc(title)}"' if title else ""
    return f'<img src="{data_uri(mime, png)}" alt="{esc(alt)}"{extra}>'


def video_source(files: FolderFiles, name: str, max_mb: float) -> tuple[bytes | str, float] | None:
    """What :func:`video` shows of the folder's video ``name`` (a path relative to the page): its
    bytes, when at most ``max_mb`` MB, else ``name`` itself (a link); and its size in MB. None when
    ``files`` does not take it (absent, or not a regular file of the folder: noted there)."""
    size_mb = files.size_mb(name)
    if size_mb is None:
        return None
    data = files.read(name, limit_mb=max_mb) if size_mb <= max_mb else None
    return (name if data is None else data), size_mb


def video(src: bytes | str, label: str, poster: bytes | None = None) -> str:
    """A ``<video controls>`` of an H.264 MP4: its bytes embedded, or (a string) a path relative to
    the page; ``poster``, a PNG shown before it plays."""
    url = data_uri("video/mp4", src) if isinstance(src, bytes) else esc(src)
    still = f' poster="{data_uri("image/png", poster)}"' if poster else ""
    return (
        f'<video controls muted playsinline preload="metadata"{still} aria-label="{esc(label)}">'
        f'<source src="{url}" type="video/mp4"></video>'
    )


def table(
    header: Sequence[str],
    rows: Iterable[Sequence[str]],
    row_classes: Iterable[str] | None = None,
    text_columns: Iterable[int] = (),
    row_ids: Iterable[str] | None = None,
    table_id: str | None = None,
) -> str:
    """A table: ``header`` texts (escaped here), ``rows`` of cells already in HTML (escape data with
    :func:`esc`), an optional class and id per row, and left-aligned ``text_columns``."""
    text = set(text_columns)
    cls = lambda i: ' class="text"' if i in text else ""  # noqa: E731
    head = "".join(f"<th{cls(i)}>{esc(h)}</th>" for i, h in enumerate(header))
    rows = list(rows)
    classes = list(row_classes) if row_classes is not None else [""] * len(rows)
    ids = list(row_ids) if row_ids is not None else [""] * len(rows)
    body = []
    for row, c, rid in zip(rows, classes, ids, strict=True):
        attrs = (f' class="{c}"' if c else "") + (f' id="{esc(rid)}"' if rid else "")
        cells = "".join(
            _cell(cell, "mark" if cell == OK_MARK else "mark bad" if cell == FAIL_MARK else "text" if i in text else "")
            for i, cell in enumerate(row)
        )
        body.append(f"<tr{attrs}>{cells}</tr>")
    tid = f' id="{esc(table_id)}"' if table_id else ""
    return f"<table{tid}><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _cell(html_text: str, cls: str) -> str:
    return f'<td class="{cls}">{html_text}</td>' if cls else f"<td>{html_text}</td>"


OK_MARK = "&#10003;"
"""The check mark of a success in a table (HTML entity)."""
FAIL_MARK = "&#10007;"
"""The cross of a failure in a table (HTML entity)."""


def mark(success: bool) -> str:
    """A check mark for a success, a cross for a failure."""
    return OK_MARK if success else FAIL_MARK


def section(title: str, *parts: str, anchor: str | None = None) -> str:
    """An ``<h2>`` section with its parts (HTML)."""
    aid = f' id="{esc(anchor)}"' if anchor else ""
    return f"<section{aid}><h2>{esc(title)}</h2>{''.join(parts)}</section>"


def note(text: str) -> str:
    """A small grey paragraph (escaped)."""
    return f'<p class="note">{esc(text)}</p>'


def figure(svg_or_png: bytes, alt: str, svg: bool = True) -> str:
    """A plot as an image."""
    return f'<div class="figure">{image(svg_or_png, alt, "image/svg+xml" if svg else "image/png")}</div>'


def document(title: str, body: str) -> str:
    """The whole page."""
    return (
        "<!DOCTYPE html>\n"
        '<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{esc(title)}</title><style>{STYLE}</style></head>\n"
        f"<body>\n<h1>{esc(title)}</h1>\n{body}\n</body></html>\n"
    )


__all__ = ["data_uri", "document", "esc", "figure", "image", "mark", "note", "section", "table", "video"]
