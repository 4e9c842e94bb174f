"""torchvision's Kitti2015Stereo reads a stereo dataset (`adf bake --stereo`) as it is, with
adf's disparities: disp_occ_0 is the left view's valid disparity (0 elsewhere), which the
unfiltered PFM and the depth (d = fx b / Z) give too."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from adf_dataset.exr import read_exr_channel
from adf_dataset.png import read_png_rgb
from make_dataset import stereo_dataset

torchvision = pytest.importorskip("torchvision", reason="python3-torchvision is not installed (tools/install-deps --test installs it)")


def read_pfm(path: str) -> np.ndarray:
    """A 1-channel 'Pf' file, rows top first."""
    with open(path, "rb") as f:
        assert f.readline().strip() == b"Pf"
        width, height = (int(v) for v in f.readline().split())
        scale = float(f.readline())
        data = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4")
    return data.reshape(height, width)[::-1]


def test_kitti2015_stereo_loads_the_dataset_unchanged(dataset_dir, tmp_path):
    stereo = stereo_dataset(dataset_dir)
    with open(os.path.join(stereo, "manifest.json")) as f:
        manifest = json.load(f)
    assert manifest["kind"] == "stereo"
    # Kitti2015Stereo looks for ROOT/Kitti2015/training/{image_2,image_3,disp_occ_0,disp_occ_1}.
    os.makedirs(tmp_path / "Kitti2015")
    os.symlink(os.path.abspath(stereo), tmp_path / "Kitti2015" / "training")
    kitti = torchvision.datasets.Kitti2015Stereo(str(tmp_path), split="train")
    samples = manifest["pairs"]
    assert len(kitti) == len(samples) == 2
    for k, entry in enumerate(samples):
        files = {key: os.path.join(stereo, value) for key, value in entry["files"].items() if key != "masks"}
        left, right, disparity, valid = kitti[k]
        assert valid is None  # KITTI's validity is disparity > 0
        np.testing.assert_array_equal(np.asarray(left), read_png_rgb(files["left"]))
        np.testing.assert_array_equal(np.asarray(right), read_png_rgb(files["right"]))
        assert disparity.shape == (1, entry["height"], entry["width"])
        d = disparity[0]
        kept = d > 0
        stored_valid = read_exr_channel(os.path.join(stereo, entry["files"]["masks"]["valid"]), "Y") > 0.5
        np.testing.assert_array_equal(kept, stored_valid)
        assert kept.any() and not kept.all()
        # The left view's disparity: the PFM's and fx b / Z, to KITTI's 1/256 px (half a step) + float32 rounding.
        pfm = read_pfm(files["disparity_pfm_left"])
        np.testing.assert_allclose(d[kept], pfm[kept], rtol=0, atol=0.5 / 256 + 1e-4)
        depth = read_exr_channel(files["depth_left"], "Y")
        fx, b = entry["K"][0][0], entry["baseline"]
        np.testing.assert_allclose(d[kept], fx * b / depth[kept], rtol=0, atol=0.5 / 256 + 1e-4)
        # The right view's (disp_occ_1), as torchvision reads it: fx b / Z of the right view's depth.
        right_d, _ = kitti._read_disparity(kitti._disparities[k][1])
        right_kept = right_d[0] > 0
        assert right_kept.any()
        right_depth = read_exr_channel(files["depth_right"], "Y")
        np.testing.assert_allclose(right_d[0][right_kept], fx * b / right_depth[right_kept], rtol=0, atol=0.5 / 256 + 1e-4)
