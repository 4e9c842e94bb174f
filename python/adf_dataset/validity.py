"""Which labels are valid, recomputed from the stored mask channels (the bake's rule,
include/adf/bake/masks.h and docs/format.md; `adf audit`'s ablation does the same).

A background pixel (foreground == 0) is valid when it has a flow value, its target
(x + 0.5 + u, y + 0.5 + v) lies inside frame j, and no chosen mask rejects it: a mask rejects
where its stored value is >= the threshold, or NaN. A pixel a foreground piece touches is valid
only when the piece covers it fully (foreground == 1; a blended edge has no single flow) and its
target is in frame j; the masks are 0 under a piece.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .manifest import THRESHOLD_KEYS

REJECTING_MASKS = tuple(THRESHOLD_KEYS)  # AO, M_ssim, M_conf, M_dc, M_mb


def target_in_frame(flow: np.ndarray, has_flow: np.ndarray) -> np.ndarray:
    """H x W bool: the pixel has a flow value whose target lies inside the frame (flow px)."""
    height, width = has_flow.shape
    ys, xs = np.mgrid[0:height, 0:width]
    # float64 like the C++ side (x + 0.5 + double(u)), so the boundary test is the same.
    tx = xs + 0.5 + flow[..., 0].astype(np.float64)
    ty = ys + 0.5 + flow[..., 1].astype(np.float64)
    return has_flow & (tx >= 0.0) & (tx < width) & (ty >= 0.0) & (ty < height)


def recompute_valid(
    flow: np.ndarray,
    has_flow: np.ndarray,
    masks: Mapping[str, np.ndarray],
    thresholds: Mapping[str, float],
    use: Sequence[str],
) -> np.ndarray:
    """H x W bool validity under the masks `use` (names from REJECTING_MASKS) and `thresholds`."""
    valid = target_in_frame(flow, has_flow)
    for name in use:
        with np.errstate(invalid="ignore"):
            valid &= masks[name] < np.float32(thresholds[name])  # NaN compares False: rejected
    foreground = masks["foreground"]
    valid &= ~((foreground > 0.0) & (foreground < 1.0))
    return valid
