"""RANSAC over correspondences with an angular inlier threshold."""

from __future__ import annotations

import math
from typing import Callable, Optional, Tuple, TypeVar, Union

import numpy as np

Model = TypeVar("Model")
Seed = Union[None, int, np.random.Generator]


def ransac(n: int, sample_size: int, fit: Callable[[np.ndarray], Model],
           errors: Callable[[Model], np.ndarray], threshold: float, rng: Seed = None,
           confidence: float = 0.999, max_iterations: int = 2000) -> np.ndarray:
    """The inlier mask of the best model found by RANSAC.

    ``fit(indices)`` makes a model from a minimal sample (raising ValueError
    for a degenerate one, which is skipped); ``errors(model)`` gives each
    correspondence's error (radians); inliers have error < ``threshold``.
    The number of iterations adapts to the best inlier ratio so far for the
    given ``confidence``. ``rng`` is a seed or a numpy Generator (seed every
    random generator: the same seed gives the same result). Raises
    ValueError when no sample gave a model.
    """
    if not threshold > 0:
        raise ValueError(f"the RANSAC threshold must be > 0 radians, got {threshold}")
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    best: Optional[np.ndarray] = None
    best_count = 0
    needed = max_iterations
    it = 0
    while it < min(needed, max_iterations):
        it += 1
        sample = gen.choice(n, size=sample_size, replace=False)
        try:
            model = fit(sample)
        except ValueError:
            continue
        inliers = errors(model) < threshold
        count = int(inliers.sum())
        if count > best_count:
            best, best_count = inliers, count
            ratio = count / n
            if ratio >= 1.0:
                break
            miss = 1.0 - ratio ** sample_size
            needed = math.ceil(math.log(1.0 - confidence) / math.log(miss)) if miss < 1.0 else max_iterations
    if best is None or best_count < sample_size:
        raise ValueError(f"RANSAC found no model with {sample_size} or more inliers in {it} samples "
                         f"(threshold {threshold:g} rad): degenerate data or a threshold too small")
    return best


def fit_pairs(a: np.ndarray, b: np.ndarray, sample_size: int, fit: Callable[[np.ndarray, np.ndarray], Model],
              errors: Callable[[Model, np.ndarray, np.ndarray], np.ndarray], threshold: Optional[float],
              rng: Seed = None, confidence: float = 0.999,
              max_iterations: int = 2000) -> Tuple[Model, np.ndarray]:
    """A model of the ray pairs (a, b) and its inlier mask: ``fit(a, b)`` on
    every pair where ``threshold`` is None (all inliers); else RANSAC over
    minimal samples of ``sample_size`` pairs, then ``fit`` on its inliers,
    whose inliers are those with ``errors(model, a, b) < threshold``."""
    if threshold is None:
        return fit(a, b), np.ones(len(a), dtype=bool)
    inliers = ransac(len(a), sample_size, lambda idx: fit(a[idx], b[idx]), lambda m: errors(m, a, b), threshold,
                     rng, confidence, max_iterations)
    model = fit(a[inliers], b[inliers])
    return model, errors(model, a, b) < threshold
