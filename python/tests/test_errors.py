"""Bad dataset paths and missing or damaged files: one-line exceptions naming the file."""

from __future__ import annotations

import json
import os

import pytest

from adf_dataset import DatasetError, FlowDataset, MissingFileError, read_exr, read_flo


def one_line(error: pytest.ExceptionInfo) -> str:
    message = str(error.value)
    assert "\n" not in message
    return message


def test_missing_dataset_folder_names_it(tmp_path):
    missing = str(tmp_path / "nowhere")
    with pytest.raises(MissingFileError) as e:
        FlowDataset(missing)
    assert one_line(e).startswith(missing + ": dataset folder does not exist")
    assert isinstance(e.value, FileNotFoundError) and e.value.path == missing


def test_folder_without_manifest_names_the_manifest(tmp_path):
    with pytest.raises(MissingFileError) as e:
        FlowDataset(str(tmp_path))
    assert one_line(e) == f"{tmp_path}/manifest.json: file: missing: expected a dataset folder written by adf bake"


def test_missing_mask_file_is_named_with_its_manifest_field(dataset_copy):
    path = os.path.join(dataset_copy, "masks", "000001_M_conf.exr")
    os.remove(path)
    with pytest.raises(MissingFileError) as e:
        FlowDataset(dataset_copy)
    assert one_line(e) == f"{path}: pairs[1].files.masks.M_conf: missing (listed in manifest.json for pair 000001)"


def test_file_removed_after_opening_is_named_when_read(dataset_copy):
    ds = FlowDataset(dataset_copy)
    path = os.path.join(dataset_copy, "depth", "000000_11.exr")
    os.remove(path)
    ds[1]  # another pair still reads
    with pytest.raises(MissingFileError) as e:
        ds[0]
    assert one_line(e) == f"{path}: EXR file does not exist"


def test_truncated_files_are_dataset_errors_naming_them(dataset_copy):
    ds = FlowDataset(dataset_copy)
    for relative, expected in (
        ("image_2/000000_10.png", "truncated PNG: chunk IDAT at byte"),
        ("tau/000000.exr", "truncated EXR"),
        ("flow/000000.flo", "size mismatch"),
    ):
        path = os.path.join(dataset_copy, relative)
        with open(path, "rb") as f:
            data = f.read()
        with open(path, "wb") as f:
            f.write(data[: len(data) * 2 // 3])
        with pytest.raises(DatasetError) as e:
            ds[0]
        message = one_line(e)
        assert message.startswith(path + ": ") and expected in message, message
        with open(path, "wb") as f:
            f.write(data)
    ds[0]  # restored: reads again


def test_newer_format_and_wrong_channel_are_refused(dataset_copy):
    manifest = os.path.join(dataset_copy, "manifest.json")
    with open(manifest) as f:
        m = json.load(f)
    m["format"]["version"] = 4
    with open(manifest, "w") as f:
        json.dump(m, f)
    with pytest.raises(DatasetError) as e:
        FlowDataset(dataset_copy)
    assert one_line(e) == f"{manifest}: format.version: expected 1..3 (a newer adf wrote it?), got 4"
    with pytest.raises(DatasetError, match="not an OpenEXR file"):
        read_exr(manifest)
    with pytest.raises(DatasetError, match="not a Middlebury .flo file"):
        read_flo(manifest)


def test_stereo_dataset_is_named_as_such(dataset_dir):
    from make_dataset import stereo_dataset

    stereo = stereo_dataset(dataset_dir)
    with pytest.raises(DatasetError) as e:
        FlowDataset(stereo)
    assert one_line(e).startswith(os.path.join(stereo, "manifest.json") + ": kind: a stereo dataset")


def test_unknown_kind_is_an_error(dataset_copy):
    path = os.path.join(dataset_copy, "manifest.json")
    with open(path) as f:
        m = json.load(f)
    m["kind"] = "depth"
    with open(path, "w") as f:
        json.dump(m, f)
    with pytest.raises(DatasetError) as e:
        FlowDataset(dataset_copy)
    assert one_line(e) == f"{path}: kind: expected 'flow', got 'depth'"
