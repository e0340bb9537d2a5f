"""PNG files from RGB arrays, written deterministically: the same picture gives the same bytes,
so a picture unchanged leaves its file and its hash unchanged (the model's renders, the report's
views)."""

from __future__ import annotations

import struct
import zlib


def png_bytes(rgb) -> bytes:
    """An 8-bit RGB image (h × w × 3 array) as PNG bytes, deterministically (zlib level 9)."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(tag: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + tag + body + struct.pack(">I", zlib.crc32(tag + body) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
