"""A file list of the pairs for training code that takes one (ptlflow's and RAFT-style loaders):
one line a pair, `frame_i frame_j flow`, separated by single spaces."""

from __future__ import annotations

import os
import tempfile

from .dataset import PairDataset
from .manifest import pair_file

FLOW_KEYS = {"flo": "flow_flo", "kitti": "flow_kitti"}


def write_file_list(dataset, path: os.PathLike | str, flow: str = "flo", absolute: bool = False) -> int:
    """Writes the list of `dataset` (a PairDataset or a dataset folder) to `path`, atomically.

    flow: "flo" (flow/<id>.flo, unfiltered: every label, masked ones too) or "kitti"
    (flow_occ/<id>_10.png, 16-bit, invalid labels marked in its third channel). Paths are relative
    to the list's folder unless absolute. A path holding whitespace cannot be written in this
    format: ValueError. Returns the number of lines.
    """
    if flow not in FLOW_KEYS:
        raise ValueError(f"flow: expected one of {', '.join(FLOW_KEYS)}, got {flow!r}")
    if not isinstance(dataset, PairDataset):
        dataset = PairDataset(dataset)
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    lines = []
    for pair in dataset.pairs:
        fields = []
        for key in ("frame_i", "frame_j", FLOW_KEYS[flow]):
            full = os.path.abspath(pair_file(pair, key, dataset.manifest.path))
            shown = full if absolute else os.path.relpath(full, folder)
            if any(c.isspace() for c in shown):
                raise ValueError(f"{path}: {shown!r} holds whitespace, which a space-separated list cannot hold")
            fields.append(shown)
        lines.append(" ".join(fields) + "\n")
    fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".tmp-", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.writelines(lines)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return len(lines)
