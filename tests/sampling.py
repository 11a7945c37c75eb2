"""Deterministic point sets that cover a camera's whole domain."""

from __future__ import annotations

import numpy as np

import conica


def sphere_directions(n: int) -> np.ndarray:
    """``n`` unit vectors spread evenly over the whole sphere (a Fibonacci
    lattice: equal-area bands in z, golden-angle steps in azimuth)."""
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    phi = np.pi * (1 + 5 ** 0.5) * i
    s = np.sqrt(1 - z * z)
    return np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=-1)


def direction(theta, phi) -> np.ndarray:
    """Unit vectors at angle ``theta`` from the optical axis, azimuth ``phi``."""
    theta, phi = np.broadcast_arrays(np.asarray(theta, float), np.asarray(phi, float))
    s = np.sin(theta)
    return np.stack([s * np.cos(phi), s * np.sin(phi), np.cos(theta)], axis=-1)


def ray_angle(v: np.ndarray) -> np.ndarray:
    """Angle of the vectors ``v`` (..., 3) from the optical axis, radians."""
    return np.arctan2(np.hypot(v[..., 0], v[..., 1]), v[..., 2])


def interior_directions(camera: conica.CameraModel, n: int, margin: float) -> np.ndarray:
    """Directions among :func:`sphere_directions` that project validly and stay
    valid when tilted ``margin`` radians further from the axis: the valid
    domain less a band along its outer boundary (where finite differences
    would step outside and the fold makes the inverse ill-conditioned)."""
    d = sphere_directions(n)
    theta, phi = ray_angle(d), np.arctan2(d[:, 1], d[:, 0])
    _, valid = camera.project(d)
    _, still_valid = camera.project(direction(np.minimum(theta + margin, np.pi), phi))
    return d[valid & still_valid]


def plane_pixels(camera: conica.CameraModel, azimuths: int = 64) -> np.ndarray:
    """Pixels on rays from the principal point: radii from 1e-6 to 1e3 focal
    lengths (geometric, for the far field) and a fine linear sweep out to three
    image half-diagonals (for image-circle edges)."""
    fu, fv, u0, v0 = camera.params[:4]
    w, h = camera.size
    linear = np.linspace(0, 3 * np.hypot(w, h) / 2 / min(fu, fv), 2000)
    radii = np.concatenate([np.geomspace(1e-6, 1e3, 400), linear])
    phi = np.linspace(0, 2 * np.pi, azimuths, endpoint=False) + 0.1  # off the axes, not only on them
    r, a = np.meshgrid(radii, phi)
    return np.stack([u0 + fu * r * np.cos(a), v0 + fv * r * np.sin(a)], axis=-1).reshape(-1, 2)
