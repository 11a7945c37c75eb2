"""Board views generated through a known camera: the truth for the calibration tests.

Every frame places the board (its centre) on a ray at a chosen angle from
the optical axis, at a distance that makes it cover a given share of the
field, tilted towards the camera by a random amount; the frame is kept only
when every corner projects validly inside the image. Corners are the exact
projections plus Gaussian noise of a given standard deviation, from a seeded
generator.
"""

from __future__ import annotations

import numpy as np

from conica import MODELS, Checkerboard
from conica.calib.observations import Frame, Observations
from conica.covered import difference_from_truth
from conica.transforms import quaternion_from_rotation, transform


def axis_angle(axis, angle: float) -> np.ndarray:
    """The rotation by ``angle`` radians about ``axis`` (Rodrigues)."""
    axis = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def board_poses(board: Checkerboard, view_angles_deg, rng: np.random.Generator, distance: float,
                max_tilt_deg: float = 35.0) -> np.ndarray:
    """One pose (qw..tz) per view angle: the board centre on a ray at that
    angle from the axis (random azimuth), facing the camera within a random
    tilt, turned randomly about its normal by up to 30 degrees."""
    centre = board.points.mean(axis=0)
    poses = []
    for angle in np.radians(view_angles_deg):
        phi = rng.uniform(0, 2 * np.pi)
        d = np.array([np.sin(angle) * np.cos(phi), np.sin(angle) * np.sin(phi), np.cos(angle)])
        # Board z (normal) pointing away from the camera along d, then tilted.
        z = d
        x = np.cross([0.0, 1.0, 0.0], z)
        if np.linalg.norm(x) < 1e-6:
            x = np.array([1.0, 0.0, 0.0])
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        R = np.column_stack([x, y, z])
        tilt_axis = rng.normal(size=3)
        tilt_axis -= tilt_axis @ z * z
        R = axis_angle(tilt_axis, np.radians(rng.uniform(-max_tilt_deg, max_tilt_deg))) @ R
        R = R @ axis_angle(np.array([0.0, 0.0, 1.0]), np.radians(rng.uniform(-30, 30)))
        t = distance * d - R @ centre
        poses.append(np.concatenate([quaternion_from_rotation(R), t]))
    return np.array(poses)


def make_observations(camera, board: Checkerboard, view_angles_deg, seed: int, noise_px: float,
                      distance: float, max_tilt_deg: float = 35.0):
    """``(observations, true_poses)``: the frames whose corners all project
    inside the image, with noise of ``noise_px`` per axis."""
    rng = np.random.default_rng(seed)
    w, h = camera.size
    frames, kept = [], []
    for k, pose in enumerate(board_poses(board, view_angles_deg, rng, distance, max_tilt_deg)):
        uv, valid = camera.project(transform(pose, board.points))
        inside = valid & (uv[:, 0] > 0) & (uv[:, 0] < w - 1) & (uv[:, 1] > 0) & (uv[:, 1] < h - 1)
        if not inside.all():
            continue
        frames.append(Frame(f"view{k:03d}", board.ids, uv + rng.normal(scale=noise_px, size=uv.shape)))
        kept.append(pose)
    return Observations(camera.size, board, frames), np.array(kept)


def _eucm_focal_for(alpha: float, beta: float, angle_deg: float, radius_px: float) -> float:
    """The focal length that puts a ray at ``angle_deg`` at ``radius_px`` (eq. 11)."""
    th = np.radians(angle_deg)
    x, z = np.sin(th), np.cos(th)
    d = np.sqrt(beta * x * x + z * z)
    return radius_px / (x / (alpha * d + (1 - alpha) * z))


def _kb4_focal_for(angle_deg: float, radius_px: float, k) -> float:
    th = np.radians(angle_deg)
    return radius_px / (th * (1 + k[0] * th ** 2 + k[1] * th ** 4 + k[2] * th ** 6 + k[3] * th ** 8))


_F190 = _eucm_focal_for(0.63, 1.02, 95.0, 470.0)
_KB4_K = (0.02, -0.01, 0.003, -0.0005)
_F195 = _kb4_focal_for(97.5, 470.0, _KB4_K)

#: name -> (true camera, largest view angle of the board centre, board distance m).
#: eucm120 spans 120° across its width (conica.field_of_view).
#: The fisheyes put the 190° / 195° image circle (radius 470 px) inside the
#: 960 px height; the corners reach about 105° from the axis sideways.
LENSES = {
    "eucm190": (MODELS["eucm"](fu=_F190, fv=_F190 * 1.002, u0=641.2, v0=478.9, alpha=0.63, beta=1.02,
                               size=(1280, 960)), 88.0, 0.5),
    "kb4_195": (MODELS["kb4"](fu=_F195, fv=_F195 * 0.999, u0=640.7, v0=481.3, k1=_KB4_K[0], k2=_KB4_K[1],
                              k3=_KB4_K[2], k4=_KB4_K[3], size=(1280, 960)), 88.0, 0.5),
    "eucm120": (MODELS["eucm"](fu=470.0, fv=470.7, u0=516.0, v0=380.5, alpha=0.55, beta=1.1, size=(1024, 768)),
                45.0, 0.5),
    "pinhole": (MODELS["pinhole"](fu=800.0, fv=801.0, u0=322.0, v0=241.0, k1=-0.2, k2=0.05, p1=0.001, p2=-0.0005,
                                  k3=0.0, k4=0.0, k5=0.0, k6=0.0, size=(640, 480)), 15.0, 1.0),
}


def lens_observations(name: str, seed: int, noise_px: float, board: Checkerboard, views: int = 30):
    """``(true camera, observations, true poses)`` for a lens of LENSES."""
    cam, max_view, distance = LENSES[name]
    obs, poses = make_observations(cam, board, np.linspace(0.0, max_view, views), seed, noise_px, distance)
    return cam, obs, poses


def covered_error(truth, result) -> float:
    """Median projection difference of ``result``'s camera from the true
    camera over the covered region (conica.covered.difference_from_truth)."""
    return float(difference_from_truth(truth, result)["median_px"])
