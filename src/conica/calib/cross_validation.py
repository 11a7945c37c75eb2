"""Cross-validation as a result: independent calibrations of parts of the frames, and how far apart they are.

A calibration's projection uncertainty (:mod:`conica.uncertainty`) says how
far corner noise alone could move the camera; it is blind to the model's
misfit, a bent board or anything else the solve does not model.
Calibrating two independent sets of frames of one camera samples all of
them (mrcal's cross-validation diff):

- **the split**: ``"halves"`` cuts the frames the calibration of all frames
  used, in input (file) order, into the first ``n // 2`` and the rest
  (contiguous: interleaved halves share near-duplicate neighbouring views
  and would agree whatever the model); a **group file** names the groups,
  one a line, each a whitespace-separated list of image names or globs
  (matched against the frame's file name, its name as given, or its
  trailing path), ``#`` starting a comment (:func:`read_groups`);
- **the calibrations**: each group is calibrated by itself, per model,
  with the pipeline of all frames (:func:`conica.calib.calibrate.calibrate_observations`);
- **the differences**: every pair of groups, per model: the projection
  difference at infinity after the best rotation fitted over the covered
  region (:mod:`conica.covered`: within ``COVERED_PX`` of a corner used by
  both), with the two calibrations' combined uncertainty
  (:func:`conica.diff.projection_diff`), summarised over the covered region
  and over the whole image (:func:`conica.diff.diff_statistics`). Every pair
  rather than each group against the rest: the rest of one group overlaps
  the rest of another, so those differences would share data and not be
  independent samples; with two groups both choices are the same.

:func:`cross_validation_doc` builds ``cross_validation.json``'s content
from the group calibrations; ``best`` names the model with the lowest
median covered difference.
"""

from __future__ import annotations

import fnmatch
import json
import os
from dataclasses import dataclass
from itertools import combinations
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ..covered import COVERED_PX, covered_mask, inlier_corners
from ..diff import WITHIN_MULTIPLES, diff_grid, diff_statistics, projection_diff
from ..errors import CalibrationError, InputError
from ..limits import MAX_CORNER_FILE_BYTES
from ..reading import read_text
from ..uncertainty import uncertainty_map
from .observations import Observations
from .result import CalibrationResult

__all__ = ["HALVES", "AUTOMATIC", "AUTOMATIC_MIN_FRAMES",
           "Group", "halves", "read_groups", "cross_validation_doc", "cross_validation_json",
           "cross_validation_table", "median_covered_px", "CROSS_VALIDATION_COLUMNS"]

#: The ``cross_validate`` value that splits the used frames into two contiguous halves.
HALVES = "halves"
#: The ``cross_validate`` value of a calibration by default: the halves for
#: the calibrated model alone where that check is cheap and can tell, that is
#: a closed-form model (``conica.CLOSED_FORM_MODELS``: both halves with their
#: uncertainty maps take 1.1 s of CPU on the 34 jy frames with EUCM; the
#: splined model's solves take tens of seconds) and at
#: least :data:`AUTOMATIC_MIN_FRAMES` frames used; no cross-validation
#: otherwise. Without it a stiff model's uncertainty, which propagates corner
#: noise only, can look good where the halves differ by 4 times it (EUCM on
#: opencv_fisheye_stereo_jy/left, docs/results.md).
AUTOMATIC = "auto"
#: Used frames below which the automatic check is not run: 8 per half.
AUTOMATIC_MIN_FRAMES = 16
#: Grid columns of the differences and uncertainties (conica diff's default).
CROSS_VALIDATION_COLUMNS = 64
PathLike = Union[str, os.PathLike]


@dataclass
class Group:
    """A set of frames calibrated by itself."""

    name: str  #: for the tables: "frames 1-17" or "groups.txt line 2"
    frames: List[int]  #: indices into the observations' frames


