"""Several models fitted on the same corners, side by side (the paper's Table II).

Every model is fitted and judged on one common set of frames and corners,
so that no model can look better by discarding its own misfits:

- **the common set** is the EUCM seed's inliers on the frames it used (the
  robust fit every model starts from, :class:`conica.calib.seeds.Seeds`);
  each model is solved by least squares on exactly those corners
  (:func:`conica.calib.seeds.common_fits`), and its ``rms_px`` and
  ``sigma_px`` are over them. A model that contains another of the
  comparison (:data:`conica.calib.seeds.CONTAINS`: EUCM contains UCM, UCM-D
  contains UCM, EUCMT contains EUCM) also starts from that model's solution and keeps the better
  fit, so it never reports a worse fit than the model it contains;
- **cross-validation** (k folds) gives ``cv_rms_px``, so that a model with
  more parameters cannot win by fitting the noise: the common frames are
  dealt round-robin into ``folds`` folds (the k-th in fold k mod folds), at
  most one fold per frame and never fewer than 3 frames to fit on; for each
  fold every model is fitted as above on the other frames (their own EUCM
  seed's inliers); each held-out frame's pose is initialised from its rays
  with the fitted camera (:func:`conica.calib.initial.frame_poses`) and the
  held-out poses are refined together by one robust solve with every
  intrinsic fixed. ``cv_rms_px`` is the RMS residual norm over every
  held-out corner that projects, outliers of the data included (the same
  corners for every model), ``cv_median_px`` their median (a figure that
  gross corner errors do not move), and ``cv_invalid`` counts the held-out
  corners the model cannot project or whose frame it cannot pose.

:func:`choose_model` picks the model with the lowest ``cv_rms_px`` among
those that project every held-out corner. A model that cannot be
calibrated on the data gets an ``error`` instead of numbers.
"""

from __future__ import annotations

import json
from typing import Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ..bow import bow_list, bow_rows
from ..errors import CalibrationError
from ..models import MODELS, model_class
from .fit import Fit, fit_poses
from .initial import frame_poses
from .observations import Observations
from .result import residual_statistics
from .seeds import Fixed, Seeds, common_fits, fixed_parameters

__all__ = ["compare_models", "cross_validate", "choose_model", "comparison_json", "comparison_table",
           "DEFAULT_FOLDS"]

DEFAULT_FOLDS = 5
#: The cross-validation of fewer frames than this: every fold must leave 3 to fit on.
_NO_CV = {"cv_rms_px": None, "cv_median_px": None, "cv_corners": 0, "cv_invalid": 0, "folds": 0}


def _common_frames(seeds: Seeds) -> List[int]:
    """The frames of the common set: those the seed of all frames used."""
    return [int(k) for k in np.where(seeds.get(range(len(seeds.obs.frames))).frames_used)[0]]


def cross_validate(seeds: Seeds, models: Sequence[str], folds: int = DEFAULT_FOLDS,
                   fixed: Optional[Mapping[str, Tuple[str, ...]]] = None) -> Dict[str, Dict[str, object]]:
    """Per model, ``{"cv_rms_px", "cv_median_px", "cv_corners", "cv_invalid",
    "folds"}`` of the module text over the common frames of ``seeds.obs``
    (``cv_error`` too where a fold's fit failed); ``cv_rms_px`` is None with
    fewer than 4 of them. ``fixed`` maps a model to its fixed parameters
    (default: each model's default)."""
    fixed = {m: tuple(fixed[m]) if fixed is not None and m in fixed else fixed_parameters(m) for m in models}
    frames = _common_frames(seeds)
    n = len(frames)
    folds = min(folds, n)
    if folds < 2 or n - int(np.ceil(n / folds)) < 3:
        return {m: dict(_NO_CV) for m in models}
    norms: Dict[str, List[np.ndarray]] = {m: [] for m in models}
    failed: Dict[str, str] = {}
    for fold in range(folds):
        test = [frames[i] for i in range(n) if i % folds == fold]
        train = [frames[i] for i in range(n) if i % folds != fold]
        held = seeds.subset(test)
        frame_index, _, _ = held.flat()
        for model, fit in common_fits(seeds, models, train, fixed).items():
            if isinstance(fit, CalibrationError):
                failed.setdefault(model, f"fold {fold + 1} of {folds}: {fit}")
                continue
            poses, _ = frame_poses(fit.camera, held)
            residuals = fit_poses(fit.camera, poses, held, use=~np.isnan(poses[frame_index, 0]), bow=fit.bow)
            norms[model].append(np.linalg.norm(residuals, axis=1))
    out: Dict[str, Dict[str, object]] = {}
    for model in models:
        if model in failed:
            out[model] = dict(_NO_CV, cv_error=failed[model])
            continue
        norm = np.concatenate(norms[model])
        finite = norm[np.isfinite(norm)]
        out[model] = {"cv_rms_px": float(np.sqrt(np.mean(finite ** 2))) if finite.size else None,
                      "cv_median_px": float(np.median(finite)) if finite.size else None,
                      "cv_corners": int(finite.size), "cv_invalid": int(norm.size - finite.size), "folds": folds}
    return out


