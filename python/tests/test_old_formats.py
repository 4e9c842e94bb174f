"""Formats 1 and 2 (every mask a channel of masks/<id>.exr, depth channel Z, tau channel tau,
format 1 without M_mb) read to the same values as the format-3 files they are rewritten from."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from adf_dataset import MASK_NAMES, FlowDataset

oiio = pytest.importorskip("OpenImageIO", reason="python3-openimageio is not installed (tools/install-deps --test installs it)")


def write_exr(path: str, planes: dict) -> None:
    names = sorted(planes)  # EXR stores channels sorted by name
    pixels = np.ascontiguousarray(np.stack([planes[n] for n in names], axis=-1).astype(np.float32))
    spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], len(names), oiio.FLOAT)
    spec.channelnames = tuple(names)
    spec.attribute("compression", "zip")
    out = oiio.ImageOutput.create(path)
    assert out.open(path, spec) and out.write_image(pixels) and out.close(), oiio.geterror()


def rewrite_as(dataset: str, version: int) -> None:
    """Rewrites a format-3 dataset in the layout of format `version` (1 or 2), in place."""
    current = FlowDataset(dataset)
    with open(os.path.join(dataset, "manifest.json")) as f:
        manifest = json.load(f)
    for k, entry in enumerate(manifest["pairs"]):
        item = current[k]
        names = [n for n in MASK_NAMES if n != "M_mb" or version >= 2]
        for path in entry["files"]["masks"].values():
            os.remove(os.path.join(dataset, path))
        entry["files"]["masks"] = f"masks/{entry['id']}.exr"
        write_exr(os.path.join(dataset, entry["files"]["masks"]), {n: item["masks"][n] for n in names})
        for key in ("depth_i", "depth_j"):
            write_exr(os.path.join(dataset, entry["files"][key]), {"Z": item[key]})
        write_exr(os.path.join(dataset, entry["files"]["tau"]), {"tau": item["tau"]})
    manifest["format"]["version"] = version
    if version == 1:
        del manifest["thresholds"]["mb"]
    with open(os.path.join(dataset, "manifest.json"), "w") as f:
        json.dump(manifest, f)


@pytest.mark.parametrize("version", [1, 2])
def test_older_layouts_read_to_the_same_values(dataset_dir, dataset_copy, version):
    rewrite_as(dataset_copy, version)
    new, old = FlowDataset(dataset_dir), FlowDataset(dataset_copy)
    assert old.manifest.format_version == version
    for k in range(len(new)):
        a, b = new[k], old[k]
        expected_masks = [n for n in MASK_NAMES if n != "M_mb" or version >= 2]
        assert sorted(b["masks"]) == sorted(expected_masks)
        for name in expected_masks:
            np.testing.assert_array_equal(b["masks"][name], a["masks"][name], err_msg=name)
        for key in ("frame_i", "frame_j", "flow", "valid", "depth_i", "depth_j", "tau", "K_i", "cam_from_world_j"):
            np.testing.assert_array_equal(b[key], a[key], err_msg=key)
    if version == 1:
        with pytest.raises(Exception, match="format 1 has no M_mb mask"):
            FlowDataset(dataset_copy, valid_masks=["M_mb"])
