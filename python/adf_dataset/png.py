"""The dataset's PNG frames, read with OpenCV, or Pillow when OpenCV is absent.

A PNG is checked chunk by chunk first (lengths, CRCs, the closing IEND), as adf does: a
truncated or corrupted file is a DatasetError naming it, not an array OpenCV half decoded or a
bare None.
"""

from __future__ import annotations

import importlib.util
import os
import struct
import zlib

import numpy as np

from .errors import DatasetError, MissingFileError

_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def check_png_chunks(path: str, data: bytes) -> None:
    """DatasetError naming `path` unless `data` is a complete PNG whose every chunk passes its CRC."""
    if not data.startswith(_SIGNATURE):
        raise DatasetError(path, "", "not a PNG file")
    pos = len(_SIGNATURE)
    while True:
        if len(data) - pos < 12:
            raise DatasetError(path, "", f"truncated PNG: the file ends at byte {len(data)} before its IEND chunk")
        length, kind = struct.unpack_from(">I4s", data, pos)
        where = f"chunk {kind.decode('latin-1')} at byte {pos}"
        if length > 0x7FFFFFFF:
            raise DatasetError(path, "", f"corrupt PNG: {where} has an invalid length")
        if len(data) - pos - 12 < length:
            raise DatasetError(path, "", f"truncated PNG: {where} needs {12 + length} bytes, the file ends at byte {len(data)}")
        (crc,) = struct.unpack_from(">I", data, pos + 8 + length)
        if zlib.crc32(data[pos + 4 : pos + 8 + length]) != crc:
            raise DatasetError(path, "", f"corrupt PNG: {where} fails its CRC")
        if kind == b"IEND":
            return
        pos += 12 + length


def _decode(path: str, data: bytes, flags_cv: str) -> np.ndarray:
    try:
        import cv2
    except ImportError:
        cv2 = None
    if cv2 is not None:
        image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), getattr(cv2, flags_cv))
        if image is None:
            raise DatasetError(path, "", "unreadable PNG (OpenCV decoded nothing)")
        if image.ndim == 3:
            image = image[..., ::-1]  # OpenCV's BGR to RGB
        return np.ascontiguousarray(image)
    try:
        from PIL import Image
    except ImportError:
        raise ImportError("adf_dataset reads PNG files with OpenCV (python3-opencv) or Pillow (python3-pil): neither is installed") from None
    import io

    with Image.open(io.BytesIO(data)) as image:
        if flags_cv == "IMREAD_COLOR":
            return np.asarray(image.convert("RGB"))
        if image.mode in ("RGB", "RGBA", "L", "I;16", "I"):
            return np.asarray(image)
        raise DatasetError(path, "", f"Pillow cannot read this PNG's mode {image.mode} losslessly: install python3-opencv")


def _read_checked(path: os.PathLike | str) -> tuple[str, bytes]:
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise MissingFileError(path, "", "image file does not exist")
    with open(path, "rb") as f:
        data = f.read()
    check_png_chunks(path, data)
    return path, data


def read_png_rgb(path: os.PathLike | str) -> np.ndarray:
    """An 8-bit PNG frame as H x W x 3 uint8 RGB."""
    path, data = _read_checked(path)
    image = _decode(path, data, "IMREAD_COLOR")
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
        raise DatasetError(path, "", f"expected an 8-bit RGB frame, got {image.dtype} of shape {image.shape}")
    return image


def read_kitti_flow(path: os.PathLike | str) -> tuple[np.ndarray, np.ndarray]:
    """flow_occ/<id>_10.png: (flow H x W x 2 float32 px, valid H x W bool), KITTI's 16-bit encoding
    (u = (R - 2^15) / 64, v = (G - 2^15) / 64, valid = B != 0). Needs OpenCV (16-bit RGB)."""
    path, data = _read_checked(path)
    if importlib.util.find_spec("cv2") is None:  # Pillow does not read 16-bit RGB PNGs
        raise ImportError("reading KITTI flow PNGs needs OpenCV (python3-opencv); flow/<id>.flo needs nothing")
    image = _decode(path, data, "IMREAD_UNCHANGED")
    if image.dtype != np.uint16 or image.ndim != 3 or image.shape[2] != 3:
        raise DatasetError(path, "", f"expected a 16-bit 3-channel KITTI flow PNG, got {image.dtype} of shape {image.shape}")
    flow = (image[..., :2].astype(np.float32) - 32768.0) / 64.0
    return flow, image[..., 2] != 0
