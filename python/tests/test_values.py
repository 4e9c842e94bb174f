"""The module's values against the C++ side's, on a dataset the built adf baked.

The C++ side reads and writes every image with OpenImageIO: its Python bindings
(python3-openimageio) read the same files here, and OpenCV must read each EXR to the same bits.
"""

from __future__ import annotations

import numpy as np
import pytest

from adf_dataset import REJECTING_MASKS, FlowDataset

cv2 = pytest.importorskip("cv2", reason="python3-opencv is not installed (tools/install-deps --test installs it)")
oiio = pytest.importorskip("OpenImageIO", reason="python3-openimageio is not installed (tools/install-deps --test installs it)")


def oiio_read(path: str, fmt) -> tuple[np.ndarray, tuple]:
    image = oiio.ImageInput.open(path)
    assert image is not None, oiio.geterror()
    pixels = image.read_image(fmt)
    names = tuple(image.spec().channelnames)
    image.close()
    return pixels, names


def single_channel_files(dataset: FlowDataset, k: int) -> dict:
    pair = dataset.pairs[k]
    files = {f"masks.{name}": path for name, path in pair.mask_files.items()}
    files.update({key: pair.files[key] for key in ("depth_i", "depth_j", "tau")})
    return files


def test_every_exr_reads_the_same_in_opencv_openimageio_and_the_module(dataset_dir):
    ds = FlowDataset(dataset_dir)
    assert ds.manifest.format_version == 3
    assert len(ds) == 2
    for k in range(len(ds)):
        item = ds[k]
        module_values = {f"masks.{n}": v for n, v in item["masks"].items()}
        module_values.update({key: item[key] for key in ("depth_i", "depth_j", "tau")})
        files = single_channel_files(ds, k)
        assert sorted(files) == sorted(module_values)
        assert len(files) == 10  # 7 masks, 2 depths, tau
        for key, path in files.items():
            reference, names = oiio_read(path, oiio.FLOAT)
            assert names == ("Y",), path
            reference = reference[..., 0]
            opencv = cv2.imread(path, cv2.IMREAD_UNCHANGED)
            assert opencv is not None, path
            assert opencv.dtype == np.float32 and opencv.shape == reference.shape, path
            np.testing.assert_array_equal(opencv, reference, err_msg=path)  # bit for bit, NaN where NaN
            np.testing.assert_array_equal(module_values[key], reference, err_msg=path)
        # Not silent zeros: depth has a surface, AO and M_ssim vary, valid keeps some labels.
        for key in ("depth_i", "depth_j"):
            finite = np.isfinite(item[key])
            assert finite.mean() > 0.5 and np.all(item[key][finite] > 0), key
        assert np.nanmax(item["masks"]["M_ssim"]) > 0 and np.nanmax(item["masks"]["AO"]) > 0
        background = item["masks"]["foreground"] == 0
        assert 0.1 < item["valid"][background].mean() < 0.9, "background labels both kept and rejected"


def test_frames_and_kitti_flow_agree_with_openimageio(dataset_dir):
    ds = FlowDataset(dataset_dir)
    for k, pair in enumerate(ds.pairs):
        item = ds[k]
        for key in ("frame_i", "frame_j"):
            reference, _ = oiio_read(pair.files[key], oiio.UINT8)
            assert item[key].dtype == np.uint8 and item[key].shape == (pair.height, pair.width, 3)
            np.testing.assert_array_equal(item[key], reference)
        kitti, _ = oiio_read(pair.files["flow_kitti"], oiio.UINT16)
        # The KITTI PNG's third channel is the bake's final validity: the stored valid mask.
        np.testing.assert_array_equal(item["valid"], kitti[..., 2] != 0)
        kitti_flow = (kitti[..., :2].astype(np.float32) - 32768.0) / 64.0
        v = item["valid"]
        # 1/128 px: KITTI rounds to the nearest 1/64 px; 1e-4 for float32 rounding of values < 512 px.
        np.testing.assert_allclose(kitti_flow[v], item["flow"][v], rtol=0, atol=1.0 / 128.0 + 1e-4)
        assert item["flow"].dtype == np.float32 and item["flow"].shape == (pair.height, pair.width, 2)


