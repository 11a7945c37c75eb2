"""Fixtures for the synthetic-image tests: the default board, lenses, and
small renderers (module-scoped: the sub-pixel rays are built once)."""

from __future__ import annotations

import math

import pytest

import conica
from conica.synth import DEFAULT_BOARD, Lens


@pytest.fixture(scope="session")
def board() -> conica.Checkerboard:
    return DEFAULT_BOARD


@pytest.fixture(scope="session")
def small_fisheye() -> Lens:
    """The fisheye185 preset at half its size (648 x 483): the same lens
    shape, a quarter of the pixels, for tests that need no full-size image."""
    camera = conica.EUCM(fu=149.0, fv=148.85, u0=325.0, v0=241.6, alpha=0.63, beta=1.02, size=(648, 483))
    return Lens("small-fisheye", camera, half_fov=math.radians(92.5))
