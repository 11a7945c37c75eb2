"""The calibration pipeline: images or corner files in, a camera out.

1. Corners: detected in the images (:mod:`conica.calib.extract`, cached) or
   read from corner files (:mod:`conica.calib.corners_io`). A frame that
   repeats another's corners exactly (a copy of an image, a corner file
   named twice) is one view: the first is kept, the others are named in a
   warning and in ``skipped``.
2. The seed, once per set of frames (:class:`Seeds`): the EUCM initial
   approximation with no user guess (:mod:`conica.calib.initial`), then the
   robust EUCM fit jointly with all poses (:func:`conica.calib.fit.robust_fit`,
   the C++ solver's outlier rounds, frame rejection, final solve and
   covariance). The EUCM calibration is the seed itself; a cross-validation
   fold's seed starts from the seed of all frames.
3. Another model starts from the seed: its parameters fitted to the solved
   EUCM over the angles the board covered, the seed's poses and inliers, and
   is solved the same way.
4. With ``compare``, every model of the list on the same frames and
   corners, with a cross-validated error (:mod:`conica.calib.compare`),
   sharing the seeds. With ``model="auto"``, the models are compared first
   (every closed-form model, or the ``compare`` list) and the one with the
   lowest cross-validated error is calibrated
   (:func:`conica.calib.compare.choose_model`, which says why).
5. With ``cross_validate``, the used frames' contiguous halves (or the
   groups of a group file) calibrated each by itself with every model of
   step 4 (the calibrated one alone without ``compare``), and every pair's
   projection difference against the combined uncertainty
   (:mod:`conica.calib.cross_validation`, ``result.cross_validation``). By
   default (``AUTOMATIC``) the halves for the calibrated model alone, where
   it is closed-form and at least ``AUTOMATIC_MIN_FRAMES`` frames were
   used: the report's check that the uncertainty describes the error.
6. Results: the camera, the standard deviations of its parameters, the
   residual statistics (Table I), per-frame errors; written to a folder as
   one transaction by :func:`conica.calib.output.write_results` when ``out``
   is given.

What makes a calibration impossible (no corners, fewer than 3 usable
frames, a solve that does not converge, a result no camera could have)
raises :class:`~conica.errors.CalibrationError`, and bad inputs (a corner
outside the image) :class:`~conica.errors.InputError`, before anything is
written; a result that may be right but is suspect carries warnings,
logged and written with it (:mod:`conica.calib.sanity`).
"""

from __future__ import annotations

import os
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ..bow import target_can_bow
from ..covered import covered_mask
from ..diff import diff_grid, diff_statistics, projection_diff
from ..errors import CalibrationError, InputError
from ..models import CLOSED_FORM_MODELS, MODELS, CameraModel, model_class
from ..tag_boards import AprilGrid, Charuco
from ..targets import Checkerboard
from .board_check import check_target
from .compare import DEFAULT_FOLDS, choose_model, compare_models
from .corners_io import CORNER_SUFFIXES, read_corner_files
from .cross_validation import AUTOMATIC, AUTOMATIC_MIN_FRAMES, HALVES, Group, cross_validation_doc, halves, read_groups
from .extract import extract_corners, warn_to_stderr
from .fit import STATUS_NAMES, Fit, least_squares
from .images import list_inputs
from .initial import fit_model
from .observations import Observations
from .output import check_output, write_results
from .refine import refine_with_model
from .result import CalibrationResult, FrameReport, residual_statistics, standard_deviations
from .sanity import check_board_layout, check_corners_inside, result_warnings
from .seeds import Fixed, Seeds, fixed_parameters, model_fit

__all__ = ["calibrate", "calibrate_observations", "load_observations", "MIN_FRAMES", "AUTO"]

MIN_FRAMES = 3
#: Grid columns of the bow's effect on the projection (conica.diff's default).
DIFF_COLUMNS = 64
#: The model name that asks for the model with the lowest cross-validated error.
AUTO = "auto"
PathLike = Union[str, os.PathLike]