def halves(result: CalibrationResult, min_frames: int) -> List[Group]:
    """The frames ``result`` used, in input order, cut into the first half
    and the second (module text), as indices of its frames (those of the
    observations it calibrated). InputError where a half would have fewer
    than ``min_frames`` (the least a calibration takes)."""
    used = [k for k, f in enumerate(result.frames) if f.status == "used"]
    if len(used) < 2 * min_frames:
        raise InputError(f"--cross-validate halves needs at least {2 * min_frames} frames used by the calibration "
                         f"({min_frames} per half, the least a calibration takes); it used {len(used)} of "
                         f"{result.frames_total}")
    n = len(used) // 2
    return [Group(f"frames {used[0] + 1}-{used[n - 1] + 1}", used[:n]),
            Group(f"frames {used[n] + 1}-{used[-1] + 1}", used[n:])]


def _matches(name: str, pattern: str) -> bool:
    return (fnmatch.fnmatchcase(name, pattern) or fnmatch.fnmatchcase(Path(name).name, pattern)
            or fnmatch.fnmatchcase(name, "*/" + pattern))


def read_groups(path: PathLike, obs: Observations, min_frames: int) -> List[Group]:
    """The groups of the group file ``path`` (module text) as frames of
    ``obs``. InputError naming the file and line for a name matching no
    input image, a frame in two groups, a group with fewer than
    ``min_frames`` frames with corners, or fewer than 2 groups."""
    path = Path(path)
    text = read_text(path, MAX_CORNER_FILE_BYTES, lambda problem: InputError(f"{path}: {problem}"), "group file")
    inputs = [f.name for f in obs.frames] + list(obs.no_board) + list(obs.skipped)
    owner: Dict[int, int] = {}
    groups: List[Group] = []
    for line_no, line in enumerate(text.splitlines(), start=1):
        tokens = line.split("#", 1)[0].split()
        if not tokens:
            continue
        frames: List[int] = []
        for token in tokens:
            if not any(_matches(name, token) for name in inputs):
                raise InputError(f"{path}: line {line_no}: {token!r} names no image of the inputs")
            for k, f in enumerate(obs.frames):
                if _matches(f.name, token) and k not in frames:
                    if k in owner and owner[k] != line_no:
                        raise InputError(f"{path}: line {line_no}: {f.name} is in the group of line {owner[k]} "
                                         "too; the groups must not share frames")
                    owner[k] = line_no
                    frames.append(k)
        if len(frames) < min_frames:
            raise InputError(f"{path}: line {line_no}: {len(frames)} frames with corners; a group needs at least "
                             f"{min_frames}, the least a calibration takes")
        groups.append(Group(f"{path.name} line {line_no}", sorted(frames)))
    if len(groups) < 2:
        raise InputError(f"{path}: {len(groups)} group{'s' if len(groups) != 1 else ''}; cross-validation needs at "
                         "least 2 (one a line)")
    return groups


def _uncertainty(result: CalibrationResult, columns: int) -> Tuple[Optional[np.ndarray], str]:
    try:
        return uncertainty_map(result, None, columns).stddev_px, "ok"
    except CalibrationError as e:
        return None, str(e)


def _pair(a: CalibrationResult, b: CalibrationResult, sd_a, sd_b, columns: int) -> dict:
    u, v = diff_grid(a.camera.size, columns)
    covered = covered_mask(u, v, [inlier_corners(a), inlier_corners(b)])
    d = projection_diff(a.camera, b.camera, columns, None, sd_a, sd_b,
                        fit_on=covered if covered.sum() >= 3 else None)
    return {"rotation_deg": d.rotation_deg, "rotation_fitted_on": "covered" if covered.sum() >= 3 else "image",
            "covered": diff_statistics(d, covered), "image": diff_statistics(d)}


