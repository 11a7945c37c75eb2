"""Several models fitted on the same corners, side by side (the paper's Table II).

For each model: the full calibration (:func:`conica.calib.calibrate.calibrate_observations`)
gives sigma_x, sigma_y, the RMS and the solve time; then a k-fold
cross-validation gives ``cv_rms_px``, so that a model with more parameters
cannot win by fitting the noise:

- the frames are dealt round-robin into ``folds`` folds (frame k in fold
  k mod folds), at most one fold per frame and never fewer than 3 frames to
  fit on;
- for each fold, the model is calibrated on the other frames; each held-out
  frame's pose is then initialised from its rays with the fitted camera
  (:func:`conica.calib.initial.frame_poses`) and refined by the solver with
  every intrinsic fixed;
- ``cv_rms_px`` is the RMS residual norm over all held-out corners, leaving
  out those above the fit's outlier threshold (counted in ``cv_outliers``)
  and those the fitted model cannot project (counted in ``cv_invalid``).

A model that cannot be calibrated on the data gets an ``error`` instead of numbers.
"""

from __future__ import annotations

import json
import os
from typing import Dict, List, Optional, Sequence, Union

import numpy as np

from ..atomic import write_text_atomic
from ..errors import InputError
from ..models import MODELS, CameraModel
from .calibrate import calibrate_observations
from .initial import frame_poses
from .observations import Frame, Observations
from .poses import MIN_CORNERS_FOR_POSE
from .robust import frame_residuals
from .solve import solve

__all__ = ["compare_models", "cross_validate", "write_comparison", "comparison_table", "DEFAULT_FOLDS"]

DEFAULT_FOLDS = 5


def _held_out_residuals(camera: CameraModel, obs: Observations) -> List[np.ndarray]:
    """Per held-out frame, its residuals with the intrinsics fixed (NaN rows: invalid)."""
    poses, _ = frame_poses(camera, obs)
    out = []
    for k, frame in enumerate(obs.frames):
        if np.isnan(poses[k, 0]):
            out.append(np.full((frame.ids.size, 2), np.nan))
            continue
        ok = np.isfinite(frame_residuals(camera, poses[k], frame, obs.board.points)).all(axis=1)
        if ok.sum() < MIN_CORNERS_FOR_POSE:
            out.append(np.full((frame.ids.size, 2), np.nan))
            continue
        one = Observations(obs.image_size, obs.board, [Frame(frame.name, frame.ids[ok], frame.corners_px[ok])])
        sol = solve(camera, poses[k:k + 1], one, fixed=camera.param_names, loss="huber", compute_covariance=False)
        out.append(frame_residuals(camera, sol.poses[0], frame, obs.board.points))
    return out


def cross_validate(obs: Observations, model: str, folds: int = DEFAULT_FOLDS,
                   fixed: Optional[Sequence[str]] = None) -> Dict[str, object]:
    """``{"cv_rms_px", "cv_corners", "cv_outliers", "cv_invalid", "folds"}``
    of the module text; ``cv_rms_px`` is None with fewer than 4 frames."""
    n = len(obs.frames)
    folds = min(folds, n)
    if n - int(np.ceil(n / max(folds, 1))) < 3:
        return {"cv_rms_px": None, "cv_corners": 0, "cv_outliers": 0, "cv_invalid": 0, "folds": 0}
    squares, corners, outliers, invalid = 0.0, 0, 0, 0
    for fold in range(folds):
        test = [k for k in range(n) if k % folds == fold]
        train = [k for k in range(n) if k % folds != fold]
        result = calibrate_observations(obs.subset(train), model, fixed=fixed)
        threshold = float(result.outliers["threshold_px"])
        for res in _held_out_residuals(result.camera, obs.subset(test)):
            norm = np.linalg.norm(res, axis=1)
            finite = np.isfinite(norm)
            keep = finite & (norm <= threshold)
            invalid += int((~finite).sum())
            outliers += int((finite & ~keep).sum())
            corners += int(keep.sum())
            squares += float((norm[keep] ** 2).sum())
    rms = float(np.sqrt(squares / corners)) if corners else None
    return {"cv_rms_px": rms, "cv_corners": corners, "cv_outliers": outliers, "cv_invalid": invalid, "folds": folds}


def compare_models(obs: Observations, models: Sequence[str], folds: int = DEFAULT_FOLDS,
                   fixed: Optional[Dict[str, Sequence[str]]] = None) -> List[Dict[str, object]]:
    """One row per model, in the order given (see the module text). ``fixed``
    maps a model name to the parameters it holds fixed (default: the
    pipeline's DEFAULT_FIXED)."""
    rows = []
    for model in models:
        if model not in MODELS:
            raise InputError(f"--compare: unknown camera model '{model}' (known: {', '.join(MODELS)})")
        held = None if fixed is None else fixed.get(model)
        try:
            result = calibrate_observations(obs, model, fixed=held)
            row: Dict[str, object] = {
                "model": model, "n_params": len(MODELS[model].param_names) - len(result.fixed),
                "sigma_px": [result.sigma_px[0], result.sigma_px[1]], "rms_px": result.rms_px,
                "solve_s": result.solve_s, "frames_used": result.frames_used,
                "params": result.camera.params_dict()}
            row.update(cross_validate(obs, model, folds, held))
        except InputError as e:
            row = {"model": model, "n_params": len(MODELS[model].param_names), "sigma_px": None, "rms_px": None,
                   "solve_s": None, "cv_rms_px": None, "error": str(e)}
        rows.append(row)
    return rows


def write_comparison(rows: List[Dict[str, object]], path: Union[str, os.PathLike]) -> None:
    """``{"models": rows}`` as JSON, atomically."""
    write_text_atomic(path, json.dumps({"models": rows}, indent=1) + "\n")


def comparison_table(rows: List[Dict[str, object]]) -> str:
    """The console table: model, free parameters, sigma_x, sigma_y, RMS, cross-validated RMS, solve time."""
    def num(x, fmt):
        return format(x, fmt) if x is not None else "-"

    lines = ["model    n  sigma_x  sigma_y   rms_px  cv_rms_px  solve_s"]
    for r in rows:
        if "error" in r:
            lines.append(f"{r['model']:<7} {r['n_params']:2d}  failed: {r['error']}")
            continue
        sx, sy = r["sigma_px"]
        lines.append(f"{r['model']:<7} {r['n_params']:2d}  {sx:7.4f}  {sy:7.4f}  {r['rms_px']:7.4f}  "
                     f"{num(r['cv_rms_px'], '9.4f')}  {r['solve_s']:7.3f}")
    return "\n".join(lines)
