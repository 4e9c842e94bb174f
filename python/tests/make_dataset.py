#!/usr/bin/env python3
"""Bakes the tiny dataset the Python tests read: `make_dataset.py ADF OUT` runs the built adf on
an 8-view 128x64 synth scene (about the smallest RAFT takes: its 4-level correlation pyramid
needs H >= 64 and W >= 128), trains a small field 30 steps and bakes 2 pairs with their
foreground pieces into OUT/dataset, and 2 stereo samples into OUT/stereo (`adf bake --stereo`):
50 s of CPU time. Deterministic: adf's seeds are fixed."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys


def run(adf: str, args: list, log: str) -> None:
    with open(log, "w") as out:
        result = subprocess.run([adf, *args], stdout=out, stderr=subprocess.STDOUT)
    if result.returncode != 0:
        with open(log) as f:
            sys.stderr.write(f.read())
        raise SystemExit(f"make_dataset: adf {args[0]} failed with status {result.returncode} (log: {log})")


def make_dataset(adf: str, out: str) -> str:
    """OUT/dataset, baked afresh."""
    if not os.access(adf, os.X_OK):
        raise SystemExit(f"make_dataset: {adf}: not an executable (build the adf target first)")
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    scene, model, dataset = (os.path.join(out, n) for n in ("scene", "model", "dataset"))
    run(adf, ["synth", scene, "--views", "8", "--width", "128", "--height", "64", "--samples", "1"], os.path.join(out, "synth.log"))
    # A small field, 30 steps (labels need not be good: the tests check what is stored). The
    # bake takes most of the time: the occupancy grid is not pruned before step 256.
    train = ["--steps", "30", "--batch-samples", "8192", "--levels", "8", "--log2-table", "14"]
    run(adf, ["train", scene, "--out", model, *train], os.path.join(out, "train.log"))
    # Loose thresholds: AO_occ and M_conf of a 30-step field are near 1 nearly everywhere, and the
    # defaults would keep only the foreground pieces; the tests need background labels both kept
    # and rejected (test_values.py reads these values back from the manifest).
    thresholds = ["--th-occ", "0.999", "--th-conf", "0.999", "--th-dc", "0.2", "--th-ssim", "0.5"]
    run(adf, ["bake", model, "--out", dataset, "--pairs", "2", *thresholds], os.path.join(out, "bake.log"))
    stereo = os.path.join(out, "stereo")
    run(adf, ["bake", model, "--out", stereo, "--pairs", "2", "--stereo", *thresholds], os.path.join(out, "bake-stereo.log"))
    return dataset


def stereo_dataset(dataset: str) -> str:
    """The stereo dataset baked beside the flow dataset `dataset`."""
    return os.path.join(os.path.dirname(os.path.abspath(dataset)), "stereo")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        raise SystemExit("usage: make_dataset.py ADF OUT")
    print(make_dataset(sys.argv[1], sys.argv[2]))
