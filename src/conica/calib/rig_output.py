"""What a rig calibration writes, and what it prints.

``DIR/rig.yaml`` (:mod:`conica.rig`, with a ``calibration`` block: per
camera its fit, its fixed intrinsics, its outlier threshold and the 6 x 6
covariance ``T_cam_rig_covariance`` of its ``T_cam_rig``, rotation vector of
a left perturbation in radians then translation in the target's units), one
camera file ``DIR/camera_NAME.yaml`` per camera (with its standard
deviations from the joint fit), ``DIR/residuals.csv`` (every corner of
every camera), ``DIR/frames.csv`` (per rig frame: each camera's image in it,
empty where the camera did not see the target, and the target pose
``T_rig_board``, empty where the fit did not use the frame) and
``DIR/report.html`` (:mod:`conica.report.rig_page`, built from the other
files in the staging folder, as ``conica report DIR`` rebuilds it), written
as one transaction like a single camera's results.
"""

from __future__ import annotations

import csv
import datetime
import io
import os
from pathlib import Path
from typing import Sequence, Union

import numpy as np

from .. import __version__
from ..atomic import replaced_folder, write_text_atomic
from ..bow import target_bow_mapping, target_bow_text
from ..camera_file import save
from ..errors import ConicaError, OutputError
from ..rig import save_rig
from .output import check_output
from .rig_result import RigResult

__all__ = ["is_rig_result", "check_rig_output", "write_rig_results", "rig_summary"]

PathLike = Union[str, os.PathLike]


def is_rig_result(name: str) -> bool:
    """Whether a rig calibration writes a file of that name."""
    return (name in ("rig.yaml", "residuals.csv", "frames.csv", "report.html")
            or (name.startswith("camera_") and name.endswith(".yaml")))


def check_rig_output(out: PathLike, force: bool, inputs: Sequence[PathLike] = ()) -> None:
    """:func:`conica.calib.output.check_output` for a rig's folder."""
    check_output(out, force, inputs, is_rig_result, "rig calibration")


def _block(result: RigResult, run: str) -> dict:
    return {
        "cameras": {rep.name: {"rms_px": round(rep.rms_px, 6), "sigma_px": [round(v, 6) for v in rep.sigma_px],
                               "corners_used": rep.corners_used, "frames_used": rep.frames_used,
                               "model": rep.single.camera.model, "fixed": list(rep.fixed),
                               "threshold_px": round(rep.threshold_px, 6),
                               **({} if rep.stddev else {"covariance": rep.covariance_message or "not computed"}),
                               **({"T_cam_rig_stddev": dict(rep.extrinsics_stddev)} if rep.extrinsics_stddev else {}),
                               **({"T_cam_rig_covariance": [[float(v) for v in row]
                                                            for row in rep.extrinsics_covariance]}
                                  if rep.extrinsics_covariance is not None
                                  else {"T_cam_rig_covariance_missing": rep.extrinsics_message or "not computed"})}
                    for rep in result.cameras},
        "board": result.cameras[0].single.board.to_dict(),
        **({} if result.bow is None else {"board_bow": target_bow_mapping(
            result.cameras[0].single.board, result.bow, result.bow_covariance, {})}),
        "frames": len(result.frames), "frames_used": result.frames_used,
        "frames_shared": result.frames_shared,
        "rejected_frames": {str(k): why for k, why in result.frames_rejected.items()},
        "solve_s": round(result.solve_s, 6), "warnings": list(result.warnings),
        "tool": f"conica {__version__}",
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"), "run": run,
    }


def _frames_csv(result: RigResult) -> str:
    names = result.rig.names
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["frame", *(f"image_{n}" for n in names), "qw", "qx", "qy", "qz", "tx", "ty", "tz"])
    for k, row in enumerate(result.frame_images):
        pose = result.T_rig_board[k]
        w.writerow([k, *(row.get(n, "") for n in names),
                    *(("",) * 7 if np.isnan(pose[0]) else (repr(float(x)) for x in pose))])
    return buf.getvalue()


def write_rig_results(result: RigResult, out: PathLike, force: bool = False, inputs: Sequence[PathLike] = ()) -> None:
    """Writes the module text's files as the folder ``out``, one transaction."""
    from ..report.rig_folder import load_rig_folder  # the report imports matplotlib: only when writing one
    from ..report.rig_page import rig_report_html

    run = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%S.%fZ")
    try:
        with replaced_folder(out, lambda o: check_rig_output(o, force, inputs)) as staging:
            buf = io.StringIO()
            w = csv.writer(buf, lineterminator="\n")
            w.writerow(["camera", "image", "id", "u", "v", "du", "dv", "status"])
            w.writerows(result.residual_rows)
            write_text_atomic(staging / "residuals.csv", buf.getvalue())
            for rep, camera in zip(result.cameras, result.rig.cameras):
                save(camera, staging / f"camera_{rep.name}.yaml",
                     **({"stddev": dict(rep.stddev)} if rep.stddev else {}),
                     calibration={"rig": "rig.yaml", "rms_px": round(rep.rms_px, 6), "run": run})
            write_text_atomic(staging / "frames.csv", _frames_csv(result))
            save_rig(result.rig, staging / "rig.yaml", calibration=_block(result, run))
            write_text_atomic(staging / "report.html", rig_report_html(load_rig_folder(staging), Path(out).name))
    except ConicaError:
        raise
    except OSError as e:
        raise OutputError(f"{out}: cannot write the results ({e.strerror})") from None


def rig_summary(result: RigResult) -> str:
    """Each camera's fit and each camera's place in the rig, for the console."""
    lines = [f"rig of {len(result.cameras)} cameras, {result.frames_used} of {len(result.frames)} frames used "
             f"({result.frames_shared} seen by two or more); solve {result.solve_s:.3f} s"]
    for rep, camera, T in zip(result.cameras, result.rig.cameras, result.rig.T_cam_rig):
        angle = float(np.degrees(2 * np.arccos(np.clip(abs(T[0]), 0, 1))))
        lines.append(f"  {rep.name}: {camera.model}, rms {rep.rms_px:.4f} px over {rep.corners_used} corners in "
                     f"{rep.frames_used} frames; alone {rep.single.rms_px:.4f} px")
        lines.append(f"      T_cam_rig t = [{T[4]:+.6f}, {T[5]:+.6f}, {T[6]:+.6f}] m, rotation {angle:.4f} deg")
        sd = rep.extrinsics_stddev
        if sd:
            lines.append(f"      stddev t [{sd['tx'] * 1e3:.3f}, {sd['ty'] * 1e3:.3f}, {sd['tz'] * 1e3:.3f}] mm, "
                         f"rotation [{sd['rx']:.4f}, {sd['ry']:.4f}, {sd['rz']:.4f}] deg")
    if result.bow is not None:
        board = result.cameras[0].single.board
        lines.append(f"board bow (b_x, b_y) {target_bow_text(board, result.bow, result.bow_covariance)}")
    for w in result.warnings:
        lines.append(f"warning: {w}")
    return "\n".join(lines)