def load_observations(inputs: Sequence[PathLike], board: Optional[Checkerboard] = None, *,
                      dsc: Optional[PathLike] = None, jobs: Optional[int] = None, quiet: bool = False,
                      use_cache: bool = True, log: Callable[[str], None] = warn_to_stderr) -> Observations:
    """The corners of ``inputs``: images and folders of images (``board``
    needed), or corner files (all ``.json`` or all ``.orpc``)."""
    try:
        files = list_inputs(inputs)
    except FileNotFoundError as e:
        raise InputError(str(e)) from None
    if not files:
        raise InputError("no image or corner files in " + ", ".join(map(str, inputs)))
    corner_files = [f for f in files if f.suffix.lower() in CORNER_SUFFIXES]
    if corner_files:
        if len(corner_files) != len(files):
            other = next(f for f in files if f not in corner_files)
            raise InputError(f"give either images or corner files, not both ({corner_files[0]} is a corner file, "
                             f"{other} is not)")
        obs = read_corner_files(corner_files, dsc=dsc)
        if board is not None and board != obs.board:
            log(f"the corner files' board ({obs.board.name}) is used, not the one given")
        return _usable(obs, log)
    if board is None:
        raise InputError(f"{files[0]} is an image: images need the board's columns, rows and square size")
    check_target(files, board, log)
    return _usable(extract_corners(files, board, jobs=jobs, quiet=quiet, use_cache=use_cache, log=log), log)


def _usable(obs: Observations, log: Callable[[str], None]) -> Observations:
    """``obs`` with every view once (step 1 of the module text); ``obs``
    itself when it needs no change. Raises InputError for a corner outside the image."""
    check_corners_inside(obs)
    check_board_layout(obs)
    obs, copies = obs.without_copies()
    if copies:
        log(f"{len(copies)} frames repeat another frame's corners exactly and are counted once: "
            + ", ".join(f"{c} (as {o})" for c, o in copies))
    return obs


def calibrate_observations(obs: Observations, model: str = "eucm", *, fixed: Fixed = None,
                           seeds: Optional[Seeds] = None, bow: bool = True,
                           log: Callable[[str], None] = warn_to_stderr) -> CalibrationResult:
    """Calibrates ``model`` from corner observations (steps 1-3 of the
    module text). ``seeds`` shares the EUCM fits with other calls on the same
    ``obs``; ``bow`` solves the board's bow (each board's on a multi-board
    target, :mod:`conica.bow`)."""
    model_class(model)
    fixed_names = fixed_parameters(model, fixed, model)
    obs = _usable(obs, log)
    frames_total = len(obs.frames) + len(obs.no_board)
    if len(obs.frames) < MIN_FRAMES:
        raise CalibrationError(f"only {len(obs.frames)} of {frames_total} frames have corners; "
                               f"a calibration needs at least {MIN_FRAMES}"
                               + (f" (no board found in: {', '.join(obs.no_board)})" if obs.no_board else "")
                               + (f" (skipped: {_first(obs.skipped)})" if obs.skipped else ""))
    fixed_eucm = fixed_parameters("eucm", fixed, model)
    if seeds is None or seeds.obs is not obs or seeds.fixed_eucm != fixed_eucm or \
            seeds.bow != (bow and target_can_bow(obs.board)):
        seeds = Seeds(obs, fixed_eucm, bow=bow)
    fit = model_fit(model, seeds, range(len(obs.frames)), fixed_names)
    result = _result(obs, model, fit, fixed_names, frames_total)
    seed = seeds.get(range(len(obs.frames)))
    result.bow_held, result.boards_held = seed.bow_held, dict(seed.boards_held)
    if fit.bow is not None:
        result.bow_effect = _bow_effect(fit, obs, fixed_names + tuple(fit.held))
    if model not in CLOSED_FORM_MODELS:
        result.closed_form, result.closed_form_difference = _closed_form(fit, obs)
    result.warnings = result_warnings(result)
    for warning in result.warnings:
        log(warning)
    return result


