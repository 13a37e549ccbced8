"""Text-file helpers shared by the recording readers."""

from __future__ import annotations


def not_utf8(line: str) -> int | None:
    """The first byte of ``line`` that was not UTF-8 (read with surrogateescape), else None."""
    if line.isascii():
        return None
    for ch in line:
        if "\udc80" <= ch <= "\udcff":
            return ord(ch) - 0xDC00
    return None
