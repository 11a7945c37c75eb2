"""Writing a calibration to a folder, and its console tables.

``DIR/camera.yaml``: the camera file (docs/conventions.md) with ``stddev``
(parameter -> standard deviation; absent, with the reason in
``calibration.covariance``, where the covariance could not be computed) and a
``calibration`` block (residual statistics, frames and corners used,
outliers, solve time, board, warnings, the model choice of ``model="auto"``,
tool, date, run). ``DIR/residuals.csv``: one
line per corner, ``image, id, u, v, du, dv, status`` with du, dv = projected
- observed in pixels and status one of inlier, outlier, invalid (does not
project), frame-rejected. ``DIR/corners.json``: the corners (conica's corner
file), so the same data can be solved again with another model without
detection. ``DIR/poses.csv``: ``image, qw, qx, qy, qz, tx, ty, tz``, the
pose T_cam_board of every frame used (docs/conventions.md).
``DIR/camera_eucm.yaml`` beside a camera with a correction field
(``eucm_spline``): the closed-form EUCM fitted to it over the covered field,
its difference in camera.yaml's ``calibration.closed_form_eucm``.
``DIR/comparison.json`` with a comparison (and the choice of
``model="auto"``). ``DIR/cross_validation.json`` with a cross-validation
(:mod:`conica.calib.cross_validation`). ``DIR/report.html`` and
``DIR/report.txt``: the report (:mod:`conica.report`) and its text, built
before the folder is written so that they land with the rest.

The folder is one transaction (:func:`conica.atomic.replaced_folder`): every
file is written into a new folder beside DIR, which then takes DIR's place
(an existing result folder is swapped out whole and removed), under a lock
on DIR's parent so that two runs cannot interleave. A failure changes nothing. A folder holding
anything conica did not write, or holding one of the inputs, is never replaced.
"""

from __future__ import annotations

import csv
import datetime
import io
import os
from pathlib import Path
from typing import Callable, Sequence, Union

import numpy as np

from .. import __version__
from ..atomic import replaced_folder, write_text_atomic
from ..bow import is_multiboard, target_bow_mapping, target_bow_text
from ..camera_file import save
from ..correction_field import CLOSED_FORM_FILE, closed_form_line, field_text, is_control_value
from ..errors import ConicaError, OutputError, OutputExistsError
from .compare import comparison_json
from .corners_io import write_corners_json
from .cross_validation import cross_validation_json
from .observations import Observations
from .result import CalibrationResult

__all__ = ["RESULT_FILES", "check_output", "written_files", "write_results", "calibration_block", "frame_table",
           "summary"]

#: Every file a calibration writes into its folder.
RESULT_FILES = ("camera.yaml", CLOSED_FORM_FILE, "residuals.csv", "corners.json", "poses.csv", "comparison.json",
                "cross_validation.json", "report.html", "report.txt")
PathLike = Union[str, os.PathLike]


