"""FlowDataset: the pairs of a baked dataset (docs/format.md) as dicts of numpy arrays.

What one pair shares with any pair kind (frames, cameras, masks, depths) is read by
PairDataset; FlowDataset adds the flow and its validity. A StereoDataset would be another
subclass adding its disparity.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

import numpy as np

from .errors import DatasetError
from .exr import read_exr, read_exr_channel
from .flo import read_flo
from .manifest import MASK_NAMES, PairRecord, pair_file, read_manifest
from .png import read_png_rgb
from .validity import REJECTING_MASKS, recompute_valid

# The channel name of a single-channel EXR by format version: 3 names them Y, so OpenCV reads
# them (its EXR reader knows only R, G, B, A and Y); 1 and 2 named them Z (depth) and tau.
_DEPTH_CHANNEL = {1: "Z", 2: "Z", 3: "Y"}
_TAU_CHANNEL = {1: "tau", 2: "tau", 3: "Y"}


class PairDataset(Sequence):
    """The pairs of a dataset folder, indexable; each item a dict (see FlowDataset)."""

    def __init__(self, root: os.PathLike | str):
        self.manifest = read_manifest(root)
        self.root = self.manifest.root

    @property
    def pairs(self) -> list[PairRecord]:
        return self.manifest.pairs

    @property
    def ids(self) -> list[str]:
        return [p.id for p in self.pairs]

    def __len__(self) -> int:
        return len(self.pairs)

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(len(self)))]
        if not -len(self) <= k < len(self):
            raise IndexError(f"{self.manifest.path}: pair {k} of {len(self)}")
        return self._item(self.pairs[k])

    def _file(self, pair: PairRecord, key: str) -> str:
        return pair_file(pair, key, self.manifest.path)

    def _check_size(self, pair: PairRecord, path: str, array: np.ndarray) -> np.ndarray:
        if array.shape[:2] != (pair.height, pair.width):
            raise DatasetError(
                path, "size", f"expected {pair.width}x{pair.height} (manifest), got {array.shape[1]}x{array.shape[0]}"
            )
        return array

    def read_masks(self, pair: PairRecord) -> dict[str, np.ndarray]:
        """Every stored mask channel of a pair by name (H x W float32; format 1 has no M_mb)."""
        version = self.manifest.format_version
        if version >= 3:
            masks = {}
            for name in MASK_NAMES:
                if name not in pair.mask_files:
                    raise DatasetError(self.manifest.path, f"pairs[{pair.index}].files.masks.{name}", f"not listed for pair {pair.id}")
                path = pair.mask_files[name]
                masks[name] = self._check_size(pair, path, read_exr_channel(path, "Y"))
            return masks
        path = self._file(pair, "masks")
        planes = read_exr(path)
        expected = [n for n in MASK_NAMES if n != "M_mb" or version >= 2]
        missing = [n for n in expected if n not in planes]
        if missing:
            raise DatasetError(path, f"channel {missing[0]}", "missing from the mask image")
        return {n: self._check_size(pair, path, planes[n]) for n in expected}

    def _single_channel(self, pair: PairRecord, key: str, channels: dict) -> np.ndarray:
        path = self._file(pair, key)
        return self._check_size(pair, path, read_exr_channel(path, channels[self.manifest.format_version]))

    def _common(self, pair: PairRecord) -> dict:
        frame_i = read_png_rgb(self._file(pair, "frame_i"))
        frame_j = read_png_rgb(self._file(pair, "frame_j"))
        return {
            "id": pair.id,
            "frame_i": self._check_size(pair, self._file(pair, "frame_i"), frame_i),
            "frame_j": self._check_size(pair, self._file(pair, "frame_j"), frame_j),
            "masks": self.read_masks(pair),
            "depth_i": self._single_channel(pair, "depth_i", _DEPTH_CHANNEL),
            "depth_j": self._single_channel(pair, "depth_j", _DEPTH_CHANNEL),
            "K_i": pair.K_i.copy(),
            "K_j": pair.K_j.copy(),
            "cam_from_world_i": pair.cam_from_world_i.copy(),
            "cam_from_world_j": pair.cam_from_world_j.copy(),
        }

    def _item(self, pair: PairRecord) -> dict:
        return self._common(pair)


class FlowDataset(PairDataset):
    """The optical-flow pairs of a dataset written by `adf bake` (formats 1 to 3).

    Each item is a dict:
      id                      the pair id, "000000"
      frame_i, frame_j        H x W x 3 uint8 RGB (the foreground composited)
      flow                    H x W x 2 float32 px, frame i -> j, from flow/<id>.flo (unfiltered:
                              labels the masks reject keep their value; 0 where there is none)
      valid                   H x W bool: the stored `valid` mask (the bake's decision), or the
                              validity recomputed under valid_masks / thresholds
      masks                   dict by name of H x W float32: AO, M_ssim, M_conf, M_dc, M_mb
                              (absent in format 1), foreground (coverage alpha), valid (0/1)
      depth_i, depth_j        H x W float32 midpoint z-depth, world units, inf without surface
      tau                     H x W float32, Z_i' / Z_i (NaN without depth)
      K_i, K_j                3 x 3 float64 pinhole intrinsics (pixel centres at +0.5)
      cam_from_world_i, _j    4 x 4 float64, OpenCV camera axes, the scene's world frame

    valid_masks: None keeps the stored validity; a sequence of names from AO, M_ssim, M_conf,
    M_dc, M_mb recomputes it with only those masks (an empty one: no mask, every label landing
    in frame j). thresholds: {mask name: threshold} replacing the manifest's; given alone, it
    recomputes the validity with every mask the dataset has.
    """

    def __init__(
        self,
        root: os.PathLike | str,
        valid_masks: Sequence[str] | None = None,
        thresholds: Mapping[str, float] | None = None,
    ):
        super().__init__(root)
        if isinstance(valid_masks, str):
            raise TypeError(f"valid_masks: expected a sequence of mask names, got the string {valid_masks!r}")
        available = tuple(n for n in REJECTING_MASKS if n != "M_mb" or self.manifest.format_version >= 2)
        for name in list(valid_masks or ()) + list(thresholds or {}):
            if name not in REJECTING_MASKS:
                raise ValueError(f"unknown mask {name!r}: expected one of {', '.join(REJECTING_MASKS)}")
            if name not in available:
                raise DatasetError(self.manifest.path, "format.version", f"format {self.manifest.format_version} has no {name} mask")
        self.recompute_valid = valid_masks is not None or thresholds is not None
        self.valid_masks = tuple(valid_masks) if valid_masks is not None else available
        self.thresholds = {**self.manifest.thresholds, **(thresholds or {})}

    def _item(self, pair: PairRecord) -> dict:
        item = self._common(pair)
        flo_path = self._file(pair, "flow_flo")
        flow, has_flow = read_flo(flo_path)
        self._check_size(pair, flo_path, flow)
        if self.recompute_valid:
            valid = recompute_valid(flow, has_flow, item["masks"], self.thresholds, self.valid_masks)
        else:
            valid = item["masks"]["valid"] >= 0.5
        item["flow"] = flow
        item["valid"] = valid
        item["tau"] = self._single_channel(pair, "tau", _TAU_CHANNEL)
        return item
