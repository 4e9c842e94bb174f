"""docs/python.md's training loop runs as written, on the tests' dataset for two steps."""

from __future__ import annotations

import os
import re

import pytest

pytest.importorskip("torch", reason="python3-torch is not installed (tools/install-deps --test installs it)")
pytest.importorskip("torchvision", reason="python3-torchvision is not installed (tools/install-deps --test installs it)")

DOC = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "docs", "python.md")


def test_training_loop_of_the_docs_runs(dataset_dir, capsys):
    with open(DOC) as f:
        blocks = re.findall(r"```python\n(.*?)```", f.read(), flags=re.S)
    loop = [b for b in blocks if "raft_small" in b]
    assert len(loop) == 1, "docs/python.md holds one RAFT example"
    code = loop[0]
    assert 'DATASET = "build/quickstart/run/dataset"\n' in code and "STEPS = 100\n" in code
    code = code.replace('DATASET = "build/quickstart/run/dataset"', f"DATASET = {dataset_dir!r}").replace("STEPS = 100", "STEPS = 2")
    import torch

    torch.manual_seed(0)
    exec(compile(code, DOC, "exec"), {"__name__": "docs_example"})
    printed = capsys.readouterr().out.splitlines()
    assert [line.split(":")[0] for line in printed] == ["step 1", "step 2"]
    assert all(re.fullmatch(r"step \d: loss \d+\.\d{3}", line) for line in printed), printed
