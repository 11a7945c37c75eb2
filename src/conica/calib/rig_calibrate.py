"""Calibrating a camera rig: every camera's intrinsics and where it sits, in one solve.

1. Each camera's corners (:func:`~conica.calib.calibrate.load_observations`)
   and its own calibration (:func:`~conica.calib.calibrate.calibrate_observations`,
   any model per camera): its camera and its board poses.
2. The frames (:mod:`conica.calib.matching`): which images were taken
   together. A frame is one pose of the target in the rig frame.
3. The start of the extrinsics: for every pair of cameras that saw the
   board in the same frames, ``T_ci_cj = T_ci_board * T_cj_board^-1`` averaged
   over those frames (the chordal mean of the rotations, the median of the
   translations); cameras that never see it together are chained through
   others (breadth first from camera 0, the rig frame, over the pairs with the
   most shared frames).
4. One robust fit of eq. 52 over every camera, frame and corner
   (:func:`conica._core.robust_fit`, ``RigCornerCost`` for cameras past 0):
   the intrinsics, ``T_cam_rig``, the target poses and the board's bow
   (:mod:`conica.bow`, where every camera alone determined it, from
   their mean) together, with the outlier rounds and frame rejection of a
   single camera.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from .. import _core
from ..errors import CalibrationError, InputError
from ..rig import IDENTITY_POSE, Rig
from ..targets import Checkerboard
from ..transforms import (
    POSE_SIZE,
    compose,
    inverse,
    nearest_rotation,
    quaternion_from_rotation,
    rotation_from_quaternion,
)
from .calibrate import calibrate_observations, load_observations
from .fit import STATUS_NAMES, bow_arguments, solved_bow
from .matching import FrameMatch, frames_from_list, match_frames, read_frame_list
from .observations import Observations
from .result import CalibrationResult, residual_statistics, standard_deviations
from .rig_output import check_rig_output, write_rig_results
from .rig_result import RigCameraReport, RigResult
from .seeds import Fixed, fixed_parameters

__all__ = ["calibrate_rig", "calibrate_rig_observations", "start_extrinsics"]

PathLike = Union[str, os.PathLike]


def _mean_pose(poses: Sequence[np.ndarray]) -> np.ndarray:
    """The chordal L2 mean of the rotations (the nearest rotation to their sum) and the median translation."""
    R = nearest_rotation(sum(rotation_from_quaternion(p[:4]) for p in poses))
    return np.concatenate([quaternion_from_rotation(R), np.median([p[4:] for p in poses], axis=0)])


def start_extrinsics(names: Sequence[str], board_poses: Mapping[str, Mapping[int, np.ndarray]]) -> np.ndarray:
    """Step 3 of the module text: ``T_cam_rig`` ``(N, 7)`` from each camera's
    board poses by rig frame (``board_poses[name][frame]`` = T_cam_board).
    Raises CalibrationError naming the cameras that cannot be chained to the first."""
    shared: Dict[Tuple[int, int], List[int]] = {}
    for i, a in enumerate(names):
        for j, b in enumerate(names):
            if i != j:
                shared[i, j] = sorted(set(board_poses[a]) & set(board_poses[b]))
    T = [None] * len(names)
    T[0] = IDENTITY_POSE.copy()
    while any(t is None for t in T):
        edges = [(len(f), i, j) for (i, j), f in shared.items() if T[i] is not None and T[j] is None and f]
        if not edges:
            lost = [n for n, t in zip(names, T) if t is None]
            raise CalibrationError(f"cameras {', '.join(lost)} never see the board in a frame together with "
                                   f"{', '.join(n for n, t in zip(names, T) if t is not None)} (nor through "
                                   "other cameras): the rig cannot be chained; add frames where they share a view")
        _, i, j = max(edges)
        a, b = names[i], names[j]
        T_j_i = _mean_pose([compose(board_poses[b][k], inverse(board_poses[a][k])) for k in shared[i, j]])
        T[j] = compose(T_j_i, T[i])
    return np.array(T)


def _models(names: Sequence[str], model: Union[str, Mapping[str, str]]) -> Dict[str, str]:
    if isinstance(model, str):
        return {n: model for n in names}
    unknown = sorted(set(model) - set(names))
    if unknown:
        raise InputError(f"a model is given for {', '.join(unknown)}, which is not a camera of the rig "
                         f"({', '.join(names)})")
    missing = [n for n in names if n not in model]
    if missing:
        raise InputError(f"no model for camera {', '.join(missing)}")
    return dict(model)


def calibrate_rig_observations(observations: Mapping[str, Observations], model: Union[str, Mapping[str, str]] = "eucm",
                               *, fixed: Fixed = None, tolerance: Optional[float] = None,
                               frames: Optional[FrameMatch] = None, log=print) -> RigResult:
    """The rig of ``observations`` (camera name -> its observations of one
    board, in rig order: the first camera is the rig frame) by the module
    text. ``model``: one for every camera or a mapping by camera;
    ``frames`` replaces the matching by name."""
    names = list(observations)
    if len(names) < 2:
        raise InputError(f"a rig needs at least two cameras, got {len(names)}")
    boards = {observations[n].board for n in names}
    if len(boards) != 1:
        raise InputError("every camera of a rig must observe the same target")
    board = boards.pop()
    models = _models(names, model)
    for n in names:
        if not observations[n].frames:
            raise CalibrationError(f"camera {n} never sees the target: no image of it has the board")
    if frames is None:
        frames = match_frames({n: [f.name for f in observations[n].frames] for n in names}, tolerance)
    singles: Dict[str, CalibrationResult] = {}
    for n in names:
        log(f"camera {n}: calibrating {models[n]} alone on {len(observations[n].frames)} frames")
        singles[n] = calibrate_observations(observations[n], models[n], fixed=fixed, log=lambda m: None)
    board_poses = {n: {k: singles[n].poses[observations[n].frames[frame[n]].name]
                       for k, frame in enumerate(frames) if n in frame
                       and observations[n].frames[frame[n]].name in singles[n].poses} for n in names}
    T_cam_rig = start_extrinsics(names, board_poses)
    T_rig_board = np.full((len(frames), POSE_SIZE), np.nan)
    for k in range(len(frames)):
        for c, n in enumerate(names):
            if k in board_poses[n]:
                T_rig_board[k] = compose(inverse(T_cam_rig[c]), board_poses[n][k])
                break

    keys, uv = [], []
    for k, frame in enumerate(frames):
        for c, n in enumerate(names):
            if n not in frame:
                continue
            f = observations[n].frames[frame[n]]
            keys.append(np.column_stack([np.full(f.ids.size, c), np.full(f.ids.size, k), np.zeros(f.ids.size),
                                         f.ids]).astype(np.int32))
            uv.append(f.corners_px)
    keys_all, uv_all = np.concatenate(keys), np.ascontiguousarray(np.concatenate(uv), dtype=np.float64)
    held = [list(fixed_parameters(models[n], fixed, models[n])) for n in names]
    log(f"rig: one solve of {len(names)} cameras, {len(frames)} frames, {keys_all.shape[0]} corners")
    # The board bows where every camera alone found its bow (conica.bow), from their mean.
    bows = [singles[n].bow for n in names]
    # A board of a multi-board target held flat by one camera (a NaN row) is held flat here.
    start = np.mean(bows, axis=0) if all(b is not None for b in bows) else None
    bent = bow_arguments(board, start)
    try:
        out = _core.robust_fit(cameras=[singles[n].camera._impl for n in names], fixed=held, T_cam_rig=T_cam_rig,
                               targets=[np.ascontiguousarray(board.points)], num_frames=len(frames), keys=keys_all,
                               uv=uv_all, T_rig_target=T_rig_board, **bent)
    except _core.CalibrationFailure as e:
        raise CalibrationError(f"the rig solve failed: {e}") from None
    if not out["converged"]:
        raise CalibrationError(f"the rig solve did not converge after {out['iterations']} iterations "
                               f"({out['message']}); no rig written")
    cameras = [type(singles[n].camera).from_params(np.asarray(c.params), size=singles[n].camera.size)
               for n, c in zip(names, out["cameras"])]
    status, residuals = np.asarray(out["status"]), np.asarray(out["residuals"])
    reports = []
    for c, n in enumerate(names):
        mine = keys_all[:, 0] == c
        inlier = mine & (status == 0)
        rms_px, sigma_px = residual_statistics(residuals[inlier])
        seen = {int(k) for k in keys_all[inlier, 1]}
        ext = out["extrinsics_covariance"][c]
        ext_sd = np.sqrt(np.maximum(np.diag(ext), 0.0)) if ext is not None else None
        ext_stddev = ({**{f"r{a}": float(np.degrees(v)) for a, v in zip("xyz", ext_sd[:3])},
                       **{f"t{a}": float(v) for a, v in zip("xyz", ext_sd[3:])}} if ext is not None else {})
        reports.append(RigCameraReport(
            name=n, single=singles[n], rms_px=rms_px, sigma_px=sigma_px,
            corners_used=int(inlier.sum()), frames_used=len(seen),
            stddev=standard_deviations(out["covariance"][c], cameras[c].param_names),
            covariance_message=str(out["covariance_message"][c]), extrinsics_stddev=ext_stddev,
            extrinsics_covariance=None if ext is None else np.asarray(ext),
            extrinsics_message=str(out["extrinsics_covariance_message"][c]), fixed=tuple(held[c]),
            threshold_px=float(out["threshold_px"][c])))
    rejected = {k: why for k, why in enumerate(out["view_rejected"]) if why}
    image = [{k: observations[n].frames[frame[n]].name for k, frame in enumerate(frames) if n in frame} for n in names]
    statuses = np.asarray(STATUS_NAMES, dtype=object)[status]
    rows = [(names[c], image[c][k], int(p), float(u), float(v), float(du), float(dv), statuses[m])
            for m, ((c, k, _, p), (u, v), (du, dv)) in enumerate(zip(keys_all, uv_all, residuals))]
    warnings = []
    for n in names:
        alone = [Path(observations[n].frames[f[n]].name).name for f in frames if list(f) == [n]]
        if alone:
            warnings.append(f"camera {n}: {len(alone)} of its frames match no other camera's "
                            f"({', '.join(alone[:3])}{', ...' if len(alone) > 3 else ''}); they constrain its "
                            "intrinsics only")
    for c, rep in enumerate(reports):
        total = int((keys_all[:, 0] == c).sum())
        if rep.corners_used < 0.8 * total:
            warnings.append(f"camera {rep.name}: the fit kept {rep.corners_used} of its {total} corners")
    return RigResult(rig=Rig(names, cameras, np.asarray(out["T_cam_rig"])), cameras=reports, frames=frames,
                     frames_rejected=rejected,
                     T_rig_board=np.asarray(out["T_rig_target"]), solve_s=float(out["solve_s"]),
                     iterations=int(out["iterations"]), residual_rows=rows,
                     warnings=warnings, frame_images=[{n: image[c][k] for c, n in enumerate(names) if k in image[c]}
                                                      for k in range(len(frames))],
                     **solved_bow(out, bent, start))


def calibrate_rig(inputs: Mapping[str, Sequence[PathLike]], board: Checkerboard,
                  model: Union[str, Mapping[str, str]] = "eucm", out: Optional[PathLike] = None,
                  force: bool = False, *, fixed: Fixed = None, tolerance: Optional[float] = None,
                  frame_list: Optional[PathLike] = None, jobs: Optional[int] = None, quiet: bool = False,
                  use_cache: bool = True, log: Callable[[str], None] = print) -> RigResult:
    """Calibrates a rig from each camera's images (``inputs``: camera name ->
    images or folders, the first camera is the rig frame) of ``board``, by
    :func:`calibrate_rig_observations`; ``frame_list``, a file of one line
    per frame naming each camera's image (:func:`~conica.calib.matching.read_frame_list`),
    replaces the matching by name. With ``out``, writes
    :mod:`conica.calib.rig_output`'s files there as one transaction."""
    every_input = [p for paths in inputs.values() for p in paths] + ([frame_list] if frame_list else [])
    if out is not None:
        check_rig_output(out, force, every_input)
    rows = read_frame_list(frame_list, list(inputs)) if frame_list is not None else None
    observations = {}
    for name, paths in inputs.items():
        log(f"camera {name}: detecting the board")
        observations[name] = load_observations(paths, board, jobs=jobs, quiet=quiet, use_cache=use_cache, log=log)
    frames = None if rows is None else frames_from_list(
        rows, {n: [f.name for f in o.frames] for n, o in observations.items()}, frame_list)
    result = calibrate_rig_observations(observations, model, fixed=fixed, tolerance=tolerance, frames=frames, log=log)
    if out is not None:
        write_rig_results(result, out, force=force, inputs=every_input)
    return result
