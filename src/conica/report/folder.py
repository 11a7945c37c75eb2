"""A calibration read back from its result folder, to rebuild its report.

:func:`load_result` reads what :func:`conica.calib.output.write_results`
wrote: camera.yaml (camera, stddev, calibration block), corners.json
(board, frames), residuals.csv (every corner's residual and status),
poses.csv (the used frames' T_cam_board), and comparison.json and
cross_validation.json when present.
A missing or malformed file is a :class:`~conica.errors.ResultFolderError`
naming it; nothing is recomputed but the per-frame RMS, from the residuals.
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path
from typing import Dict, List, Union

import numpy as np

from ..calib.corners_io import read_corners_json
from ..calib.result import CalibrationResult, FrameReport
from ..camera_file import load_with_extra
from ..errors import ResultFolderError
from ..limits import MAX_CORNER_FILE_BYTES
from ..reading import read_text

__all__ = ["load_result", "result_text", "csv_rows", "csv_number"]

PathLike = Union[str, os.PathLike]


def result_text(path: Path) -> str:
    """The text of result file ``path``; ResultFolderError where it is missing or unreadable."""
    if not path.is_file():
        raise ResultFolderError(f"{path}: missing (not a calibration folder, or one written before it existed)")
    return read_text(path, MAX_CORNER_FILE_BYTES, lambda problem: ResultFolderError(f"{path}: {problem}"), "file")


def csv_rows(path: Path, header: List[str]) -> List[List[str]]:
    """The rows of CSV file ``path`` after its header, which must be ``header``, each of its length."""
    rows = list(csv.reader(io.StringIO(result_text(path))))
    if not rows or rows[0] != header:
        raise ResultFolderError(f"{path}: line 1: expected the header {','.join(header)}")
    for n, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ResultFolderError(f"{path}: line {n}: expected {len(header)} fields, got {len(row)}")
    return rows[1:]


def csv_number(path: Path, line: int, text: str) -> float:
    """``text`` (field of line ``line`` of ``path``) as a number."""
    try:
        return float(text)
    except ValueError:
        raise ResultFolderError(f"{path}: line {line}: {text!r} is not a number") from None


def _residuals(path: Path) -> List[tuple]:
    out = []
    header = ["image", "id", "u", "v", "du", "dv", "status"]
    for n, (name, pid, u, v, du, dv, status) in enumerate(csv_rows(path, header), start=2):
        out.append((name, int(csv_number(path, n, pid)), *(csv_number(path, n, x) for x in (u, v, du, dv)), status))
    return out


def _poses(path: Path) -> Dict[str, np.ndarray]:
    out = {}
    for n, row in enumerate(csv_rows(path, ["image", "qw", "qx", "qy", "qz", "tx", "ty", "tz"]), start=2):
        out[row[0]] = np.array([csv_number(path, n, x) for x in row[1:]])
    return out


def load_result(folder: PathLike) -> CalibrationResult:
    """The calibration in result folder ``folder`` (see the module text);
    its ``comparison`` from comparison.json where there is one."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ResultFolderError(f"{folder}: not a folder")
    camera, extra = load_with_extra(folder / "camera.yaml")
    block = extra.get("calibration")
    if not isinstance(block, dict):
        raise ResultFolderError(f"{folder / 'camera.yaml'}: field 'calibration': missing "
                                "(not written by a calibration)")
    obs = read_corners_json(folder / "corners.json")
    residuals = _residuals(folder / "residuals.csv")
    poses = _poses(folder / "poses.csv")
    try:
        outliers = dict(block["outliers"])
        rejected = {str(k): str(v) for k, v in outliers.get("rejected_frames", {}).items()}
        sigma = (float(block["sigma_px"][0]), float(block["sigma_px"][1]))
        rms, used, total = float(block["rms_px"]), int(block["frames_used"]), int(block["frames_total"])
        corners = int(block["corners_used"])
    except (KeyError, TypeError, ValueError, IndexError) as e:
        raise ResultFolderError(f"{folder / 'camera.yaml'}: field 'calibration': incomplete ({e})") from None
    sq: Dict[str, List[float]] = {}
    for name, _, _, _, du, dv, status in residuals:
        if status == "inlier":
            sq.setdefault(name, []).append(du * du + dv * dv)
    frames = []
    for f in obs.frames:
        if f.name in poses:
            frames.append(FrameReport(f.name, f.ids.size, len(sq.get(f.name, [])),
                                      float(np.sqrt(np.mean(sq[f.name]))) if f.name in sq else float("nan"), "used"))
        else:
            frames.append(FrameReport(f.name, f.ids.size, 0, float("nan"),
                                      rejected.get(f.name, "no initial pose could be fitted to its corners")))
    comparison = None
    if (folder / "comparison.json").is_file():
        try:
            comparison = json.loads(result_text(folder / "comparison.json"))["models"]
        except (ValueError, KeyError, TypeError) as e:
            raise ResultFolderError(f"{folder / 'comparison.json'}: not a comparison ({e})") from None
    cross_validation = None
    if (folder / "cross_validation.json").is_file():
        try:
            cross_validation = json.loads(result_text(folder / "cross_validation.json"))
        except ValueError as e:
            raise ResultFolderError(f"{folder / 'cross_validation.json'}: not JSON ({e})") from None
        if not isinstance(cross_validation, dict) or not all(isinstance(cross_validation.get(k), list)
                                                             for k in ("models", "groups")):
            raise ResultFolderError(f"{folder / 'cross_validation.json'}: not a cross-validation (no lists 'models' "
                                    "and 'groups')")
    stddev = extra.get("stddev") if isinstance(extra.get("stddev"), dict) else {}
    bow, bow_covariance, bow_held, bow_effect = read_bow(folder / "camera.yaml", block.get("board_bow") or {},
                                                         block.get("board_bow_projection_change_px"))
    return CalibrationResult(
        camera=camera, stddev={str(k): float(v) for k, v in stddev.items()}, rms_px=rms, sigma_px=sigma,
        frames=frames, frames_used=used, frames_total=total, corners_used=corners, outliers=outliers,
        solve_s=float(block.get("solve_s", 0.0)), board=obs.board, poses=poses, residuals=residuals,
        fixed=tuple(block.get("fixed", ())), covariance_message=str(block.get("covariance", "ok")),
        comparison=comparison, cross_validation=cross_validation, warnings=[str(w) for w in block.get("warnings", [])],
        bow=bow,
        bow_covariance=bow_covariance, bow_held=bow_held, bow_effect=bow_effect)


