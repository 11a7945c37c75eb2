"""The report's verdict, its reasons and the advice, derived from the numbers.

The image is cut into 3 x 3 regions (:data:`REGIONS`, "top-left" ...
"bottom-right"). Per region: the inlier corners in it and the median
projection uncertainty at infinity (:mod:`conica.uncertainty`) over its
pixels that have a ray. The verdict is the worst of:

* **poor**: an RMS error above :data:`conica.calib.sanity.WARN_RMS_PX`, or
  a region of the image with no corners at all while a neighbour has them
  (nothing constrains the model there), or no uncertainty (the problem is
  degenerate);
* **usable with care**: any warning of the calibration
  (:mod:`conica.calib.sanity`), a region whose median uncertainty is
  above :data:`UNCERTAIN_PX`, or **model misfit**;
* **good** otherwise.

Model misfit is when the projection uncertainty, which propagates corner
noise only, is a lower bound dominated by model error. Its evidence, the
first of these that holds:

1. the cross-validation (``result.cross_validation``: asked for, or the
   calibration's automatic halves): the calibrated model's median covered
   difference between the groups is above :data:`MISFIT_RATIO` times their
   median combined uncertainty;
2. the residuals: their per-axis deviation is above :data:`NOISE_RATIO`
   times the corner noise estimated from neighbouring corners
   (:func:`neighbour_noise_px`). A model whose error inflates its residuals
   also inflates its uncertainty, which can then cover the halves'
   difference: the residuals still tell.

The verdict then says so and recommends a more flexible model: the one of
the cross-validation with the lowest covered difference, or a
cross-validation to find it.

The uncertainty is also reported by ring (:data:`RINGS`: the distance from
the image centre over the largest distance of a pixel with a ray, cut in
thirds), over the covered region (:mod:`conica.covered`) and apart from it
over the extrapolated rest.

Each reason names its number; each advice line says what to do about one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..calib.cross_validation import median_covered_px
from ..calib.result import CalibrationResult
from ..calib.sanity import WARN_RMS_PX
from ..covered import COVERED_PX, covered_mask, inlier_corners
from ..errors import CalibrationError
from ..uncertainty import JointCovariance, UncertaintyMap, joint_covariance, uncertainty_map

__all__ = ["REGIONS", "RINGS", "UNCERTAIN_PX", "MISFIT_RATIO", "NOISE_RATIO", "Assessment", "assess", "region_of",
           "ring_uncertainty", "neighbour_noise_px", "misfit"]

#: Rows, then columns, of the 3 x 3 regions of the image.
REGIONS = (("top-left", "top", "top-right"), ("left", "centre", "right"), ("bottom-left", "bottom", "bottom-right"))
#: A median projection uncertainty above one pixel in a region is larger than
#: the corner noise of any usable detector (0.1-0.5 px): the data, not the
#: noise, limit the camera there.
UNCERTAIN_PX = 1.0
GOOD, CARE, POOR = "good", "usable with care", "poor"
#: Rings of the image by distance from its centre, as fractions of the largest distance of a pixel with a ray.
RINGS = (("centre", 0.0, 1 / 3), ("mid", 1 / 3, 2 / 3), ("rim", 2 / 3, 1.0 + 1e-9))
#: Cross-validation differences above this multiple of the combined
#: uncertainty are not noise: with noise alone the median difference is
#: about 1.2 times the per-axis combined deviation (Rayleigh), at most the
#: worst-direction deviation used here, and less still where the fitted
#: rotation absorbs part of it (EUCM on EUCM renders of 5-frame halves: 0.25).
MISFIT_RATIO = 2.0
#: Residuals above this multiple of the neighbour-difference noise estimate
#: carry a smooth, systematic part: the model's (or the board's) error.
NOISE_RATIO = 1.5


@dataclass
class Assessment:
    verdict: str  #: "good", "usable with care" or "poor"
    reasons: List[str]
    advice: List[str]
    region_corners: Dict[str, int]
    region_uncertainty_px: Dict[str, float]  #: NaN where the region has no ray (outside a fisheye's circle)
    joint: Optional[JointCovariance]
    umap: Optional[UncertaintyMap]
    uncertainty_message: str = "ok"  #: why there is no uncertainty, where there is none
    rejected_fraction: float = 0.0
    covered: Optional[np.ndarray] = None  #: (H, W) bool on umap's grid: within COVERED_PX of a used corner
    #: ring -> {"covered_px", "extrapolated_px" (median uncertainties, NaN where none), "covered_fraction"}
    ring_uncertainty: Optional[Dict[str, Dict[str, float]]] = None
    noise_px: Optional[float] = None  #: corner noise per axis from neighbouring corners (neighbour_noise_px)
    misfit: Optional[str] = None  #: the evidence of model misfit, None where there is none


def region_of(uv: np.ndarray, size) -> List[str]:
    """The region name of every pixel ``uv`` ``(N, 2)``."""
    w, h = size
    col = np.clip((np.asarray(uv)[:, 0] + 0.5) * 3 // w, 0, 2).astype(int)
    row = np.clip((np.asarray(uv)[:, 1] + 0.5) * 3 // h, 0, 2).astype(int)
    return [REGIONS[r][c] for r, c in zip(row, col)]


def ring_uncertainty(umap: UncertaintyMap, covered: np.ndarray) -> Dict[str, Dict[str, float]]:
    """Per ring of :data:`RINGS`: the median uncertainty over its covered
    pixels and over the rest (NaN where a part is empty) and the fraction
    of its pixels with a ray that are covered."""
    uu, vv = np.meshgrid(umap.u, umap.v)
    r = np.hypot(uu - (umap.u[0] + umap.u[-1]) / 2, vv - (umap.v[0] + umap.v[-1]) / 2)
    ray = np.isfinite(umap.stddev_px)
    r = r / max(float(r[ray].max()) if ray.any() else 1.0, 1e-9)
    out = {}
    for name, lo, hi in RINGS:
        ring = ray & (r >= lo) & (r < hi)
        inside, outside = umap.stddev_px[ring & covered], umap.stddev_px[ring & ~covered]
        out[name] = {"covered_px": float(np.median(inside)) if inside.size else float("nan"),
                     "extrapolated_px": float(np.median(outside)) if outside.size else float("nan"),
                     "covered_fraction": float(inside.size / ring.sum()) if ring.any() else float("nan")}
    return out


def neighbour_noise_px(result: CalibrationResult) -> Optional[float]:
    """The corner noise per axis estimated from the residual differences of
    neighbouring inlier corners of one frame (board points at the board's
    smallest spacing): a smooth error of the model or the poses is nearly
    the same at two neighbours and cancels, independent noise does not, so
    ``mean |r_i - r_j|^2 = 4 sigma^2`` (2 axes, 2 corners). None with no
    neighbouring pair. Correlated detection errors of neighbours make it an
    underestimate."""
    pts = result.board.points
    if pts.shape[0] < 2:
        return None
    d = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
    spacing = float(np.min(d[d > 0]))
    i, j = np.nonzero(np.triu(d <= spacing * 1.01, k=1))
    neighbour = np.full((pts.shape[0], pts.shape[0]), False)
    neighbour[i, j] = True
    by_frame: Dict[str, Dict[int, np.ndarray]] = {}
    for name, pid, _, _, du, dv, status in result.residuals:
        if status == "inlier":
            by_frame.setdefault(name, {})[int(pid)] = np.array([du, dv])
    sq = []
    for res in by_frame.values():
        ids = np.array(sorted(res))
        if ids.size < 2:
            continue
        a, b = np.nonzero(neighbour[np.ix_(ids, ids)])
        sq += [float(np.sum((res[ids[x]] - res[ids[y]]) ** 2)) for x, y in zip(a, b)]
    return float(np.sqrt(np.mean(sq) / 4)) if sq else None


def misfit(result: CalibrationResult, noise_px: Optional[float]) -> Tuple[Optional[str], Optional[str]]:
    """``(evidence, advice)`` of model misfit (module text), ``(None, None)`` where there is none."""
    cv = result.cross_validation
    row = next((r for r in (cv or {}).get("models", []) if r["model"] == result.camera.model and "pairs" in r), None)
    ratios = [] if row is None else [p["covered"]["ratio"] for p in row["pairs"] if p["covered"]["ratio"] is not None]
    if ratios and float(np.median(ratios)) > MISFIT_RATIO:
        mine = median_covered_px(row)
        evidence = (f"the cross-validation groups differ by a median {mine:.2f} px over the covered region, "
                    f"{float(np.median(ratios)):.1f} times their combined uncertainty (noise alone: 1 or less)")
        best = cv.get("best")
        if sum("pairs" in r for r in cv["models"]) < 2:
            return evidence, ("use a more flexible model: run with --cross-validate --compare ucm,eucm,ucmd,ds,kb4 "
                              "to see which differs least between the groups, or --model eucm_spline (EUCM with a "
                              "correction field, docs/calibration.md)")
        if best is not None and best["model"] != result.camera.model:
            return evidence, (f"use a more flexible model: of those cross-validated, {best['model']} differs least "
                              f"between the groups ({best['median_covered_px']:.2f} px against {mine:.2f} px for "
                              f"{result.camera.model}); calibrate with --model {best['model']}")
        return evidence, (f"{result.camera.model} already differs least of the models cross-validated: a more "
                          "flexible model than these (or a board that is not flat) is needed for the uncertainty "
                          "to describe the error")
    if noise_px is None or not noise_px > 0:
        return None, None
    per_axis = result.rms_px / np.sqrt(2)
    if per_axis <= NOISE_RATIO * noise_px:
        return None, None
    return (f"the residuals ({per_axis:.3f} px per axis) are {per_axis / noise_px:.1f} times the corner noise "
            f"estimated from neighbouring corners ({noise_px:.3f} px): they carry a smooth error the model does "
            "not fit"), ("use a more flexible model: run with --cross-validate --compare ucm,eucm,ucmd,ds,kb4 to see "
                         "which differs least between two halves of the frames")


def assess(result: CalibrationResult, columns: int = 48) -> Assessment:
    """The verdict of ``result`` with its reasons and advice (module text)."""
    size = result.camera.size
    names = [n for row in REGIONS for n in row]
    counts = dict.fromkeys(names, 0)
    for name in region_of(inlier_corners(result), size):
        counts[name] += 1
    reasons: List[str] = []
    advice: List[str] = []
    level = 0

    def worse(to: int) -> None:
        nonlocal level
        level = max(level, to)

    joint, umap, message = None, None, "ok"
    try:
        joint = joint_covariance(result)
        umap = uncertainty_map(result, None, columns, joint=joint)
    except CalibrationError as e:
        message = str(e)
    region_sd = dict.fromkeys(names, float("nan"))
    if umap is not None:
        uu, vv = np.meshgrid(umap.u, umap.v)
        where = np.array(region_of(np.stack([uu.ravel(), vv.ravel()], -1), size))
        sd = umap.stddev_px.ravel()
        for name in names:
            mine = sd[(where == name) & np.isfinite(sd)]
            if mine.size:
                region_sd[name] = float(np.median(mine))
    if result.rms_px > WARN_RMS_PX:
        worse(2)
        reasons.append(f"the RMS error {result.rms_px:.3f} px is above {WARN_RMS_PX:g} px: the model does not fit "
                       "the lens or the corners are poor")
        advice.append("compare models (--compare ucm,eucm,ds,kb4) and look at the residual vectors below: a "
                      "pattern that follows the radius is the model, scattered vectors are the corners")
    else:
        reasons.append(f"the RMS error is {result.rms_px:.3f} px (sigma {result.sigma_px[0]:.3f}, "
                       f"{result.sigma_px[1]:.3f} px per axis), within what good corners give (0.1-0.5 px)")
    empty = [n for n in names if counts[n] == 0]
    if empty:
        worse(2)
        reasons.append("no corners in the " + ", ".join(empty) + " region" + ("s" if len(empty) > 1 else "")
                       + " of the image: the model is extrapolated there")
        advice.append("add views with the board in the " + ", ".join(empty) + " of the image")
    if umap is None:
        worse(2)
        reasons.append(f"no projection uncertainty: {message}")
    else:
        worst = max((n for n in names if np.isfinite(region_sd[n])), key=lambda n: region_sd[n])
        finite = umap.stddev_px[np.isfinite(umap.stddev_px)]
        reasons.append(f"projection uncertainty at infinity: median {np.median(finite):.3f} px over the image, "
                       f"worst region {worst} {region_sd[worst]:.3f} px, from corner noise of {umap.sigma_px:.3f} px "
                       "alone (a lower bound: the model's own error is not in it)")
        for name in names:
            if region_sd[name] > UNCERTAIN_PX:
                worse(1)
                advice.append(f"uncertainty at the {name} of the image is {region_sd[name]:.2f} px: "
                              "add views with the board there")
        if level == 0 and not advice:
            advice.append("nothing to add: every region of the image is constrained below "
                          f"{UNCERTAIN_PX:g} px")
    covered, rings = None, None
    if umap is not None:
        covered = covered_mask(umap.u, umap.v, [inlier_corners(result)])
        rings = ring_uncertainty(umap, covered)
        if not covered.all():
            reasons.append(f"{100 * (1 - covered[np.isfinite(umap.stddev_px)].mean()):.0f} % of the image with a "
                           f"ray is farther than {COVERED_PX:g} px from every corner used: the model is extrapolated "
                           "there, and its uncertainty only says how far noise moves the extrapolation")
    noise = neighbour_noise_px(result)
    evidence, remedy = misfit(result, noise)
    if evidence is not None:
        worse(1)
        reasons.append(f"model misfit: {evidence}; the projection uncertainty is a lower bound dominated by model "
                       "error, not the error itself")
        advice.append(remedy)
        advice[:] = [a for a in advice if not a.startswith("nothing to add")]
    rejected = sum(f.status != "used" for f in result.frames)
    fraction = rejected / max(len(result.frames), 1)
    reasons.append(f"{result.frames_used} of {result.frames_total} frames used, {rejected} rejected, "
                   f"{result.corners_used} corners, {result.outliers['corners']} outlier corners")
    for warning in result.warnings:
        worse(1)
        reasons.append("warning: " + warning)
    return Assessment(verdict=(GOOD, CARE, POOR)[level], reasons=reasons, advice=advice, region_corners=counts,
                      region_uncertainty_px=region_sd, joint=joint, umap=umap, uncertainty_message=message,
                      rejected_fraction=fraction, covered=covered, ring_uncertainty=rings, noise_px=noise,
                      misfit=evidence)
