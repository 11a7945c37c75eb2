"""The calibration pipeline: images or corner files in, a camera out.

1. Corners: detected in the images (:mod:`conica.calib.extract`, cached) or
   read from corner files (:mod:`conica.calib.corners_io`).
2. The EUCM initial approximation with no user guess (:mod:`conica.calib.initial`).
3. EUCM solved jointly with all poses, outliers rejected in rounds
   (:mod:`conica.calib.robust`).
4. For another model: its parameters fitted to the solved EUCM over the
   angles the board covered, then solved the same way from EUCM's poses.
5. Results: the camera, the standard deviations of its parameters, the
   residual statistics (Table I), per-frame errors; written to a folder by
   :func:`conica.calib.output.write_results` when ``out`` is given.

Everything that makes a calibration impossible (no corners, fewer than 3
usable frames, a solve that does not converge) raises
:class:`conica.errors.InputError` before anything is written.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Union

import numpy as np

from ..errors import InputError
from ..models import MODELS
from ..targets import Checkerboard
from .corners_io import CORNER_SUFFIXES, CornerFileError, read_corner_files
from .extract import extract_corners, warn_to_stderr
from .images import list_inputs
from .initial import fit_model, initial_eucm, max_observed_angle
from .observations import Observations
from .result import CalibrationResult, FrameReport
from .robust import MIN_FRAME_CORNERS, RobustFit, frame_residuals, robust_solve

__all__ = ["calibrate", "calibrate_observations", "load_observations", "DEFAULT_FIXED"]

#: Parameters held fixed unless the caller says otherwise: the pinhole's
#: rational terms k4..k6, as OpenCV's calibrateCamera without
#: CALIB_RATIONAL_MODEL (over a normal lens they are not observable).
DEFAULT_FIXED: Dict[str, tuple] = {"pinhole": ("k4", "k5", "k6")}
MIN_FRAMES = 3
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
            raise InputError("give either images or corner files, not both "
                               f"({corner_files[0]} is a corner file, {next(f for f in files if f not in corner_files)} is not)")
        try:
            obs = read_corner_files(corner_files, dsc=dsc)
        except CornerFileError as e:
            raise InputError(str(e)) from None
        if board is not None and board != obs.board:
            log(f"the corner files' board {obs.board.cols}x{obs.board.rows} ({obs.board.square} m) "
                "is used, not the one given")
        return obs
    if board is None:
        raise InputError("images need a board: give --cols, --rows and --square")
    return extract_corners(files, board, jobs=jobs, quiet=quiet, use_cache=use_cache, log=log)


def _fixed_for(model: str, fixed: Optional[Sequence[str]]) -> tuple:
    names = tuple(DEFAULT_FIXED.get(model, ())) if fixed is None else tuple(fixed)
    unknown = [n for n in names if n not in MODELS[model].param_names]
    if unknown:
        raise InputError(f"cannot fix {', '.join(unknown)}: not parameters of {model} "
                           f"({' '.join(MODELS[model].param_names)})")
    return names


def _fit(model: str, obs: Observations, fixed: tuple, threads: int) -> RobustFit:
    """The fit of ``model`` on ``obs`` (steps 2-4 of the module text)."""
    init = initial_eucm(obs)
    eucm = robust_solve(init.camera, init.poses, obs, fixed=fixed if model == "eucm" else (), threads=threads)
    if model == "eucm":
        return eucm
    angle = max_observed_angle(eucm.solution.camera, obs) or np.pi / 2
    start = fit_model(model, eucm.solution.camera, angle, fixed=fixed)
    poses = eucm.poses
    inliers = []
    for k, frame in enumerate(obs.frames):
        ok = eucm.inliers[k] & eucm.frames_used[k]
        if eucm.frames_used[k]:
            ok = ok & np.isfinite(frame_residuals(start, poses[k], frame, obs.board.points)).all(axis=1)
        inliers.append(ok)
    poses = np.where(np.array([m.sum() >= MIN_FRAME_CORNERS for m in inliers])[:, None], poses, np.nan)
    fit = robust_solve(start, poses, obs, fixed=fixed, inliers=inliers, threads=threads)
    fit.rejected_frames = {**eucm.rejected_frames, **fit.rejected_frames}
    return fit


def calibrate_observations(obs: Observations, model: str = "eucm", *, fixed: Optional[Sequence[str]] = None,
                           threads: int = 2) -> CalibrationResult:
    """Calibrates ``model`` from corner observations (steps 2-5 of the module text)."""
    if model not in MODELS:
        raise InputError(f"unknown camera model '{model}' (known: {', '.join(MODELS)})")
    fixed_names = _fixed_for(model, fixed)
    frames_total = len(obs.frames) + len(obs.no_board)
    if len(obs.frames) < MIN_FRAMES:
        raise InputError(f"only {len(obs.frames)} of {frames_total} frames have corners; "
                           f"a calibration needs at least {MIN_FRAMES}"
                           + (f" (no board found in: {', '.join(obs.no_board)})" if obs.no_board else ""))
    try:
        fit = _fit(model, obs, fixed_names, threads)
    except ValueError as e:  # the solver's or a model's refusal of the data
        raise InputError(f"the {model} calibration failed: {e}") from None
    sol = fit.solution
    if not sol.converged:
        raise InputError(f"the {model} solve did not converge after {sol.iterations} iterations "
                           f"({sol.message}); no camera written")
    return _result(obs, model, fit, fixed_names, frames_total)


def _result(obs: Observations, model: str, fit: RobustFit, fixed: tuple, frames_total: int) -> CalibrationResult:
    sol = fit.solution
    names = MODELS[model].param_names
    if sol.covariance is not None:
        stddev = {n: float(np.sqrt(max(sol.covariance[i, i], 0.0))) for i, n in enumerate(names)}
    else:
        stddev = {}
    frames: List[FrameReport] = []
    rows: List[tuple] = []
    used_res = []
    outlier_corners = 0
    for k, frame in enumerate(obs.frames):
        res, inl = fit.residuals[k], fit.inliers[k]
        if fit.frames_used[k]:
            used_res.append(res[inl])
            outlier_corners += int((~inl).sum())
            rms = float(np.sqrt(np.mean(np.sum(res[inl] ** 2, axis=1))))
            frames.append(FrameReport(frame.name, frame.ids.size, int(inl.sum()), rms, "used"))
        else:
            why = fit.rejected_frames.get(frame.name, "no initial pose could be fitted to its corners")
            frames.append(FrameReport(frame.name, frame.ids.size, 0, float("nan"), why))
        for j in range(frame.ids.size):
            if not fit.frames_used[k]:
                status = "frame-rejected"
            elif inl[j]:
                status = "inlier"
            else:
                status = "outlier" if np.isfinite(res[j]).all() else "invalid"
            rows.append((frame.name, int(frame.ids[j]), float(frame.corners_px[j, 0]), float(frame.corners_px[j, 1]),
                         float(res[j, 0]), float(res[j, 1]), status))
    r = np.concatenate(used_res)
    rejected = {f.name: f.status for f in frames if f.status != "used"}
    return CalibrationResult(
        camera=sol.camera, stddev=stddev,
        rms_px=float(np.sqrt(np.mean(np.sum(r ** 2, axis=1)))),
        sigma_px=(float(np.std(r[:, 0])), float(np.std(r[:, 1]))),
        frames=frames, frames_used=int(fit.frames_used.sum()), frames_total=frames_total,
        corners_used=int(r.shape[0]),
        outliers={"corners": outlier_corners, "frames": len(rejected), "threshold_px": float(fit.threshold_px),
                  "rejected_frames": rejected},
        solve_s=float(fit.solve_s), board=obs.board,
        poses={obs.frames[k].name: fit.poses[k] for k in range(len(obs.frames)) if fit.frames_used[k]},
        residuals=rows, skipped=dict(obs.skipped), fixed=fixed, iterations=sol.iterations, message=sol.message,
        covariance=sol.covariance)


def calibrate(inputs: Union[Observations, Sequence[PathLike]], board: Optional[Checkerboard] = None,
              model: str = "eucm", out: Optional[PathLike] = None, force: bool = False, *,
              fixed: Optional[Sequence[str]] = None, dsc: Optional[PathLike] = None, jobs: Optional[int] = None,
              quiet: bool = False, use_cache: bool = True,
              log: Callable[[str], None] = warn_to_stderr) -> CalibrationResult:
    """Calibrates ``model`` from images, folders of images or corner files.

    Parameters
    ----------
    inputs : paths, or :class:`~conica.calib.observations.Observations`
    board : the checkerboard in the images (not needed for corner files)
    model : a registered model name (``conica.MODELS``)
    out : folder for camera.yaml, residuals.csv and corners.json; an
        existing camera.yaml there is kept unless ``force``
    fixed : parameter names held at their initial value (default: DEFAULT_FIXED)
    dsc : the BabelCalib target file for ``.orpc`` inputs (default: found beside them)
    jobs, quiet, use_cache : detection threads, no progress bar, detection cache
    """
    if out is not None and (Path(out) / "camera.yaml").exists() and not force:
        raise InputError(f"{Path(out) / 'camera.yaml'} exists; use --force to overwrite it")
    if model not in MODELS:
        raise InputError(f"unknown camera model '{model}' (known: {', '.join(MODELS)})")
    obs = inputs if isinstance(inputs, Observations) else load_observations(
        inputs, board, dsc=dsc, jobs=jobs, quiet=quiet, use_cache=use_cache, log=log)
    result = calibrate_observations(obs, model, fixed=fixed)
    if out is not None:
        from .output import write_results

        write_results(result, obs, out, force=force)
    return result