def read_bow(path: Path, block, effect=None):
    """The bow, its (diagonal) covariance, why it was held and its effect,
    from camera.yaml's ``calibration.board_bow`` (conica.calib.output.bow_block):
    one mapping for a planar board, a list of them for a multi-board target
    (``(K, 2)`` and ``(K, 2, 2)``, NaN for a board held flat; its effect is
    ``effect``, the field beside the list)."""
    if isinstance(block, list):
        return _read_board_bows(path, block, effect)
    try:
        if "b_x_m" not in block:
            return None, None, str(block.get("held", "")), None
        bow = np.array([float(block["b_x_m"]), float(block["b_y_m"])])
        sd = block.get("stddev_m")
        covariance = None if sd is None else np.diag(np.square([float(v) for v in sd]))
        effect = block.get("projection_change_px")
        effect = None if effect is None else {str(k): float(v) for k, v in effect.items()}
    except (KeyError, TypeError, ValueError, AttributeError) as e:
        raise ResultFolderError(f"{path}: field 'calibration.board_bow': not a bow ({e})") from None
    if not np.isfinite(bow).all():
        raise ResultFolderError(f"{path}: field 'calibration.board_bow': not finite")
    return bow, covariance, "", effect


def _read_board_bows(path: Path, boards: list, effect):
    """:func:`read_bow` of a multi-board target's list of per-board mappings."""
    rows, covariances, held = [], [], []
    for k, entry in enumerate(boards):
        bow, covariance, why, _ = read_bow(path, entry if isinstance(entry, dict) else {"b_x_m": entry})
        if bow is None:
            held.append(f"board {k} held flat: {why}")
            bow, covariance = np.full(2, np.nan), None
        rows.append(bow)
        covariances.append(np.full((2, 2), np.nan) if covariance is None else covariance)
    try:
        effect = None if effect is None else {str(k): float(v) for k, v in effect.items()}
    except (TypeError, ValueError, AttributeError) as e:
        raise ResultFolderError(f"{path}: field 'calibration.board_bow_projection_change_px': not numbers ({e})") \
            from None
    bow = np.array(rows)
    if np.isnan(bow).all():
        return None, None, "; ".join(held), effect
    return bow, np.array(covariances), "; ".join(held), effect
