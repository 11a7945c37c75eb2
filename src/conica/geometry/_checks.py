"""Input checks shared by the two-view functions: every problem is a
ValueError that names the argument and says what was expected."""

from __future__ import annotations

from typing import Any, Tuple

import numpy as np

from ..arrays import as_batch


def unit_rays(rays: Any, name: str) -> np.ndarray:
    """``rays`` as a float64 ``(n, 3)`` array of unit vectors; rejects other
    shapes, non-finite values and zero vectors (a ray has a direction)."""
    r, lead = as_batch(rays, 3, name)
    if len(lead) != 1:
        raise ValueError(f"{name} must have shape (n, 3), got {np.shape(rays)}")
    bad = ~np.isfinite(r).all(axis=1)
    if bad.any():
        raise ValueError(f"{name}: {int(bad.sum())} of {len(r)} rays are not finite "
                         f"(first at row {int(np.argmax(bad))}); "
                         "drop the correspondences whose pixels did not unproject")
    norm = np.linalg.norm(r, axis=1)
    if (norm == 0).any():
        raise ValueError(f"{name}: row {int(np.argmax(norm == 0))} is the zero vector, which is not a direction")
    return r / norm[:, None]


def ray_pairs(rays_a: Any, rays_b: Any, minimum: int, what: str) -> Tuple[np.ndarray, np.ndarray]:
    """Two checked ray arrays of the same length, at least ``minimum`` long."""
    a, b = unit_rays(rays_a, "rays_a"), unit_rays(rays_b, "rays_b")
    if len(a) != len(b):
        raise ValueError(f"rays_a has {len(a)} rows and rays_b {len(b)}: correspondences come in pairs")
    if len(a) < minimum:
        raise ValueError(f"{what} needs at least {minimum} correspondences, got {len(a)}")
    return a, b


def rotation(R: Any, name: str) -> np.ndarray:
    """A 3 x 3 rotation matrix (orthonormal, det +1 to 1e-6)."""
    m = np.asarray(R, dtype=np.float64)
    if m.shape != (3, 3):
        raise ValueError(f"{name} must have shape (3, 3), got {m.shape}")
    if not np.isfinite(m).all() or not np.allclose(m @ m.T, np.eye(3), atol=1e-6) or np.linalg.det(m) < 0:
        raise ValueError(f"{name} is not a rotation matrix (orthonormal with determinant +1)")
    return m


def vector3(t: Any, name: str) -> np.ndarray:
    v = np.asarray(t, dtype=np.float64).reshape(-1)
    if v.shape != (3,) or not np.isfinite(v).all():
        raise ValueError(f"{name} must be 3 finite numbers, got {np.asarray(t).shape}")
    return v
