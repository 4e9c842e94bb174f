"""write_file_list: one `frame_i frame_j flow` line a pair, paths that resolve."""

from __future__ import annotations

import os

import pytest

from adf_dataset import FlowDataset, write_file_list


@pytest.mark.parametrize("flow, suffix", [("flo", ".flo"), ("kitti", "_10.png")])
def test_relative_lines_resolve_from_the_list_folder(dataset_dir, tmp_path, flow, suffix):
    path = tmp_path / "lists" / "train.txt"
    os.makedirs(path.parent)
    assert write_file_list(dataset_dir, path, flow=flow) == 2
    lines = path.read_text().splitlines()
    ids = FlowDataset(dataset_dir).ids
    assert len(lines) == 2
    for line, pair_id in zip(lines, ids):
        frame_i, frame_j, flow_file = line.split(" ")
        assert frame_i.endswith(f"image_2/{pair_id}_10.png") and frame_j.endswith(f"image_2/{pair_id}_11.png")
        assert flow_file.endswith(pair_id + suffix)
        for p in (frame_i, frame_j, flow_file):
            assert not os.path.isabs(p) and os.path.isfile(path.parent / p), p
    assert [p.name for p in path.parent.iterdir()] == ["train.txt"]  # no temporary left


def test_absolute_lines_and_a_bad_flow_kind(dataset_dir, tmp_path):
    path = tmp_path / "all.txt"
    write_file_list(FlowDataset(dataset_dir), path, absolute=True)
    for p in path.read_text().split():
        assert os.path.isabs(p) and os.path.isfile(p)
    with pytest.raises(ValueError, match="flow: expected one of flo, kitti"):
        write_file_list(dataset_dir, path, flow="pfm")
