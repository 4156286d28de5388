"""The page's HTML pieces."""

from __future__ import annotations

from pipeline.runs.pages import html as h


def test_a_video_with_a_poster_shows_it_before_it_plays():
    tag = h.video(b"\x00\x00", "clip", poster=b"\x89PNG")
    assert ' poster="data:image/png;base64,' in tag and 'aria-label="clip"' in tag
    assert "poster=" not in h.video(b"\x00\x00", "clip")
