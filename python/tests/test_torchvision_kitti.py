"""torchvision's KittiFlow reads a baked dataset as it is, with the module's values."""

from __future__ import annotations

import os

import numpy as np
import pytest

from adf_dataset import FlowDataset

torchvision = pytest.importorskip("torchvision", reason="python3-torchvision is not installed (tools/install-deps --test installs it)")


def test_kitti_flow_loads_the_dataset_unchanged(dataset_dir, tmp_path):
    # KittiFlow looks for ROOT/KittiFlow/training/{image_2,flow_occ}: the dataset folder itself.
    os.makedirs(tmp_path / "KittiFlow")
    os.symlink(os.path.abspath(dataset_dir), tmp_path / "KittiFlow" / "training")
    kitti = torchvision.datasets.KittiFlow(str(tmp_path), split="train")
    ours = FlowDataset(dataset_dir)
    assert len(kitti) == len(ours) == 2
    for k in range(len(ours)):
        img1, img2, flow, valid = kitti[k]
        item = ours[k]
        np.testing.assert_array_equal(np.asarray(img1), item["frame_i"])
        np.testing.assert_array_equal(np.asarray(img2), item["frame_j"])
        np.testing.assert_array_equal(valid, item["valid"])
        v = item["valid"]
        assert v.any()
        # 1/128 px: KITTI's 1/64 px rounding; 1e-4 for float32 rounding of values < 512 px.
        np.testing.assert_allclose(flow.transpose(1, 2, 0)[v], item["flow"][v], rtol=0, atol=1.0 / 128.0 + 1e-4)
