"""OpenEXR files as adf writes them, read with numpy and zlib alone (no OpenCV needed).

Scanline images with NONE, ZIPS or ZIP compression (adf writes ZIP) and HALF, FLOAT or UINT
channels without subsampling: every EXR of a baked dataset, of every format version, including
the multi-channel masks/<id>.exr of versions 1 and 2 that OpenCV cannot read. Other EXRs (tiled,
multi-part, deep, PIZ/PXR24/B44/DWA compression) raise DatasetError naming the file.
"""

from __future__ import annotations

import os
import struct
import zlib

import numpy as np

from .errors import DatasetError, MissingFileError

_MAGIC = 20000630
_PIXEL_TYPES = {0: np.dtype("<u4"), 1: np.dtype("<f2"), 2: np.dtype("<f4")}
_COMPRESSION = {0: ("NONE", 1), 2: ("ZIPS", 1), 3: ("ZIP", 16)}  # name, scanlines per block
_COMPRESSION_NAMES = {1: "RLE", 4: "PIZ", 5: "PXR24", 6: "B44", 7: "B44A", 8: "DWAA", 9: "DWAB"}


def _cstring(data: bytes, pos: int, path: str) -> tuple[str, int]:
    end = data.find(b"\0", pos)
    if end < 0:
        raise DatasetError(path, "header", "truncated EXR header")
    return data[pos:end].decode("latin-1"), end + 1


def _header(data: bytes, path: str) -> tuple[dict, int]:
    if len(data) < 8 or struct.unpack_from("<i", data, 0)[0] != _MAGIC:
        raise DatasetError(path, "magic", "not an OpenEXR file")
    version = struct.unpack_from("<I", data, 4)[0]
    if version & 0x1A00:  # tiled (0x200), deep (0x800) or multi-part (0x1000)
        raise DatasetError(path, "version", "expected a single-part scanline EXR (tiled, deep and multi-part are not read)")
    pos, attrs = 8, {}
    while True:
        name, pos = _cstring(data, pos, path)
        if not name:
            return attrs, pos
        kind, pos = _cstring(data, pos, path)
        if pos + 4 > len(data):
            raise DatasetError(path, "header", "truncated EXR header")
        size = struct.unpack_from("<i", data, pos)[0]
        pos += 4
        if size < 0 or pos + size > len(data):
            raise DatasetError(path, f"header.{name}", "truncated EXR attribute")
        attrs[name] = (kind, data[pos : pos + size])
        pos += size


def _channels(value: bytes, path: str) -> list[tuple[str, np.dtype]]:
    channels, pos = [], 0
    while True:
        name, pos = _cstring(value, pos, path)
        if not name:
            return channels
        pixel_type, _linear, x_sampling, y_sampling = struct.unpack_from("<iB3xii", value, pos)
        pos += 16
        if pixel_type not in _PIXEL_TYPES:
            raise DatasetError(path, f"channels.{name}", f"unknown pixel type {pixel_type}")
        if x_sampling != 1 or y_sampling != 1:
            raise DatasetError(path, f"channels.{name}", "subsampled channels are not read")
        channels.append((name, _PIXEL_TYPES[pixel_type]))


def _unzip(block: bytes, raw_size: int, path: str, y: int) -> bytes:
    """OpenEXR's ZIP block: zlib, then its byte predictor and the split of even and odd bytes."""
    try:
        t = np.frombuffer(zlib.decompress(block), dtype=np.uint8)
    except zlib.error as e:
        raise DatasetError(path, f"scanline {y}", f"corrupt ZIP block ({e})") from None
    if t.size != raw_size:
        raise DatasetError(path, f"scanline {y}", f"ZIP block holds {t.size} bytes, expected {raw_size}")
    d = t.astype(np.int64)
    d[1:] -= 128
    predicted = (np.cumsum(d) & 0xFF).astype(np.uint8)
    half = (raw_size + 1) // 2
    out = np.empty(raw_size, dtype=np.uint8)
    out[0::2] = predicted[:half]
    out[1::2] = predicted[half:]
    return out.tobytes()


def read_exr(path: os.PathLike | str) -> dict[str, np.ndarray]:
    """Every channel of an EXR file, by name: H x W arrays (HALF is widened to float32)."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise MissingFileError(path, "", "EXR file does not exist")
    with open(path, "rb") as f:
        data = f.read()
    attrs, pos = _header(data, path)
    for key in ("channels", "compression", "dataWindow"):
        if key not in attrs:
            raise DatasetError(path, "header", f"no {key} attribute")
    channels = _channels(attrs["channels"][1], path)
    compression = attrs["compression"][1][0]
    if compression not in _COMPRESSION:
        name = _COMPRESSION_NAMES.get(compression, str(compression))
        raise DatasetError(path, "compression", f"{name} is not read (adf writes ZIP; expected NONE, ZIPS or ZIP)")
    lines_per_block = _COMPRESSION[compression][1]
    x_min, y_min, x_max, y_max = struct.unpack("<iiii", attrs["dataWindow"][1])
    width, height = x_max - x_min + 1, y_max - y_min + 1
    if width <= 0 or height <= 0:
        raise DatasetError(path, "dataWindow", "image has no pixels")
    line_bytes = sum(width * dtype.itemsize for _, dtype in channels)
    blocks = (height + lines_per_block - 1) // lines_per_block
    if pos + 8 * blocks > len(data):
        raise DatasetError(path, "offsets", "truncated EXR: the scanline offset table is cut short")
    offsets = struct.unpack_from(f"<{blocks}Q", data, pos)
    planes = {name: np.empty((height, width), dtype=dtype) for name, dtype in channels}
    for offset in offsets:
        if offset + 8 > len(data):
            raise DatasetError(path, "offsets", f"truncated EXR: a block starts at byte {offset} of {len(data)}")
        y, size = struct.unpack_from("<ii", data, offset)
        row = y - y_min
        if row < 0 or row >= height or row % lines_per_block:
            raise DatasetError(path, "offsets", f"block of scanline {y} is outside the data window")
        lines = min(lines_per_block, height - row)
        raw_size = lines * line_bytes
        block = data[offset + 8 : offset + 8 + size]
        if len(block) != size:
            raise DatasetError(path, f"scanline {y}", "truncated EXR: the block is cut short")
        raw = block if compression == 0 or size >= raw_size else _unzip(block, raw_size, path, y)
        if len(raw) != raw_size:
            raise DatasetError(path, f"scanline {y}", f"block holds {len(raw)} bytes, expected {raw_size}")
        at = 0
        for line in range(lines):  # each scanline holds every channel in turn
            for name, dtype in channels:
                n = width * dtype.itemsize
                planes[name][row + line] = np.frombuffer(raw, dtype=dtype, count=width, offset=at)
                at += n
    return {name: (p.astype(np.float32) if p.dtype == np.float16 else p) for name, p in planes.items()}


def read_exr_channel(path: os.PathLike | str, channel: str) -> np.ndarray:
    """One named channel of an EXR file (H x W); DatasetError naming the file when it is absent."""
    planes = read_exr(path)
    if channel not in planes:
        raise DatasetError(path, f"channel {channel}", f"missing (the file has {', '.join(sorted(planes)) or 'none'})")
    return planes[channel]
