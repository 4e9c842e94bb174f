#!/usr/bin/env python3
"""ctest's entry to the Python tests: `run.py TEST_FILE...` runs pytest on them.

Exits 77 (ctest's SKIP_RETURN_CODE) saying why when numpy or pytest is missing or when every
test skipped (torch or OpenCV absent): tools/install-deps --test installs them all."""

from __future__ import annotations

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SKIPPED = 77

for module, package in (("numpy", "python3-numpy"), ("pytest", "python3-pytest")):
    try:
        __import__(module)
    except ImportError:
        print(f"skipped: {sys.executable} has no {module} (tools/install-deps --test installs {package})")
        sys.exit(SKIPPED)

import pytest  # noqa: E402


class Outcomes:
    def __init__(self):
        self.passed = self.skipped = 0

    def pytest_runtest_logreport(self, report):
        if report.when == "call" and report.passed:
            self.passed += 1
        elif report.skipped:
            self.skipped += 1

    def pytest_collectreport(self, report):  # a module-level importorskip
        if report.skipped:
            self.skipped += 1


sys.path.insert(0, os.path.join(os.path.dirname(HERE)))  # python/: adf_dataset
outcomes = Outcomes()
status = pytest.main(["-q", "-rs", "-p", "no:cacheprovider", *[os.path.join(HERE, f) for f in sys.argv[1:]]], plugins=[outcomes])
if status in (pytest.ExitCode.OK, pytest.ExitCode.NO_TESTS_COLLECTED) and outcomes.passed == 0 and outcomes.skipped > 0:
    print("skipped: every test skipped (see the reasons above)")
    sys.exit(SKIPPED)
sys.exit(int(status))