def _bow_effect(fit: Fit, obs: Observations, fixed: Tuple[str, ...]) -> Optional[Dict[str, float]]:
    """How far the bow moves the projection: ``fit``'s camera against the
    camera solved on the same corners with a flat board, at infinity after
    the best rotation, over the covered region (:mod:`conica.covered`;
    :func:`conica.diff.projection_diff`): median, 95th percentile, the
    rotation and the covered pixels of the grid. None where the flat board's
    solve fails."""
    try:
        flat = least_squares(fit.camera, fit.poses, obs, fit.status == 0, fit, fixed=fixed)
        return _covered_difference(flat.camera, fit, obs)
    except ValueError:  # InputError or a corner that does not project from the start
        return None


def _covered_difference(camera: CameraModel, fit: Fit, obs: Observations) -> Dict[str, float]:
    """How far ``camera`` projects from ``fit``'s camera at infinity after the
    best rotation, over the region ``fit``'s inlier corners cover
    (:mod:`conica.covered`; :func:`conica.diff.projection_diff`): median,
    95th percentile, the rotation and the covered pixels of the grid."""
    covered = covered_mask(*diff_grid(obs.image_size, DIFF_COLUMNS), [obs.flat()[2][fit.status == 0]])
    d = projection_diff(camera, fit.camera, DIFF_COLUMNS, fit_on=covered)
    stats = diff_statistics(d, covered)
    return {"median_px": stats["median_px"], "p95_px": stats["p95_px"], "rotation_deg": d.rotation_deg,
            "covered_pixels": stats["pixels"]}


def _closed_form(fit: Fit, obs: Observations) -> Tuple[Optional[CameraModel], Optional[Dict[str, float]]]:
    """The EUCM camera fitted to ``fit``'s camera over the field its inlier
    corners cover (:func:`~conica.calib.initial.fit_model`), and how far the
    two project apart (:func:`_covered_difference`); (None, None) where the fit fails."""
    rays, ok = fit.camera.unproject(obs.flat()[2][fit.status == 0])
    if not ok.any():
        return None, None
    angle = float(np.arccos(np.clip(rays[ok, 2], -1.0, 1.0)).max())
    try:
        eucm = fit_model("eucm", fit.camera, angle)
        return eucm, _covered_difference(eucm, fit, obs)
    except ValueError:  # the fit left EUCM's domain, or no covered pixel projects
        return None, None


def _first(skipped: Dict[str, str], count: int = 3) -> str:
    """The first ``count`` skipped inputs and why, for a message."""
    items = [f"{name}: {why}" for name, why in list(skipped.items())[:count]]
    return "; ".join(items) + (f"; and {len(skipped) - count} more" if len(skipped) > count else "")


def _result(obs: Observations, model: str, fit: Fit, fixed: Tuple[str, ...], frames_total: int) -> CalibrationResult:
    names = MODELS[model].param_names
    stddev = standard_deviations(fit.covariance, names)
    frame_index, point_index, uv = obs.flat()
    status = np.asarray(STATUS_NAMES, dtype=object)[fit.status]
    inlier = fit.status == 0
    used = fit.frames_used
    sq = np.sum(fit.residuals ** 2, axis=1)
    frames: List[FrameReport] = []
    for k, frame in enumerate(obs.frames):
        mine = frame_index == k
        if used[k]:
            n_in = int((mine & inlier).sum())
            rms = float(np.sqrt(np.mean(sq[mine & inlier])))
            frames.append(FrameReport(frame.name, frame.ids.size, n_in, rms, "used"))
        else:
            why = fit.frame_rejected[k] or "no initial pose could be fitted to its corners"
            frames.append(FrameReport(frame.name, frame.ids.size, 0, float("nan"), why))
    names_of = [f.name for f in obs.frames]
    rows = [(names_of[frame_index[m]], int(point_index[m]), float(uv[m, 0]), float(uv[m, 1]),
             float(fit.residuals[m, 0]), float(fit.residuals[m, 1]), status[m]) for m in range(uv.shape[0])]
    r = fit.residuals[inlier]
    rms_px, sigma_px = residual_statistics(r)
    rejected = {f.name: f.status for f in frames if f.status != "used"}
    return CalibrationResult(
        camera=fit.camera, stddev=stddev,
        rms_px=rms_px, sigma_px=sigma_px,
        frames=frames, frames_used=int(used.sum()), frames_total=frames_total,
        corners_used=int(r.shape[0]),
        outliers={"corners": int((used[frame_index] & ~inlier).sum()), "frames": len(rejected),
                  "threshold_px": fit.threshold_px, "rejected_frames": rejected},
        solve_s=fit.solve_s, board=obs.board,
        poses={obs.frames[k].name: fit.poses[k] for k in range(len(obs.frames)) if used[k]},
        residuals=rows, skipped=dict(obs.skipped), fixed=fixed + tuple(fit.held), held=dict(fit.held),
        iterations=fit.iterations, message=fit.message, covariance=fit.covariance,
        covariance_message=fit.covariance_message, bow=fit.bow, bow_covariance=fit.bow_covariance)