def test_flow_and_tau_are_the_depth_reprojected_by_the_manifest_cameras(dataset_dir):
    ds = FlowDataset(dataset_dir)
    checked = 0
    for k, pair in enumerate(ds.pairs):
        item = ds[k]
        depth = item["depth_i"].astype(np.float64)
        ys, xs = np.mgrid[0 : pair.height, 0 : pair.width]
        pixels = np.stack([xs + 0.5, ys + 0.5, np.ones_like(depth)], axis=-1)
        x_in_cam_i = (pixels @ np.linalg.inv(item["K_i"]).T) * depth[..., None]
        cam_j_from_cam_i = item["cam_from_world_j"] @ np.linalg.inv(item["cam_from_world_i"])
        x_in_cam_j = x_in_cam_i @ cam_j_from_cam_i[:3, :3].T + cam_j_from_cam_i[:3, 3]
        projected = x_in_cam_j @ item["K_j"].T
        target = projected[..., :2] / projected[..., 2:3]
        # Background pixels with a surface (the pieces' flow is their homography, not the depth's).
        background = np.isfinite(depth) & (item["masks"]["foreground"] == 0)
        checked += int(background.sum())
        # 1e-3 px: the same float32 depth reprojected in double on both sides, stored as float32.
        np.testing.assert_allclose(item["flow"][background], (target - pixels[..., :2])[background], rtol=0, atol=1e-3)
        # 3e-7: tau is the float32 of the same double ratio; the two sides' double products may
        # round it one float32 ulp (1.2e-7 relative) apart.
        np.testing.assert_allclose(item["tau"][background], (x_in_cam_j[..., 2] / depth)[background], rtol=3e-7)
        assert np.all(np.isinf(item["depth_i"][~np.isfinite(depth)]))
    assert checked > 1000, "the tiny model rendered hardly any surface"


def test_validity_recomputed_from_the_stored_masks_is_the_stored_one(dataset_dir):
    stored = FlowDataset(dataset_dir)
    every_mask = FlowDataset(dataset_dir, valid_masks=REJECTING_MASKS)
    no_mask = FlowDataset(dataset_dir, valid_masks=())
    ao_only_loose = FlowDataset(dataset_dir, valid_masks=["AO"], thresholds={"AO": 0.9})
    # make_dataset.py's thresholds as the manifest records them; 1e-7: float32 values written as doubles.
    expected = {"AO": 0.999, "M_ssim": 0.5, "M_conf": 0.999, "M_dc": 0.2, "M_mb": 3.0}
    assert stored.thresholds == pytest.approx(expected, rel=1e-7)
    for k in range(len(stored)):
        a, b, c, d = stored[k], every_mask[k], no_mask[k], ao_only_loose[k]
        np.testing.assert_array_equal(b["valid"], a["valid"])
        assert np.all(c["valid"] >= a["valid"]) and c["valid"].sum() > a["valid"].sum()
        assert np.all(d["valid"] >= a["valid"]) and np.all(d["valid"] <= c["valid"])
        # AO alone at 0.9: exactly the labels in frame j whose AO is below 0.9 (pieces' edges out).
        fg = a["masks"]["foreground"]
        expected = c["valid"] & (a["masks"]["AO"] < np.float32(0.9))
        np.testing.assert_array_equal(d["valid"], expected)
        assert np.any((fg > 0) & (fg < 1)), "the bake's pieces have blended edges"
        assert not np.any(c["valid"][(fg > 0) & (fg < 1)]), "a blended piece edge is never valid"


def test_unknown_mask_names_are_refused(dataset_dir):
    with pytest.raises(ValueError, match="unknown mask 'M_occ'"):
        FlowDataset(dataset_dir, valid_masks=["M_occ"])
    with pytest.raises(TypeError, match="got the string 'AO'"):
        FlowDataset(dataset_dir, valid_masks="AO")


def test_the_modules_mask_names_and_defaults_are_the_bakes(dataset_dir):
    """The manifest carries the C++ mask table: a mask added there and not here fails this test."""
    import json
    import os

    from adf_dataset import MASK_NAMES
    from adf_dataset.manifest import DEFAULT_THRESHOLDS, THRESHOLD_KEYS

    with open(os.path.join(dataset_dir, "manifest.json"), encoding="utf-8") as f:
        table = json.load(f)["masks"]
    assert [m["channel"] for m in table] == list(REJECTING_MASKS)
    assert [m["channel"] for m in table] + ["foreground", "valid"] == list(MASK_NAMES)
    for m in table:
        assert THRESHOLD_KEYS[m["channel"]] == m["threshold_key"]
        assert DEFAULT_THRESHOLDS[m["channel"]] == pytest.approx(m["default_threshold"], rel=1e-7)
        assert m["reject"] == "at_or_above"  # the only side validity.recompute_valid implements

