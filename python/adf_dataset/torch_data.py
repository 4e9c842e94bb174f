"""The datasets as torch Datasets (needs torch; the rest of the module does not)."""

from __future__ import annotations

import numpy as np
import torch
from torch.utils.data import Dataset

from .errors import DatasetError


def to_tensors(item: dict) -> dict:
    """A FlowDataset item with torch tensors in torchvision's layout: frames 3 x H x W uint8,
    flow 2 x H x W float32, valid H x W bool, masks / depths / tau H x W float32, cameras float64."""
    out = {}
    for key, value in item.items():
        if key in ("frame_i", "frame_j"):
            out[key] = torch.from_numpy(np.ascontiguousarray(value.transpose(2, 0, 1)))
        elif key == "flow":
            out[key] = torch.from_numpy(np.ascontiguousarray(value.transpose(2, 0, 1)))
        elif key == "masks":
            out[key] = {name: torch.from_numpy(mask) for name, mask in value.items()}
        elif isinstance(value, np.ndarray):
            out[key] = torch.from_numpy(value)
        else:
            out[key] = value
    return out


class TorchFlowDataset(Dataset):
    """A torch Dataset over a FlowDataset (or any PairDataset): items as to_tensors gives them."""

    def __init__(self, dataset):
        self.dataset = dataset

    def __len__(self) -> int:
        return len(self.dataset)

    def __getitem__(self, k: int) -> dict:
        return to_tensors(self.dataset[k])


def collate(items: list) -> dict:
    """Batches items of TorchFlowDataset: tensors stacked on a new first axis, masks a dict of
    stacked tensors, ids a list. Pairs of different sizes cannot share a batch: DatasetError."""
    if not items:
        raise ValueError("collate: no items")
    shapes = {tuple(item["frame_i"].shape) for item in items}
    if len(shapes) > 1:
        ids = ", ".join(item["id"] for item in items)
        raise DatasetError(f"pairs {ids}", "size", f"one batch holds frames of different sizes {sorted(shapes)}")
    batch = {}
    for key, value in items[0].items():
        if key == "masks":
            batch[key] = {name: torch.stack([item[key][name] for item in items]) for name in value}
        elif isinstance(value, torch.Tensor):
            batch[key] = torch.stack([item[key] for item in items])
        else:
            batch[key] = [item[key] for item in items]
    return batch