def _cross_validate(obs: Observations, result: CalibrationResult, groups: Optional[List[Group]],
                    models: Sequence[str], fixed: Fixed, calibrated: str, split: str, bow: bool) -> dict:
    """Step 5 of the module text: ``groups`` (None: the halves of the frames ``result`` used)."""
    groups = halves(result, MIN_FRAMES) if groups is None else groups
    held = {m: fixed_parameters(m, fixed, calibrated) for m in {*models, "eucm"}}
    fits: Dict[str, list] = {m: [] for m in models}
    for group in groups:
        part = obs.subset(group.frames)
        seeds = Seeds(part, held["eucm"], bow=bow)
        for m in models:
            try:
                fits[m].append(calibrate_observations(part, m, fixed=held, seeds=seeds, bow=bow,
                                                      log=lambda message: None))
            except CalibrationError as e:
                fits[m].append(e)
    return cross_validation_doc(groups, obs, split, fits)


def _refinement_pass(obs: Observations, refine: Optional[bool], fixed: Fixed, bow: bool,
                     log: Callable[[str], None]) -> Tuple[Observations, List[Dict[str, int]]]:
    """``obs`` with the refinement pass's corners and the corners per pass
    (``calibrate``'s ``refine``); ``obs`` and no passes when it does not run."""
    automatic = refine is None
    if automatic:
        refine = isinstance(obs.board, (AprilGrid, Charuco))
    if not refine:
        return obs, []
    try:
        first = calibrate_observations(obs, "eucm", fixed=fixed if isinstance(fixed, Mapping) else None, bow=bow,
                                       log=lambda message: None)
    except CalibrationError as e:
        if not automatic:
            raise
        log(f"refinement pass skipped: the first EUCM calibration failed ({e})")
        return obs, []
    refinement = refine_with_model(obs, first, log)
    refined = refinement.observations
    return refined, [{"pass": 1, "corners": refinement.found},
                     {"pass": 2, "corners": refined.num_corners, "added": refinement.added}]


