"""Synthetic two-view scenes with known truth for the geometry tests."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import conica


def fisheye_185() -> conica.CameraModel:
    """The paper's FE185C057HA-1 lens shape (Table I: alpha 0.629, beta 1.02,
    rounded as in the brief) on a 1296 x 966 sensor; it sees rays up to about
    126 deg from the axis (eq. 39)."""
    return conica.EUCM(fu=330.0, fv=330.0, u0=648.0, v0=483.0, alpha=0.63, beta=1.02, size=(1296, 966))


def narrow_pinhole() -> conica.CameraModel:
    return conica.Pinhole.from_params([500.0, 500.0, 320.0, 240.0] + [0.0] * 8, size=(640, 480))


def rotation(rotvec) -> np.ndarray:
    """Rodrigues' formula, written out here so the truth does not come from the code under test."""
    v = np.asarray(rotvec, dtype=np.float64)
    angle = np.linalg.norm(v)
    if angle == 0:
        return np.eye(3)
    k = v / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def rotation_angle(R1, R2) -> float:
    """Angle (radians) of R1^T R2."""
    c = (np.trace(R1.T @ R2) - 1) / 2
    return float(np.arccos(np.clip(c, -1, 1)))


def angle_from_axis(X) -> np.ndarray:
    X = np.asarray(X)
    return np.arccos(X[..., 2] / np.linalg.norm(X, axis=-1))


@dataclass
class TwoViews:
    camera_a: conica.CameraModel
    camera_b: conica.CameraModel
    R_b_a: np.ndarray
    t_b_a: np.ndarray
    X_a: np.ndarray  # points seen validly by both cameras
    uv_a: np.ndarray
    uv_b: np.ndarray

    @property
    def rays_a(self):
        return self.camera_a.unproject(self.uv_a)[0]

    @property
    def rays_b(self):
        return self.camera_b.unproject(self.uv_b)[0]

    def noisy_rays(self, sigma_px: float, seed: int):
        rng = np.random.default_rng(seed)
        ra, va = self.camera_a.unproject(self.uv_a + rng.normal(scale=sigma_px, size=self.uv_a.shape))
        rb, vb = self.camera_b.unproject(self.uv_b + rng.normal(scale=sigma_px, size=self.uv_b.shape))
        assert (va & vb).all()
        return ra, rb


#: Scene points stay this far inside the 185-deg lens's limit of about 126 deg
#: (eq. 39), so that pixel noise never pushes one past what unprojects.
MAX_ANGLE_DEG = 120.0


def observe(camera_a, camera_b, R_b_a, t_b_a, X_a) -> TwoViews:
    """Keeps the points that both cameras see inside their images, within
    MAX_ANGLE_DEG of both optical axes."""
    X_b = X_a @ R_b_a.T + t_b_a
    uv_a, va = camera_a.project(X_a)
    uv_b, vb = camera_b.project(X_b)
    inside = (np.degrees(angle_from_axis(X_a)) < MAX_ANGLE_DEG) & (np.degrees(angle_from_axis(X_b)) < MAX_ANGLE_DEG)
    keep = va & vb & inside
    for cam, uv in ((camera_a, uv_a), (camera_b, uv_b)):
        w, h = cam.size
        keep &= (uv[:, 0] >= 0) & (uv[:, 0] <= w - 1) & (uv[:, 1] >= 0) & (uv[:, 1] <= h - 1)
    return TwoViews(camera_a, camera_b, R_b_a, t_b_a, X_a[keep], uv_a[keep], uv_b[keep])


#: A motion of a wide-angle rig: 20 deg of rotation, 0.4 m of translation.
R_WIDE = rotation([0.15, 0.3, -0.1])
T_WIDE = np.array([0.3, -0.1, 0.25])


def wide_scene(seed: int, n: int = 300) -> TwoViews:
    """Points all around two 185-deg fisheye cameras, many beyond 90 deg."""
    rng = np.random.default_rng(seed)
    directions = rng.normal(size=(n, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    X = directions * rng.uniform(2.0, 6.0, size=(n, 1))
    cam = fisheye_185()
    return observe(cam, cam, R_WIDE, T_WIDE, X)


#: A floor 1.2 m below camera a (y points down): n_a = (0, 1, 0), d_a = 1.2.
FLOOR_NORMAL = np.array([0.0, 1.0, 0.0])
FLOOR_DISTANCE = 1.2


def floor_scene(seed: int, n: int = 300) -> TwoViews:
    """Points of a floor seen by two 185-deg fisheye cameras, many of them
    beyond 90 deg from the optical axis (behind the image plane)."""
    rng = np.random.default_rng(seed)
    X = np.stack([rng.uniform(-8, 8, n), np.full(n, FLOOR_DISTANCE), rng.uniform(-8, 8, n)], axis=1)
    cam = fisheye_185()
    return observe(cam, cam, R_WIDE, T_WIDE, X)


def true_homography(scene: TwoViews, normal=FLOOR_NORMAL, distance=FLOOR_DISTANCE) -> np.ndarray:
    """Eq. 46 from the scene's own truth, scaled to a middle singular value of 1."""
    H = scene.R_b_a + np.outer(scene.t_b_a, normal) / distance
    return H / np.linalg.svd(H, compute_uv=False)[1]
