"""The initial approximation, with no guess from the user (paper IV-B, made automatic).

The paper starts the optimisation from poses estimated with "fixed
projection parameters" that were chosen by hand. Here they are found:

1. The principal point is the image centre ((w - 1) / 2, (h - 1) / 2).
2. The shape is EUCM's neutral alpha = 0.5, beta = 1: the parabola of eq. 26,
   i.e. the stereographic projection r = 2 f tan(theta / 2). It unprojects
   every pixel (eq. 38 holds everywhere for alpha <= 0.5), sees every ray but
   the one straight back, and is within a few per cent of the pinhole's
   tan(theta) inside 40° and of the equidistant f theta inside 100°, so it
   is a usable first guess for a normal lens and for a 190° fisheye alike.
3. The focal length is the one that makes the board look most like a plane:
   for every candidate f on a log-spaced grid from 0.03 to 20 times the
   image's larger side, each frame's corners are unprojected to rays, the
   frame's pose is fitted to them by the plane-to-sphere homography
   (:func:`conica.calib.poses.pose_from_rays`), and the board is reprojected;
   the score is the median over frames of the frame's RMS error in pixels.
   The best grid value is refined by a golden-section search between its
   neighbours.
4. The poses are those of step 3 at the chosen focal length.

For other models, :func:`fit_model` fits their parameters to a camera of
another model (the solved EUCM, in the pipeline) by least squares on the
pixels of rays spread over the angles the board covered (up to the model's
``max_fit_angle``: 75 deg for the pinhole, which sees less than 90), starting
from the model's ``seed_from_eucm``, which each model's C++ header declares:
KB4 from the equidistant k = 0, pinhole from no distortion, UCM from
xi = alpha / (1 - alpha) (exact when beta = 1, paper section III), Double
Sphere from xi = 0 (where it equals EUCM with beta = 1). From a camera of
another model the start is its fu fv u0 v0 and the model's ``neutral_shape``.
The splined model's start contains the EUCM camera exactly, and its field
``theta_max`` is the fitted angle and a margin (:data:`FIELD_MARGIN`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np

from ..models import MODELS, CameraModel
from ..transforms import quaternion_from_rotation
from .observations import Observations
from .poses import rotations_from_rays

__all__ = ["InitialEstimate", "initial_eucm", "frame_poses", "fit_model", "max_observed_angle"]

#: Focal lengths tried, as multiples of the image's larger side.
FOCAL_RANGE = (0.03, 20.0)
FOCAL_GRID_POINTS = 60
GOLDEN_ITERATIONS = 25

@dataclass
class InitialEstimate:
    camera: CameraModel
    poses: np.ndarray  #: (F, 7) T_cam_board per frame, NaN rows where no pose was found
    score_px: float  #: median over frames of the frame's RMS reprojection error


def _frame_fits(camera: CameraModel, obs: Observations):
    """``(R, t, rms)`` per frame: the pose from the rays of its corners and its
    RMS reprojection error in pixels with that pose (inf where no pose was
    found or a corner does not project with it)."""
    frame_index, point_index, uv = obs.flat()
    n = len(obs.frames)
    rays, ok = camera.unproject(uv)
    points = obs.board.points
    planes = obs.board.planes
    # Each frame's pose starts from the plane with most of its corners: T_cam_target = T_cam_plane T_plane_target.
    plane_of = np.full(obs.board.num_points, -1)
    for k, plane in enumerate(planes):
        plane_of[plane.ids] = k
    counts = np.zeros((n, len(planes)), dtype=np.int64)
    np.add.at(counts, (frame_index[ok], plane_of[point_index[ok]]), 1)
    best = np.argmax(counts, axis=1)
    on_best = ok & (plane_of[point_index] == best[frame_index])
    plane_xy = np.empty((uv.shape[0], 2))
    for k, plane in enumerate(planes):
        mine = plane_of[point_index] == k
        plane_xy[mine] = plane.plane_xy(points[point_index[mine]])
    R_cp, t_cp, good = rotations_from_rays(plane_xy[on_best], rays[on_best], frame_index[on_best], n)
    R_pt = np.stack([p.R_target_plane.T for p in planes])[best]
    t_pt = -np.einsum("fij,fj->fi", R_pt, np.stack([p.t_target_plane for p in planes])[best])
    R = R_cp @ R_pt
    t = np.einsum("fij,fj->fi", R_cp, t_pt) + t_cp
    X = np.einsum("mij,mj->mi", R[frame_index], points[point_index]) + t[frame_index]
    projected, valid = camera.project(X)
    sq = np.where(valid, np.sum((projected - uv) ** 2, axis=1), np.inf)
    count = np.bincount(frame_index, minlength=n)
    with np.errstate(invalid="ignore"):
        rms = np.sqrt(np.bincount(frame_index, sq, minlength=n) / np.maximum(count, 1))
    rms[~good | np.isnan(rms)] = np.inf
    return R, t, rms


def frame_poses(camera: CameraModel, obs: Observations) -> Tuple[np.ndarray, np.ndarray]:
    """Per frame: its pose (qw..tz) from the rays of its corners (NaN where
    none, or where a corner does not project with it) and its RMS
    reprojection error in pixels with that pose (inf where no pose)."""
    R, t, rms = _frame_fits(camera, obs)
    poses = np.full((len(obs.frames), 7), np.nan)
    for k in np.where(np.isfinite(rms))[0]:
        poses[k] = np.concatenate([quaternion_from_rotation(R[k]), t[k]])
    return poses, rms


def _neutral_eucm(obs: Observations, f: float) -> CameraModel:
    w, h = obs.image_size
    eucm = MODELS["eucm"]
    return eucm.from_params([f, f, (w - 1) / 2, (h - 1) / 2, *eucm.neutral_shape], size=obs.image_size)


def _score(obs: Observations, log_f: float) -> float:
    _, _, rms = _frame_fits(_neutral_eucm(obs, float(np.exp(log_f))), obs)
    return float(np.median(rms))


def initial_eucm(obs: Observations) -> InitialEstimate:
    """The EUCM initial approximation of the module text."""
    side = max(obs.image_size)
    grid = np.linspace(np.log(FOCAL_RANGE[0] * side), np.log(FOCAL_RANGE[1] * side), FOCAL_GRID_POINTS)
    scores = np.array([_score(obs, g) for g in grid])
    best = int(np.argmin(scores))
    lo, hi = grid[max(best - 1, 0)], grid[min(best + 1, grid.size - 1)]
    ratio = (np.sqrt(5.0) - 1) / 2
    a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
    fa, fb = _score(obs, a), _score(obs, b)
    for _ in range(GOLDEN_ITERATIONS):
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - ratio * (hi - lo)
            fa = _score(obs, a)
        else:
            lo, a, fa = a, b, fb
            b = lo + ratio * (hi - lo)
            fb = _score(obs, b)
    log_f = a if fa < fb else b
    if min(fa, fb) > scores[best]:
        log_f = grid[best]
    camera = _neutral_eucm(obs, float(np.exp(log_f)))
    poses, rms = frame_poses(camera, obs)
    return InitialEstimate(camera, poses, float(np.median(rms)))


def _sample_rays(max_angle: float, n_angles: int = 40, n_azimuths: int = 16) -> np.ndarray:
    theta = np.linspace(0.0, max_angle, n_angles + 1)[1:]
    phi = np.linspace(0.0, 2 * np.pi, n_azimuths, endpoint=False)
    t, p = np.meshgrid(theta, phi)
    rays = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1).reshape(-1, 3)
    return np.vstack([[0.0, 0.0, 1.0], rays])


#: The parameter of a model whose validity ends where its data do (eucm_spline's field).
FIELD_PARAMETER = "theta_max"
#: How far past the corners' largest ray angle such a field reaches: the solve
#: moves the poses, and the corners at the rim must stay inside.
FIELD_MARGIN = np.radians(5.0)


def fit_model(model: str, source: CameraModel, max_angle: float, fixed: Sequence[str] = (),
              iterations: int = 100) -> CameraModel:
    """The camera of ``model`` whose pixels best match ``source``'s (least
    squares) on rays up to ``max_angle`` radians from the axis (at most the
    model's ``max_fit_angle``), by Levenberg-Marquardt within the model's
    bounds from the start of the module text, with the model's prior where it
    has one; ``fixed`` parameters keep their start."""
    cls = MODELS[model]
    rays = _sample_rays(min(max_angle, cls.max_fit_angle))
    target_uv, ok = source.project(rays)
    rays, target_uv = rays[ok], target_uv[ok]
    lower, upper = np.array(cls.lower_bounds), np.array(cls.upper_bounds)
    if source.model == "eucm":
        start = cls.seed_from_eucm(source).params
    else:
        start = np.concatenate([source.params[:4], cls.neutral_shape])
    if FIELD_PARAMETER in cls.param_names:  # a model valid only over the field its data cover
        start = start.copy()
        start[cls.param_names.index(FIELD_PARAMETER)] = max_angle + FIELD_MARGIN
    params = np.clip(start, lower, upper)
    free = np.array([n not in fixed for n in cls.param_names])

    prior = cls.prior_jacobian()  # the model's prior, as in a calibration (none for a closed-form model)

    def evaluate(p: np.ndarray):
        cam = cls.from_params(p, size=source.size)
        uv, valid, _, d_uv_d_p = cam.project(rays, jacobians=True)
        r = np.concatenate([(uv - target_uv).reshape(-1), prior @ p])
        return valid.all(), r, np.vstack([d_uv_d_p.reshape(-1, p.size), prior])[:, free]

    _, r, J = evaluate(params)
    cost, damping = float(r @ r), 1e-3
    for _ in range(iterations):
        JtJ, Jtr = J.T @ J, J.T @ r
        step = np.zeros_like(params)
        step[free] = np.linalg.solve(JtJ + damping * np.diag(np.diag(JtJ) + 1e-12), -Jtr)
        trial = np.clip(params + step, lower, upper)
        try:
            all_valid, r_t, J_t = evaluate(trial)
        except ValueError:  # outside the model's domain
            all_valid = False
        if all_valid and float(r_t @ r_t) < cost:
            converged = cost - float(r_t @ r_t) < 1e-12 * max(cost, 1.0)
            params, r, J, cost = trial, r_t, J_t, float(r_t @ r_t)
            damping = max(damping / 10, 1e-12)
            if converged:
                break
        else:
            damping *= 10
            if damping > 1e12:
                break
    return cls.from_params(params, size=source.size)


def max_observed_angle(camera: CameraModel, obs: Observations) -> Optional[float]:
    """The largest angle from the optical axis of a corner's ray, radians."""
    uv = np.concatenate([f.corners_px for f in obs.frames])
    rays, ok = camera.unproject(uv)
    if not ok.any():
        return None
    return float(np.arccos(np.clip(rays[ok, 2], -1.0, 1.0)).max())