def cross_validation_doc(groups: Sequence[Group], obs: Observations, split: str,
                         fits: Dict[str, List[Union[CalibrationResult, CalibrationError]]],
                         columns: int = CROSS_VALIDATION_COLUMNS) -> dict:
    """The content of cross_validation.json: the split, the groups and, per
    model of ``fits`` (model -> one calibration or error per group), each
    group's calibration and every pair's differences (module text)."""
    u, v = diff_grid(obs.image_size, columns)
    rows = []
    for model, results in fits.items():
        failed = [(g, r) for g, r in zip(groups, results) if isinstance(r, CalibrationError)]
        if failed:
            rows.append({"model": model, "error": "; ".join(f"{g.name}: {r}" for g, r in failed)})
            continue
        maps = [_uncertainty(r, columns) for r in results]
        calibrations = [{"group": g.name, "rms_px": r.rms_px, "frames_used": r.frames_used,
                         "corners_used": r.corners_used, "uncertainty": why, "params": r.camera.params_dict()}
                        for g, r, (_, why) in zip(groups, results, maps)]
        try:
            pairs = [{"a": groups[i].name, "b": groups[j].name,
                      **_pair(results[i], results[j], maps[i][0], maps[j][0], columns)}
                     for i, j in combinations(range(len(groups)), 2)]
        except InputError as e:  # two calibrations with too few pixels in common to compare
            rows.append({"model": model, "error": str(e)})
            continue
        rows.append({"model": model, "calibrations": calibrations, "pairs": pairs})
    doc = {"split": split, "covered_px": COVERED_PX, "grid": [int(u.size), int(v.size)],
           "within_multiples": list(WITHIN_MULTIPLES),
           "groups": [{"name": g.name, "frames": [obs.frames[k].name for k in g.frames]} for g in groups],
           "models": rows, "best": None}
    ranked = [(median_covered_px(r), r["model"]) for r in rows if median_covered_px(r) is not None]
    if ranked:
        px, model = min(ranked)
        doc["best"] = {"model": model, "median_covered_px": px}
    return doc


def median_covered_px(row: dict) -> Optional[float]:
    """The median over a model row's pairs of their median covered difference (None without one)."""
    values = [p["covered"]["median_px"] for p in row.get("pairs", []) if p["covered"]["median_px"] is not None]
    return float(np.median(values)) if values else None


def cross_validation_json(doc: dict, run: str) -> str:
    """The text of cross_validation.json: ``doc`` with the ``run`` that wrote it."""
    return json.dumps({"run": run, **doc}, indent=1) + "\n"


def cross_validation_table(doc: dict) -> str:
    """The console (and report.txt) table: per model and pair, the covered
    median and 95th percentile difference, median combined uncertainty,
    their ratio, the fractions within 1x and 2x it, and the same median and
    95th percentile over the whole image."""
    def num(x, fmt="7.3f"):
        return "      -" if x is None else format(x, fmt)

    def frac(s, k):
        return "     -" if s["within"] is None else f"{100 * s['within'][str(k)]:5.1f}%"

    lines = [f"cross-validation ({doc['split']}: " + " / ".join(
                 f"{g['name']} ({len(g['frames'])} frames)" for g in doc["groups"]) + ")",
             f"difference at infinity after the best rotation; covered: within {doc['covered_px']:g} px of corners "
             "used by both",
             "model    pair    covered: median    p95  uncert.  ratio  within1x within2x   image: median    p95"]
    for row in doc["models"]:
        if "error" in row:
            lines.append(f"{row['model']:<7} failed: {row['error']}")
            continue
        for n, p in enumerate(row["pairs"]):
            c, i = p["covered"], p["image"]
            lines.append(f"{row['model']:<7} {n + 1:4d}  {num(c['median_px'], '15.3f')} {num(c['p95_px'])} "
                         f"{num(c['median_uncertainty_px'], '8.3f')} {num(c['ratio'], '6.2f')}  {frac(c, 1)}   "
                         f"{frac(c, 2)}  {num(i['median_px'], '14.3f')} {num(i['p95_px'])}")
    if len(doc["groups"]) > 2:
        pairs = next((r["pairs"] for r in doc["models"] if "pairs" in r), [])
        lines += [f"pair {n + 1}: {p['a']} against {p['b']}" for n, p in enumerate(pairs)]
    if doc["best"] is not None:
        lines.append(f"lowest covered difference: {doc['best']['model']} ({doc['best']['median_covered_px']:.3f} px)")
    return "\n".join(lines)
