"""Middlebury .flo flow files (flow/<id>.flo: float32, unfiltered, 1e10 where unknown)."""

from __future__ import annotations

import os

import numpy as np

from .errors import DatasetError, MissingFileError

FLO_MAGIC = 202021.25
# .flo's "unknown" value is 1e10; anything above 1e9 px is no flow (Middlebury's own test).
UNKNOWN_FLOW_THRESHOLD_PX = 1e9


def read_flo(path: os.PathLike | str) -> tuple[np.ndarray, np.ndarray]:
    """(flow, has_flow): H x W x 2 float32 px (0 where unknown) and H x W bool."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise MissingFileError(path, "", "flow file does not exist")
    data = np.fromfile(path, dtype=np.uint8)
    if data.size < 12:
        raise DatasetError(path, "header", f"truncated .flo file: {data.size} bytes, expected at least 12")
    magic = data[:4].view("<f4")[0]
    if magic != np.float32(FLO_MAGIC):
        raise DatasetError(path, "magic", f"not a Middlebury .flo file (expected 202021.25, got {magic})")
    width, height = (int(v) for v in data[4:12].view("<i4"))
    if width <= 0 or height <= 0:
        raise DatasetError(path, "header", f"expected a positive size, got {width}x{height}")
    expected = 12 + width * height * 8
    if data.size != expected:
        raise DatasetError(path, "size", f"size mismatch: {data.size} bytes, expected {expected} for {width}x{height}")
    flow = data[12:].view("<f4").reshape(height, width, 2).astype(np.float32)
    has_flow = np.all(np.isfinite(flow) & (np.abs(flow) < UNKNOWN_FLOW_THRESHOLD_PX), axis=2)
    flow[~has_flow] = 0.0
    return flow, has_flow