def _row(model: str, fit: Union[Fit, CalibrationError], held: Tuple[str, ...], common: np.ndarray) -> Dict[str, object]:
    n_params = len(MODELS[model].param_names) - len(held)
    if isinstance(fit, CalibrationError):
        return {"model": model, "n_params": n_params, "sigma_px": None, "rms_px": None, "solve_s": None,
                "cv_rms_px": None, "error": str(fit)}
    rms_px, sigma_px = residual_statistics(fit.residuals[common])
    return {"model": model, "n_params": n_params - len(fit.held), **({"held": dict(fit.held)} if fit.held else {}),
            "corners": int(common.sum()),
            "frames_used": int(fit.frames_used.sum()),
            "sigma_px": list(sigma_px),
            "rms_px": rms_px,
            "solve_s": fit.solve_s, "params": fit.camera.params_dict(),
            **({} if fit.bow is None else {"bow_m": bow_list(fit.bow)})}


def compare_models(obs: Observations, models: Sequence[str], folds: int = DEFAULT_FOLDS, fixed: Fixed = None, *,
                   calibrated: Optional[str] = None,
                   seeds: Optional[Seeds] = None) -> List[Dict[str, object]]:
    """One row per model, in the order given (see the module text). ``fixed``
    as for :func:`conica.calib.calibrate.calibrate` (a list is ``calibrated``'s).
    Raises CalibrationError where the EUCM seed of all frames fails."""
    for model in models:
        model_class(model)
    fixed_eucm = fixed_parameters("eucm", fixed, calibrated)
    if seeds is None or seeds.obs is not obs or seeds.fixed_eucm != fixed_eucm:
        seeds = Seeds(obs, fixed_eucm)
    held = {m: fixed_parameters(m, fixed, calibrated) for m in models}
    everything = range(len(obs.frames))
    common = seeds.get(everything).status == 0
    fits = common_fits(seeds, models, everything, held)
    cv = cross_validate(seeds, models, folds, held)
    rows = []
    for model in models:
        row = _row(model, fits[model], held[model], common)
        if "error" not in row:
            row.update(cv[model])
        rows.append(row)
    return rows