def calibrate(inputs: Union[Observations, Sequence[PathLike]], board: Optional[Checkerboard] = None,
              model: str = "eucm", out: Optional[PathLike] = None, force: bool = False, *,
              compare: Sequence[str] = (), folds: Optional[int] = None, fixed: Fixed = None,
              dsc: Optional[PathLike] = None, jobs: Optional[int] = None, quiet: bool = False,
              use_cache: bool = True, refine: Optional[bool] = None, bow: bool = True,
              cross_validate: Optional[PathLike] = AUTOMATIC,
              log: Callable[[str], None] = warn_to_stderr) -> CalibrationResult:
    """Calibrates ``model`` from images, folders of images or corner files.

    Parameters
    ----------
    inputs : paths, or :class:`~conica.calib.observations.Observations`
    board : the checkerboard in the images (not needed for corner files)
    model : a registered model name (``conica.MODELS``), or ``"auto"``: the
        model of ``compare`` (default: every closed-form model,
        ``conica.CLOSED_FORM_MODELS``) with the lowest
        cross-validated error (``result.choice`` says why)
    out : folder for camera.yaml, residuals.csv, corners.json (and
        comparison.json), written together as one transaction; an existing
        result folder is replaced only with ``force``
    compare : models to fit on the same corners as well, side by side with a
        cross-validated error (``result.comparison``, one row per model)
    folds : cross-validation folds for ``compare`` (default 5)
    fixed : parameter names held at their initial value, for ``model`` (for
        every compared model with ``"auto"``), or a mapping of model name to
        names for any model (default: each model's default_fixed); applied
        to the comparison too
    dsc : the BabelCalib target file for ``.orpc`` inputs (default: found beside them)
    jobs, quiet, use_cache : detection threads, no progress bar, detection cache
    refine : after a first EUCM calibration, add the corners the camera
        predicts and the image confirms (:mod:`conica.calib.refine`), then
        calibrate from all of them; ``result.passes`` has the counts. None
        (the default): for AprilGrid and ChArUco targets, whose detector
        leaves the tags it cannot decode near a fisheye's rim, and skipped
        with a message when the first calibration fails
    bow : solve the board's out-of-plane bow (each board's, on a multi-board
        target) with everything else, where the views determine it (:mod:`conica.bow`; ``result.bow``,
        ``result.bow_effect``); False: the board is taken as flat
    cross_validate : ``"halves"``, a group file, ``"auto"`` (the default) or
        None (module text, step 5): ``result.cross_validation``, written as
        cross_validation.json
    """
    auto = model == AUTO
    candidates = list(compare or CLOSED_FORM_MODELS) if auto else [model, *compare]
    for name in candidates:
        model_class(name)
    if auto and fixed is not None and not isinstance(fixed, Mapping):
        fixed = {name: list(fixed) for name in candidates}
    for name in set(candidates):
        fixed_parameters(name, fixed, model)
    group_file = cross_validate is not None and str(cross_validate) not in (HALVES, AUTOMATIC)
    given = ([] if isinstance(inputs, Observations) else list(inputs)) + ([cross_validate] if group_file else [])
    if out is not None:
        check_output(out, force, inputs=given)
    obs = _usable(inputs, log) if isinstance(inputs, Observations) else load_observations(
        inputs, board, dsc=dsc, jobs=jobs, quiet=quiet, use_cache=use_cache, log=log)
    groups = None
    if group_file:
        groups = read_groups(cross_validate, obs, MIN_FRAMES)
    obs, passes = _refinement_pass(obs, refine, fixed, bow, log)
    fixed_eucm = fixed_parameters("eucm", fixed, model)
    seeds = Seeds(obs, fixed_eucm, bow=bow)
    folds = DEFAULT_FOLDS if folds is None else folds
    if auto:
        rows = compare_models(obs, candidates, folds=folds, fixed=fixed, seeds=seeds)
        choice = choose_model(rows)
        result = calibrate_observations(obs, choice["model"], fixed=fixed, seeds=seeds, bow=bow, log=log)
        result.comparison, result.choice = rows, choice
    else:
        result = calibrate_observations(obs, model, fixed=fixed, seeds=seeds, bow=bow, log=log)
        if compare:
            result.comparison = compare_models(obs, compare, folds=folds, fixed=fixed, calibrated=model,
                                               seeds=seeds)
    result.passes = passes
    models = list(dict.fromkeys([result.camera.model, *(candidates if auto else compare)]))
    if str(cross_validate) == AUTOMATIC:
        cheap = result.camera.model in CLOSED_FORM_MODELS and result.frames_used >= AUTOMATIC_MIN_FRAMES
        cross_validate, models = (HALVES if cheap else None), [result.camera.model]
    if cross_validate is not None:
        split = HALVES if groups is None else f"groups of {cross_validate}"
        result.cross_validation = _cross_validate(obs, result, groups, models, fixed, result.camera.model, split, bow)
    if out is not None:
        write_results(result, obs, out, force=force, inputs=given)
    return result