def check_output(out: PathLike, force: bool, inputs: Sequence[PathLike] = (),
                 is_result: Callable[[str], bool] = RESULT_FILES.__contains__, what: str = "calibration") -> None:
    """Raises OutputExistsError or OutputError where writing the results to
    ``out`` would replace a result without ``force``, or lose anything else:
    a file that is not a folder, a folder holding what conica did not write
    (a name for which ``is_result`` is false), or one holding one of ``inputs``.
    ``what`` names the result in the messages."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise OutputError(f"{out} exists and is not a folder")
    resolved = out.resolve()
    for given in inputs:
        p = Path(given).resolve()
        if p == resolved or resolved in p.parents:
            raise OutputError(f"{given} is an input inside the output folder {out}, which is replaced whole; "
                              "choose another output folder")
    if not out.is_dir():
        return
    entries = sorted(e.name for e in out.iterdir())
    foreign = [e for e in entries if not is_result(e)]
    if foreign:
        raise OutputError(f"{out} holds {foreign[0]}, which is not a {what} result; "
                          "choose an empty or new output folder")
    if entries and not force:
        raise OutputExistsError(f"{out} holds a {what} already ({', '.join(entries)})")


def calibration_block(result: CalibrationResult, run: str) -> dict:
    """The ``calibration`` block of camera.yaml, plain YAML types only;
    ``run`` identifies the run that wrote the folder: the time it started
    writing, to the microsecond (two runs cannot write at once, see
    :func:`conica.atomic.replaced_folder`), so that files of the same data
    differ in nothing but date and time."""
    block = {
        "rms_px": round(result.rms_px, 6),
        "sigma_px": [round(result.sigma_px[0], 6), round(result.sigma_px[1], 6)],
        "frames_used": result.frames_used,
        "frames_total": result.frames_total,
        "corners_used": result.corners_used,
        "outliers": {"corners": int(result.outliers["corners"]), "frames": int(result.outliers["frames"]),
                     "threshold_px": round(float(result.outliers["threshold_px"]), 6),
                     "rejected_frames": {str(k): str(v) for k, v in result.outliers["rejected_frames"].items()}},
        "solve_s": round(result.solve_s, 6),
        "fixed": list(result.fixed),
        **({"held": dict(result.held)} if result.held else {}),
        "warnings": list(result.warnings),
        "board": result.board.to_dict(),
        "tool": f"conica {__version__}",
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "run": run,
    }
    if not result.stddev:
        block["covariance"] = result.covariance_message or "not computed"
    bow = bow_block(result)
    if bow:
        block["board_bow"] = bow
    if isinstance(bow, list) and result.bow_effect is not None:  # the effect of every board's bow together
        block["board_bow_projection_change_px"] = _effect(result.bow_effect)
    if result.choice is not None:
        block["model_choice"] = str(result.choice["why"])
    if result.closed_form_difference is not None:
        block["closed_form_eucm"] = {"file": CLOSED_FORM_FILE, "projection_difference_px": {
            k: round(float(v), 6) for k, v in result.closed_form_difference.items()}}
    return block


def bow_block(result: CalibrationResult):
    """camera.yaml's ``board_bow``: the solved bow in metres with its
    standard deviation and its effect on the projection, or why the board
    was held flat; empty for a board that cannot bow or was not asked to.
    For a multi-board target a list of such mappings, one per board with its
    index and name (:func:`conica.bow.target_bow_mapping`); their joint effect
    is ``board_bow_projection_change_px`` beside it."""
    if result.bow is None and result.boards_held and is_multiboard(result.board):
        return target_bow_mapping(result.board, np.full((len(result.board.boards), 2), np.nan), None,
                                  result.boards_held)
    if result.bow is None:
        return {"held": result.bow_held} if result.bow_held else {}
    out = target_bow_mapping(result.board, result.bow, result.bow_covariance, result.boards_held)
    if isinstance(out, dict) and result.bow_effect is not None:
        out["projection_change_px"] = _effect(result.bow_effect)
    return out


def _effect(effect: dict) -> dict:
    """The bow's effect on the projection as plain YAML numbers."""
    return {k: round(float(v), 6) for k, v in effect.items()}


def bow_line(result: CalibrationResult) -> str:
    """The console's line on the board's bow, "" where there is nothing to say."""
    if result.bow is None:
        return f"board held flat: {result.bow_held}" if result.bow_held else ""
    line = f"board bow (b_x, b_y) {target_bow_text(result.board, result.bow, result.bow_covariance)}"
    if result.bow_effect is not None:
        line += (f"; against a flat board it moves the projection by a median {result.bow_effect['median_px']:.3f} px"
                 f" (95 % {result.bow_effect['p95_px']:.3f} px) over the covered region")
    return line


def _residuals_csv(result: CalibrationResult) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["image", "id", "u", "v", "du", "dv", "status"])
    for name, pid, u, v, du, dv, status in result.residuals:
        w.writerow([name, pid, f"{u:.6f}", f"{v:.6f}", f"{du:.6f}", f"{dv:.6f}", status])
    return buf.getvalue()


def _poses_csv(result: CalibrationResult) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["image", "qw", "qx", "qy", "qz", "tx", "ty", "tz"])
    for name, pose in result.poses.items():
        w.writerow([name] + [repr(float(x)) for x in pose])
    return buf.getvalue()


