"""The module's torch Dataset feeds torchvision's RAFT (small, random weights): one forward and
backward pass on a batch of both pairs."""

from __future__ import annotations

import pytest

from adf_dataset import FlowDataset

torch = pytest.importorskip("torch", reason="python3-torch is not installed (tools/install-deps --test installs it)")
pytest.importorskip("torchvision", reason="python3-torchvision is not installed (tools/install-deps --test installs it)")


def test_raft_small_forward_and_backward(dataset_dir):
    from torch.utils.data import DataLoader
    from torchvision.models.optical_flow import raft_small

    from adf_dataset import TorchFlowDataset, collate

    torch.manual_seed(0)
    loader = DataLoader(TorchFlowDataset(FlowDataset(dataset_dir)), batch_size=2, collate_fn=collate)
    batch = next(iter(loader))
    assert batch["frame_i"].shape == (2, 3, 64, 128) and batch["frame_i"].dtype == torch.uint8
    assert batch["flow"].shape == (2, 2, 64, 128) and batch["valid"].dtype == torch.bool
    assert batch["masks"]["M_mb"].shape == (2, 64, 128) and batch["K_i"].shape == (2, 3, 3)
    assert batch["id"] == ["000000", "000001"]

    model = raft_small(weights=None, progress=False)
    model.train()
    image_i = batch["frame_i"].float() / 127.5 - 1.0  # RAFT takes images in [-1, 1]
    image_j = batch["frame_j"].float() / 127.5 - 1.0
    predictions = model(image_i, image_j, num_flow_updates=2)
    assert predictions[-1].shape == batch["flow"].shape
    valid = batch["valid"].float()
    epe = (predictions[-1] - batch["flow"]).norm(dim=1)
    loss = (epe * valid).sum() / valid.sum()
    assert torch.isfinite(loss)
    loss.backward()
    grads = [p.grad for p in model.parameters() if p.grad is not None]
    assert grads and all(torch.isfinite(g).all() for g in grads)
    assert any(g.abs().sum() > 0 for g in grads)


def test_collate_refuses_pairs_of_different_sizes(dataset_dir):
    from adf_dataset import DatasetError, TorchFlowDataset, collate

    items = [TorchFlowDataset(FlowDataset(dataset_dir))[k] for k in range(2)]
    items[1]["frame_i"] = items[1]["frame_i"][:, :40]
    with pytest.raises(DatasetError, match="pairs 000000, 000001: size: one batch holds frames of different sizes"):
        collate(items)
