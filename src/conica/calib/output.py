"""Writing a calibration to a folder, and its console tables.

``DIR/camera.yaml``: the camera file (docs/conventions.md) with ``stddev``
(parameter -> standard deviation) and a ``calibration`` block (residual
statistics, frames and corners used, outliers, solve time, board, tool,
date). ``DIR/residuals.csv``: one line per corner, ``image, id, u, v, du, dv,
status`` with du, dv = projected - observed in pixels and status one of
inlier, outlier, invalid (does not project), frame-rejected.
``DIR/corners.json``: the corners (conica's corner file), so the same data
can be solved again with another model without detection.

The files are written into a temporary folder inside DIR, then renamed
into place, camera.yaml last: a failed write changes nothing, and when
camera.yaml is there the others are complete.
"""

from __future__ import annotations

import csv
import datetime
import io
import os
import shutil
import tempfile
from pathlib import Path
from typing import Union

from .. import __version__
from ..atomic import write_text_atomic
from ..camera_file import save
from ..errors import OutputError, OutputExistsError
from .corners_io import write_corners_json
from .observations import Observations
from .result import CalibrationResult

__all__ = ["write_results", "calibration_block", "frame_table", "summary"]


def calibration_block(result: CalibrationResult) -> dict:
    """The ``calibration`` block of camera.yaml, plain YAML types only."""
    return {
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
        "board": result.board.to_dict(),
        "tool": f"conica {__version__}",
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    }


def _residuals_csv(result: CalibrationResult) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["image", "id", "u", "v", "du", "dv", "status"])
    for name, pid, u, v, du, dv, status in result.residuals:
        w.writerow([name, pid, f"{u:.6f}", f"{v:.6f}", f"{du:.6f}", f"{dv:.6f}", status])
    return buf.getvalue()


def write_results(result: CalibrationResult, obs: Observations, out: Union[str, os.PathLike],
                  force: bool = False) -> None:
    """Writes camera.yaml, residuals.csv and corners.json into ``out`` (created if needed).

    All three are written into a temporary folder inside ``out`` first and
    then renamed into place, camera.yaml last: a failure while writing
    leaves the folder as it was."""
    out = Path(out)
    camera_path = out / "camera.yaml"
    if camera_path.exists() and not force:
        raise OutputExistsError(f"{camera_path} exists; use --force to overwrite it")
    try:
        out.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=".conica-calibrate-", dir=out))
    except OSError as e:
        raise OutputError(f"{out}: cannot write the results ({e.strerror})") from None
    try:
        write_text_atomic(staging / "residuals.csv", _residuals_csv(result))
        write_corners_json(obs, staging / "corners.json")
        save(result.camera, staging / "camera.yaml", stddev={k: float(v) for k, v in result.stddev.items()},
             calibration=calibration_block(result))
        for name in ("residuals.csv", "corners.json", "camera.yaml"):
            os.replace(staging / name, out / name)
    except OSError as e:
        raise OutputError(f"{out}: cannot write the results ({e.strerror})") from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)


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
    for name, value in zip(cam.param_names, cam.params):
        sd = result.stddev.get(name)
        tag = " (fixed)" if name in result.fixed else (f" +- {sd:.3g}" if sd is not None else "")
        lines.append(f"  {name:<6} {value:14.6f}{tag}")
    lines.append(f"rms {result.rms_px:.4f} px, sigma_x {result.sigma_px[0]:.4f} px, sigma_y {result.sigma_px[1]:.4f} px")
    lines.append(f"frames {result.frames_used} of {result.frames_total}, corners {result.corners_used}, "
                 f"outliers: {result.outliers['corners']} corners, {result.outliers['frames']} frames "
                 f"(threshold {result.outliers['threshold_px']:.2f} px); solve {result.solve_s:.3f} s")
    return "\n".join(lines)
