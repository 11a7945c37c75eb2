"""Several models fitted on the same corners, side by side (the paper's Table II).

For each model: the full calibration gives sigma_x, sigma_y, the RMS and the
solve time; then a k-fold cross-validation gives ``cv_rms_px``, so that a
model with more parameters cannot win by fitting the noise:

- the frames are dealt round-robin into ``folds`` folds (frame k in fold
  k mod folds), at most one fold per frame and never fewer than 3 frames to
  fit on;
- for each fold, the model is fitted on the other frames from their EUCM
  seed (shared by every model: :class:`conica.calib.seeds.Seeds`); each
  held-out frame's pose is then initialised from its rays with the fitted
  camera (:func:`conica.calib.initial.frame_poses`) and the held-out poses
  are refined together by one solve with every intrinsic fixed;
- ``cv_rms_px`` is the RMS residual norm over all held-out corners, leaving
  out those above the fit's outlier threshold (counted in ``cv_outliers``)
  and those the fitted model cannot project (counted in ``cv_invalid``).

A model that cannot be calibrated on the data gets an ``error`` instead of numbers.
"""

from __future__ import annotations

import json
from typing import Dict, List, Optional, Sequence

import numpy as np

from ..errors import CalibrationError
from ..models import MODELS, model_class
from .seeds import Fixed, Seeds, fixed_parameters, model_fit
from .fit import fit_poses
from .initial import frame_poses
from .observations import Observations

__all__ = ["compare_models", "cross_validate", "comparison_json", "comparison_table", "DEFAULT_FOLDS"]

DEFAULT_FOLDS = 5


def cross_validate(seeds: Seeds, model: str, folds: int = DEFAULT_FOLDS, fixed: Sequence[str] = ()) -> Dict[str, object]:
    """``{"cv_rms_px", "cv_corners", "cv_outliers", "cv_invalid", "folds"}``
    of the module text over ``seeds.obs``; ``cv_rms_px`` is None with fewer than 4 frames."""
    n = len(seeds.obs.frames)
    folds = min(folds, n)
    if n - int(np.ceil(n / max(folds, 1))) < 3:
        return {"cv_rms_px": None, "cv_corners": 0, "cv_outliers": 0, "cv_invalid": 0, "folds": 0}
    squares, corners, outliers, invalid = 0.0, 0, 0, 0
    for fold in range(folds):
        test = [k for k in range(n) if k % folds == fold]
        train = [k for k in range(n) if k % folds != fold]
        fit = model_fit(model, seeds, train, tuple(fixed))
        held = seeds.subset(test)
        poses, _ = frame_poses(fit.camera, held)
        frame_index, _, _ = held.flat()
        residuals = fit_poses(fit.camera, poses, held, use=~np.isnan(poses[frame_index, 0]))
        norm = np.linalg.norm(residuals, axis=1)
        finite = np.isfinite(norm)
        keep = finite & (norm <= fit.threshold_px)
        invalid += int((~finite).sum())
        outliers += int((finite & ~keep).sum())
        corners += int(keep.sum())
        squares += float((norm[keep] ** 2).sum())
    rms = float(np.sqrt(squares / corners)) if corners else None
    return {"cv_rms_px": rms, "cv_corners": corners, "cv_outliers": outliers, "cv_invalid": invalid, "folds": folds}


def compare_models(obs: Observations, models: Sequence[str], folds: int = DEFAULT_FOLDS, fixed: Fixed = None, *,
                   calibrated: Optional[str] = None,
                   seeds: Optional[Seeds] = None) -> List[Dict[str, object]]:
    """One row per model, in the order given (see the module text). ``fixed``
    as for :func:`conica.calib.calibrate.calibrate` (a list is ``calibrated``'s)."""
    for model in models:
        model_class(model)
    fixed_eucm = fixed_parameters("eucm", fixed, calibrated)
    if seeds is None or seeds.obs is not obs or seeds.fixed_eucm != fixed_eucm:
        seeds = Seeds(obs, fixed_eucm)
    rows = []
    for model in models:
        held = fixed_parameters(model, fixed, calibrated)
        try:
            fit = model_fit(model, seeds, range(len(obs.frames)), held)
            r = fit.residuals[fit.status == 0]
            row: Dict[str, object] = {
                "model": model, "n_params": len(MODELS[model].param_names) - len(held),
                "sigma_px": [float(np.std(r[:, 0])), float(np.std(r[:, 1]))],
                "rms_px": float(np.sqrt(np.mean(np.sum(r ** 2, axis=1)))),
                "solve_s": fit.solve_s, "frames_used": int(fit.frames_used.sum()),
                "params": fit.camera.params_dict()}
            row.update(cross_validate(seeds, model, folds, held))
        except CalibrationError as e:
            row = {"model": model, "n_params": len(MODELS[model].param_names), "sigma_px": None, "rms_px": None,
                   "solve_s": None, "cv_rms_px": None, "error": str(e)}
        rows.append(row)
    return rows


def comparison_json(rows: List[Dict[str, object]], run: str) -> str:
    """The text of comparison.json: ``{"run": run, "models": rows}``."""
    return json.dumps({"run": run, "models": rows}, indent=1) + "\n"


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