def written_files(result: CalibrationResult) -> list:
    """The files :func:`write_results` writes for ``result``."""
    optional = {CLOSED_FORM_FILE: result.closed_form, "comparison.json": result.comparison,
                "cross_validation.json": result.cross_validation}
    return [f for f in RESULT_FILES if optional.get(f, True) is not None]


def write_results(result: CalibrationResult, obs: Observations, out: PathLike, force: bool = False,
                  inputs: Sequence[PathLike] = ()) -> None:
    """Writes camera.yaml, residuals.csv, corners.json, poses.csv,
    report.html, report.txt (and comparison.json with a comparison,
    cross_validation.json with a cross-validation) as the folder
    ``out``, one transaction (:func:`conica.atomic.replaced_folder`, after
    :func:`check_output`)."""
    from ..report import report_html, report_text  # the report imports matplotlib: only when writing one
    from ..report.assess import assess

    run = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%S.%fZ")
    a = assess(result)
    report = report_html(result, Path(out).name, a)
    text = report_text(result, Path(out).name, a)
    try:
        with replaced_folder(out, lambda o: check_output(o, force, inputs)) as staging:
            write_text_atomic(staging / "residuals.csv", _residuals_csv(result))
            write_corners_json(obs, staging / "corners.json")
            write_text_atomic(staging / "poses.csv", _poses_csv(result))
            write_text_atomic(staging / "report.html", report)
            write_text_atomic(staging / "report.txt", text)
            if result.cross_validation is not None:
                write_text_atomic(staging / "cross_validation.json",
                                  cross_validation_json(result.cross_validation, run))
            if result.comparison is not None:
                write_text_atomic(staging / "comparison.json", comparison_json(result.comparison, run, result.choice))
            save(result.camera, staging / "camera.yaml", **({"stddev": dict(result.stddev)} if result.stddev else {}),
                 calibration=calibration_block(result, run))
            if result.closed_form is not None:
                save(result.closed_form, staging / CLOSED_FORM_FILE)
    except ConicaError:
        raise
    except OSError as e:
        raise OutputError(f"{out}: cannot write the results ({e.strerror})") from None


def frame_table(result: CalibrationResult) -> str:
    """The per-frame error table for the console."""
    width = max([len(Path(f.name).name) for f in result.frames] + [5])
    lines = [f"{'frame':<{width}}  corners  used  rms_px  status"]
    for f in result.frames:
        rms = f"{f.rms_px:6.3f}" if f.status == "used" else "     -"
        lines.append(f"{Path(f.name).name:<{width}}  {f.corners:7d}  {f.inliers:4d}  {rms}  {f.status}")
    return "\n".join(lines)


def summary(result: CalibrationResult) -> str:
    """The camera, its standard deviations and the residual statistics."""
    cam = result.camera
    lines = [f"model {cam.model}, image {cam.size[0]}x{cam.size[1]}"]
    for name, value in cam.params_dict().items():
        if is_control_value(name):
            continue
        sd = result.stddev.get(name)
        tag = " (fixed)" if name in result.fixed else (f" +- {sd:.3g}" if sd is not None else "")
        if name in result.held:
            tag = f" (held: {result.held[name]})"
        lines.append(f"  {name:<6} {value:14.6f}{tag}")
    if field_text(cam):
        lines.append(f"  {field_text(cam)}")
    if not result.stddev:
        lines.append(f"  no standard deviations: {result.covariance_message or 'not computed'}")
    lines.append(f"rms {result.rms_px:.4f} px, sigma_x {result.sigma_px[0]:.4f} px, "
                 f"sigma_y {result.sigma_px[1]:.4f} px")
    lines.append(f"frames {result.frames_used} of {result.frames_total}, corners {result.corners_used}, "
                 f"outliers: {result.outliers['corners']} corners, {result.outliers['frames']} frames "
                 f"(threshold {result.outliers['threshold_px']:.2f} px); solve {result.solve_s:.3f} s")
    if bow_line(result):
        lines.append(bow_line(result))
    if result.closed_form_difference is not None:
        lines.append(closed_form_line(result.closed_form_difference))
    return "\n".join(lines)