def choose_model(rows: List[Dict[str, object]]) -> Dict[str, object]:
    """The model of ``rows`` with the lowest ``cv_rms_px`` among those with
    the fewest ``cv_invalid`` (a model that cannot project some held-out
    corners is judged on fewer of them, so it is chosen only when none can):
    ``{"model", "rule", "cv_rms_px", "runner_up", "margin_px", "why"}``.
    Raises CalibrationError when no row has a cross-validated error."""
    usable = [r for r in rows if r.get("cv_rms_px") is not None]
    if not usable:
        reasons = "; ".join(f"{r['model']}: {r.get('error') or r.get('cv_error') or 'too few frames'}" for r in rows)
        raise CalibrationError("no model has a cross-validated error to choose by (it needs at least 4 frames the "
                               f"EUCM seed used): {reasons}")
    fewest = min(r["cv_invalid"] for r in usable)
    ranked = sorted((r for r in usable if r["cv_invalid"] == fewest), key=lambda r: r["cv_rms_px"])
    best = ranked[0]
    rule = "lowest cv_rms_px" + (f" of the models with the fewest held-out corners not projected ({fewest})"
                                 if any(r["cv_invalid"] for r in usable) else "")
    choice: Dict[str, object] = {"model": best["model"], "rule": rule, "cv_rms_px": best["cv_rms_px"],
                                 "runner_up": None, "margin_px": None}
    why = f"{best['model']}: {rule}, {best['cv_rms_px']:.4f} px"
    if len(ranked) > 1:
        second = ranked[1]
        choice["runner_up"], choice["margin_px"] = second["model"], second["cv_rms_px"] - best["cv_rms_px"]
        why += (f", {choice['margin_px']:.4f} px ({100 * choice['margin_px'] / second['cv_rms_px']:.1f} %) below "
                f"{second['model']}'s {second['cv_rms_px']:.4f} px")
    ranked_names = {r["model"] for r in ranked}
    left = [f"{r['model']} ({_unranked(r)})" for r in rows if r["model"] not in ranked_names]
    if left:
        why += "; not ranked: " + ", ".join(left)
    choice["why"] = why
    return choice


def _unranked(row: Dict[str, object]) -> str:
    """Why :func:`choose_model` did not rank ``row``."""
    if "error" in row:
        return "not fitted"
    if "cv_error" in row:
        return "its cross-validation failed"
    if row.get("cv_rms_px") is None:
        return "too few frames"
    return f"{row['cv_invalid']} held-out corners not projected"


def comparison_json(rows: List[Dict[str, object]], run: str, choice: Optional[Dict[str, object]] = None) -> str:
    """The text of comparison.json: ``{"run": run, "models": rows}``, and
    ``"choice"`` (:func:`choose_model`) where the model was chosen."""
    doc: Dict[str, object] = {"run": run, "models": rows}
    if choice is not None:
        doc["choice"] = choice
    return json.dumps(doc, indent=1) + "\n"


def comparison_table(rows: List[Dict[str, object]]) -> str:
    """The console table: model, free parameters, common corners, sigma_x,
    sigma_y, RMS, cross-validated RMS and median, held-out corners not
    projected, solve time, and the board's bow where it was solved."""
    def num(x, fmt):
        return format(x, fmt) if x is not None else "-"

    def bow(r):
        if "bow_m" not in r:
            return ""
        rows = bow_rows(np.array(r["bow_m"], dtype=np.float64))  # a board held flat: None, read as NaN
        return "  " + " ".join("({:.3f}, {:.3f})".format(*(1e3 * row)) for row in rows)

    bows = any("bow_m" in r for r in rows)
    lines = ["model    n  corners  sigma_x  sigma_y   rms_px  cv_rms_px  cv_median_px  cv_invalid  solve_s"
             + ("  bow (mm)" if bows else "")]
    for r in rows:
        if "error" in r:
            lines.append(f"{r['model']:<7} {r['n_params']:2d}  failed: {r['error']}")
            continue
        sx, sy = r["sigma_px"]
        lines.append(f"{r['model']:<7} {r['n_params']:2d}  {r['corners']:7d}  {sx:7.4f}  {sy:7.4f}  "
                     f"{r['rms_px']:7.4f}  {num(r['cv_rms_px'], '9.4f')}  {num(r['cv_median_px'], '12.4f')}  "
                     f"{r['cv_invalid']:10d}  {r['solve_s']:7.3f}{bow(r)}")
        for name, why in r.get("held", {}).items():
            lines.append(f"           {name} {why}")
        if "cv_error" in r:
            lines.append(f"           cross-validation failed: {r['cv_error']}")
    return "\n".join(lines)
