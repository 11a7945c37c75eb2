"""The one shape check of the batch calls: every function that takes points,
pixels or rays as ``(..., width)`` arrays reads them through :func:`as_batch`."""

from __future__ import annotations

from typing import Any, Tuple

import numpy as np

__all__ = ["as_batch"]


def as_batch(a: Any, width: int, what: str) -> Tuple[np.ndarray, Tuple[int, ...]]:
    """``a`` as a contiguous ``(n, width)`` float64 array, and its leading
    shape; a ValueError naming ``what`` and the shapes otherwise."""
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != width:
        raise ValueError(f"{what} must have shape (..., {width}), got {arr.shape}")
    return np.ascontiguousarray(arr.reshape(-1, width)), arr.shape[:-1]
