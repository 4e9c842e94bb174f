"""Fixtures of the Python tests: the tiny baked dataset (ADF_TEST_DATASET, which ctest's
python/bake_dataset makes, or baked here with ADF_BINARY / build/adf) and copies of it."""

from __future__ import annotations

import os
import shutil
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))  # python/: adf_dataset
sys.path.insert(0, HERE)

from make_dataset import make_dataset  # noqa: E402


@pytest.fixture(scope="session")
def dataset_dir(tmp_path_factory) -> str:
    given = os.environ.get("ADF_TEST_DATASET")
    if given:
        if not os.path.isfile(os.path.join(given, "manifest.json")):
            pytest.fail(f"ADF_TEST_DATASET={given} holds no manifest.json (ctest's python/bake_dataset makes it)")
        return given
    adf = os.environ.get("ADF_BINARY", os.path.join(os.path.dirname(os.path.dirname(HERE)), "build", "adf"))
    return make_dataset(adf, str(tmp_path_factory.mktemp("baked")))


@pytest.fixture
def dataset_copy(dataset_dir, tmp_path) -> str:
    """A copy the test may damage."""
    copy = str(tmp_path / "dataset")
    shutil.copytree(dataset_dir, copy)
    return copy
