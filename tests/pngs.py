"""A check the tests of the commands share: the figures they write are real PNG files."""

from __future__ import annotations


def check_figures(out, names):
    for name in names:
        p = out / name
        assert p.is_file() and p.stat().st_size > 5000, name
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
