"""Reading datasets written by `adf bake` (docs/format.md) in Python: docs/python.md.

Needs numpy. PNG frames are read with OpenCV (or Pillow); EXRs and .flo files with numpy
alone. TorchFlowDataset and collate need torch and are imported on first use.
"""

from .dataset import FlowDataset, PairDataset
from .errors import DatasetError, MissingFileError
from .exr import read_exr, read_exr_channel
from .file_list import write_file_list
from .flo import read_flo
from .manifest import FORMAT_VERSION, MASK_NAMES, Manifest, PairRecord, read_manifest
from .png import read_kitti_flow, read_png_rgb
from .validity import REJECTING_MASKS, recompute_valid, target_in_frame

__all__ = [
    "FORMAT_VERSION",
    "MASK_NAMES",
    "REJECTING_MASKS",
    "DatasetError",
    "FlowDataset",
    "Manifest",
    "MissingFileError",
    "PairDataset",
    "PairRecord",
    "TorchFlowDataset",
    "collate",
    "read_exr",
    "read_exr_channel",
    "read_flo",
    "read_kitti_flow",
    "read_manifest",
    "read_png_rgb",
    "recompute_valid",
    "target_in_frame",
    "to_tensors",
    "write_file_list",
]


def __getattr__(name):  # torch only when the torch wrappers are asked for (PEP 562)
    if name in ("TorchFlowDataset", "collate", "to_tensors"):
        from . import torch_data

        return getattr(torch_data, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
