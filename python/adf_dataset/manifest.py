"""manifest.json of a baked dataset (docs/format.md), formats 1 to 3, as plain records."""

from __future__ import annotations

import dataclasses
import json
import os

import numpy as np

from .errors import DatasetError, MissingFileError

FORMAT_NAME = "adf-flow-dataset"
FORMAT_VERSION = 3  # the newest this module reads (include/adf/bake/dataset_writer.h)

# Mask name -> its key in manifest.json's "thresholds" (the bake's rejection rule, docs/audit.md).
THRESHOLD_KEYS = {"AO": "occ", "M_ssim": "ssim", "M_conf": "conf", "M_dc": "dc", "M_mb": "mb"}
# The bake's defaults, used for a key an old manifest lacks (include/adf/bake/masks.h).
DEFAULT_THRESHOLDS = {"AO": 0.3, "M_ssim": 0.1, "M_conf": 0.3, "M_dc": 0.01, "M_mb": 3.0}
# Every mask channel of format 3, in the bake's order; format 1 has no M_mb.
MASK_NAMES = ("AO", "M_ssim", "M_conf", "M_dc", "M_mb", "foreground", "valid")


@dataclasses.dataclass(frozen=True)
class PairRecord:
    """One pair of manifest.json: its cameras and its files (absolute paths)."""

    id: str
    index: int
    width: int
    height: int
    K_i: np.ndarray  # 3x3 float64, pixel-centre convention (docs/conventions.md)
    K_j: np.ndarray
    cam_from_world_i: np.ndarray  # 4x4 float64, OpenCV camera axes
    cam_from_world_j: np.ndarray
    files: dict  # key -> path for every string entry of "files"
    mask_files: dict  # format 3: mask name -> its own EXR; formats 1-2: {} (files["masks"] holds all)


@dataclasses.dataclass(frozen=True)
class Manifest:
    root: str
    path: str
    format_version: int
    thresholds: dict  # mask name -> threshold (a pixel is rejected where value >= it, or NaN)
    pairs: list


def _matrix(value, rows: int, cols: int, path: str, field: str) -> np.ndarray:
    try:
        m = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        m = None
    if m is None or m.shape != (rows, cols) or not np.all(np.isfinite(m)):
        raise DatasetError(path, field, f"expected a {rows}x{cols} array of finite numbers")
    return m


def _int(entry: dict, key: str, path: str, where: str) -> int:
    value = entry.get(key)
    if not isinstance(value, int) or isinstance(value, bool):
        raise DatasetError(path, f"{where}.{key}", "expected an integer")
    return value


def _listed(root: str, value, path: str, field: str, pair_id: str) -> str:
    if not isinstance(value, str):
        raise DatasetError(path, field, "expected a relative path")
    full = os.path.join(root, value)
    if not os.path.isfile(full):
        raise MissingFileError(full, field, f"missing (listed in manifest.json for pair {pair_id})")
    return full


def read_manifest(root: os.PathLike | str) -> Manifest:
    """Reads and checks ROOT/manifest.json; every file it lists must exist."""
    root = os.fspath(root)
    if not os.path.isdir(root):
        raise MissingFileError(root, "", "dataset folder does not exist (expected a folder written by adf bake)")
    path = os.path.join(root, "manifest.json")
    if not os.path.isfile(path):
        raise MissingFileError(path, "file", "missing: expected a dataset folder written by adf bake")
    try:
        with open(path, encoding="utf-8") as f:
            m = json.load(f)
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise DatasetError(path, "file", f"not valid JSON ({e})") from None
    if not isinstance(m, dict):
        raise DatasetError(path, "file", "expected a JSON object")
    fmt = m.get("format", {})
    if not isinstance(fmt, dict) or fmt.get("name", FORMAT_NAME) != FORMAT_NAME:
        raise DatasetError(path, "format.name", f"expected {FORMAT_NAME!r}")
    version = fmt.get("version", 1)
    if not isinstance(version, int) or not 1 <= version <= FORMAT_VERSION:
        raise DatasetError(path, "format.version", f"expected 1..{FORMAT_VERSION} (a newer adf wrote it?), got {version!r}")
    kind = m.get("kind", "flow")  # manifests written before the key are flow datasets
    if kind == "stereo":
        raise DatasetError(path, "kind", "a stereo dataset (adf bake --stereo): read it with "
                           "torchvision.datasets.Kitti2015Stereo or its files (docs/format.md); this reader takes flow datasets")
    if kind != "flow":
        raise DatasetError(path, "kind", f"expected 'flow', got {kind!r}")
    thresholds = dict(DEFAULT_THRESHOLDS)
    for name, key in THRESHOLD_KEYS.items():
        value = m.get("thresholds", {}).get(key)
        if value is not None:
            if not isinstance(value, (int, float)) or isinstance(value, bool):
                raise DatasetError(path, f"thresholds.{key}", "expected a number")
            thresholds[name] = float(value)
    if not isinstance(m.get("pairs"), list):
        raise DatasetError(path, "pairs", "expected an array")
    pairs = []
    for k, e in enumerate(m["pairs"]):
        where = f"pairs[{k}]"
        if not isinstance(e, dict):
            raise DatasetError(path, where, "expected an object")
        pair_id = e.get("id")
        if not isinstance(pair_id, str):
            raise DatasetError(path, f"{where}.id", "expected a string")
        width, height = _int(e, "width", path, where), _int(e, "height", path, where)
        if not (1 <= width <= 16384 and 1 <= height <= 16384):
            raise DatasetError(path, f"{where}.width/height", "expected 1..16384")
        files_json = e.get("files")
        if not isinstance(files_json, dict):
            raise DatasetError(path, f"{where}.files", "expected an object")
        files, mask_files = {}, {}
        for key, value in files_json.items():
            field = f"{where}.files.{key}"
            if key == "masks" and isinstance(value, dict):  # format 3: one file a mask
                for name, mask in value.items():
                    mask_files[name] = _listed(root, mask, path, f"{field}.{name}", pair_id)
            else:
                files[key] = _listed(root, value, path, field, pair_id)
        pairs.append(
            PairRecord(
                id=pair_id,
                index=k,
                width=width,
                height=height,
                K_i=_matrix(e.get("K_i"), 3, 3, path, f"{where}.K_i"),
                K_j=_matrix(e.get("K_j"), 3, 3, path, f"{where}.K_j"),
                cam_from_world_i=_matrix(e.get("cam_from_world_i"), 4, 4, path, f"{where}.cam_from_world_i"),
                cam_from_world_j=_matrix(e.get("cam_from_world_j"), 4, 4, path, f"{where}.cam_from_world_j"),
                files=files,
                mask_files=mask_files,
            )
        )
    return Manifest(root=root, path=path, format_version=version, thresholds=thresholds, pairs=pairs)


def pair_file(pair: PairRecord, key: str, manifest_path: str) -> str:
    """The absolute path of one of the pair's files; DatasetError when the manifest lists none."""
    if key not in pair.files:
        raise DatasetError(manifest_path, f"pairs[{pair.index}].files.{key}", f"not listed for pair {pair.id}")
    return pair.files[key]
