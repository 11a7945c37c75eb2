"""mrcal 2.2 beside conica on every real checkerboard set, with the board's bow (issue 15).

    PYTHONPATH=src python benchmarks/mrcal_side_by_side.py [--data DIR] [--output docs/results.md]

For every set of benchmarks/real_data_tables.py (its ``SETS``, same boards),
on the corners conica found (``real_data_tables.load``):

- mrcal (Debian's ``python3-mrcal``, run by ``/usr/bin/python3`` in a
  subprocess: benchmarks/mrcal_worker.py) solves LENSMODEL_OPENCV8 and a
  splined stereographic model, each with its board warp (calobject_warp);
- conica solves every parametric model (UCM, EUCM, UCM-D, DS, KB4, and the
  pinhole where the lens is normal) and its flexible model (eucm_spline,
  EUCM with a B-spline field) with its bow on (the default);
- both tools calibrate the two contiguous halves of the frames (first
  ``n // 2`` frames, then the rest) and their projection difference at
  infinity after the best rotation is taken by each tool's own function
  (mrcal.projection_diff; conica.diff_files as
  benchmarks/cross_validation_real.py), median and 95th percentile over the
  grid pixels within ``COVERED_PX`` of a corner of both halves.

Before the real sets, a render of a board bent by a known bow
(``SYNTH_BOW``) is calibrated by both tools: the sign conventions check.
The section "mrcal side by side: the board's bow" of docs/results.md is
replaced (or added before "## Model conversion").
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np
from real_data_tables import KEPT_MARKER, SETS, TABLE_II_MODELS, load

import conica
from conica.atomic import write_text_atomic
from conica.calib.calibrate import calibrate, calibrate_observations, load_observations
from conica.calib.observations import Observations
from conica.covered import COVERED_PX
from conica.diff_files import diff_files
from conica.errors import ConicaError
from conica.synth import render_dataset
from conica.synth.dataset import DEFAULT_BOARD
from conica.transforms import rotation_from_quaternion

REPO = Path(__file__).resolve().parent.parent
WORKER = Path(__file__).resolve().parent / "mrcal_worker.py"
MRCAL_PYTHON = "/usr/bin/python3"
MRCAL_MODELS = ("opencv8", "splined")
#: conica's flexible model (EUCM with a B-spline field), beside mrcal's splined one.
FLEXIBLE_MODEL = "eucm_spline"
DIFF_COLUMNS = 64
SECTION = "## mrcal side by side: the board's bow"
NEXT_SECTION = "## Model conversion"
#: The known bow of the sign check's render (b_x, b_y, metres): issue 15's 0.5 mm.
SYNTH_BOW = (0.0005, 0.0)


def mrcal_grid(obs: Observations) -> np.ndarray:
    """``(N, rows, cols, 3)``: conica's corners in mrcal's board layout (x, y,
    weight; weight -1 where a corner was not found). conica's point ``id``
    is row ``id // cols``, column ``id % cols``, at (column, row) x square,
    mrcal's reference board (mrcal.ref_calibration_object) too."""
    b = obs.board
    grid = np.full((len(obs.frames), b.rows, b.cols, 3), -1.0)
    for k, f in enumerate(obs.frames):
        grid[k, f.ids // b.cols, f.ids % b.cols, :2] = f.corners_px
        grid[k, f.ids // b.cols, f.ids % b.cols, 2] = 1.0
    return grid


def halves(n: int) -> List[np.ndarray]:
    """The frame indices of the two contiguous halves."""
    return [np.arange(n // 2), np.arange(n // 2, n)]


def covered(u: np.ndarray, v: np.ndarray, obs: Observations) -> np.ndarray:
    """``(len(v), len(u))`` bool: grid pixels within COVERED_PX of a corner of each half."""
    q = np.stack(np.meshgrid(u, v), axis=-1).reshape(-1, 2)
    near = np.ones(len(q), dtype=bool)
    for idx in halves(len(obs.frames)):
        c = np.concatenate([obs.frames[i].corners_px for i in idx])
        near &= np.min(np.linalg.norm(q[:, None] - c[None, :], axis=2), axis=1) < COVERED_PX
    return near.reshape(len(v), len(u))


def spread(diff: np.ndarray, mask: np.ndarray, uncertainty: Optional[np.ndarray]) -> Dict[str, object]:
    """Median and 95th percentile of ``diff`` over ``mask``, and the share of
    those pixels where it is within the combined ``uncertainty`` (None without one)."""
    keep = mask & np.isfinite(diff)
    d = diff[keep]
    out = {"median_px": float(np.median(d)), "p95_px": float(np.percentile(d, 95)), "within": None}
    if uncertainty is not None:
        u = np.asarray(uncertainty, dtype=float)
        both = keep & np.isfinite(u)
        out["within"] = float(np.mean(diff[both] <= u[both])) if both.any() else None
    return out


def run_mrcal(obs: Observations, kind: str, focal: float, poses: Optional[np.ndarray],
              cross: bool) -> Dict[str, object]:
    """benchmarks/mrcal_worker.py on ``obs`` (``poses``: conica's board poses,
    the fallback seed); ``{"error": ...}`` where mrcal fails."""
    n = len(obs.frames)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "corners.npz"
        extra = {}
        if cross:
            masks = np.zeros((2, n), dtype=bool)
            for m, idx in zip(masks, halves(n)):
                m[idx] = True
            extra["halves"] = masks
        if poses is not None:
            extra["frames_Rt_toref"] = np.array([np.vstack([rotation_from_quaternion(T[:4]), T[4:]]) for T in poses])
        np.savez(path, observations=mrcal_grid(obs), spacing=obs.board.square, imagersize=np.array(obs.image_size),
                 focal=focal, lensmodel=kind, columns=DIFF_COLUMNS, **extra)
        run = subprocess.run([MRCAL_PYTHON, str(WORKER), str(path)], capture_output=True, text=True)
    if run.returncode != 0:
        lines = [line for line in run.stderr.strip().splitlines() if line.strip()]
        return {"error": lines[-1] if lines else f"exit {run.returncode}", "time_s": float("nan")}
    out = json.loads(run.stdout)
    out["time_s"] = out["all"]["time_s"]
    out["cv_error"] = out.get("cv_error")
    if "diff_px" in out:
        q = np.asarray(out.pop("q_px"))
        u, v = q[0, :, 0], q[:, 0, 1]
        out["cv"] = spread(np.asarray(out.pop("diff_px")), covered(u, v, obs),
                           np.asarray(out.pop("combined_uncertainty_px")))
    return out


def conica_halves(obs: Observations, model: str, tmp: Path) -> Dict[str, float]:
    """conica's contiguous-halves difference of ``model`` (conica.diff_files on the two calibration folders)."""
    folders = []
    for name, idx in zip(("first", "second"), halves(len(obs.frames))):
        folder = tmp / model / name
        calibrate(obs.subset(idx), model=model, out=folder, quiet=True, cross_validate=None, log=lambda m: None)
        folders.append(folder / "camera.yaml")
    d, _ = diff_files(*folders, columns=DIFF_COLUMNS)
    return spread(d.diff_px, covered(d.u, d.v, obs), d.combined_uncertainty_px)


def run_conica(obs: Observations, model: str, cross: bool) -> Dict[str, object]:
    start = time.perf_counter()
    try:
        r = calibrate_observations(obs, model, log=lambda m: None)
    except ConicaError as e:
        return {"error": str(e).splitlines()[0], "time_s": time.perf_counter() - start}
    sd = None if r.bow_covariance is None else np.sqrt(np.maximum(np.diag(r.bow_covariance), 0))
    out = {"rms_px": r.rms_px, "bow": None if r.bow is None else [float(b) for b in r.bow],
           "bow_sd": None if sd is None else [float(s) for s in sd], "bow_held": r.bow_held,
           "fu": r.camera.params_dict()["fu"], "time_s": time.perf_counter() - start,
           "poses": [r.poses.get(f.name) for f in obs.frames]}
    if cross:
        with tempfile.TemporaryDirectory() as tmp:
            try:
                out["cv"] = conica_halves(obs, model, Path(tmp))
            except ConicaError as e:
                out["cv_error"] = str(e).splitlines()[0]
    return out


def measure(obs: Observations, models) -> Dict[str, object]:
    cross = len(obs.frames) >= 6
    rows = {m: run_conica(obs, m, cross) for m in models}
    eucm = rows.get("eucm", {})
    focal = eucm.get("fu") or 0.5 * obs.image_size[0]
    poses = eucm.get("poses")
    poses = None if poses is None or any(T is None for T in poses) else np.array(poses)
    rows.update({f"mrcal {k}": run_mrcal(obs, k, focal, poses, cross) for k in MRCAL_MODELS})
    return rows


def synthetic_check(tmp: Path) -> Dict[str, object]:
    """Both tools on a render of a board bent by SYNTH_BOW (the sign check)."""
    render_dataset("wide120", tmp / "render", frames=16, seed=3, bow=SYNTH_BOW)
    obs = load_observations(sorted((tmp / "render").glob("*.png")), DEFAULT_BOARD,
                            quiet=True, use_cache=False, log=lambda m: None)
    return {"frames": len(obs.frames), "rows": measure(obs, ("eucm", "kb4"))}


def _mm(x: Optional[float], sd: Optional[float] = None) -> str:
    if x is None:
        return "—"
    return f"{x * 1e3:+.3f}" + ("" if sd is None else f" ± {sd * 1e3:.3f}")


def rows_table(rows: Dict[str, Dict[str, object]]) -> List[str]:
    lines = ["| tool, model | RMS, px | bow x, mm | bow y, mm | halves: median (p95), px | within uncertainty | T, s |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for name, r in rows.items():
        label = name if name.startswith("mrcal") else f"conica {name}"
        if "error" in r:
            lines.append(f"| {label} | failed: {r['error']} | | | | | |")
            continue
        cv = r.get("cv")
        cv_text = f"{cv['median_px']:.2f} ({cv['p95_px']:.2f})" if cv else (r.get("cv_error") or "—")
        within = "—" if not cv or cv["within"] is None else f"{cv['within']:.0%}"
        if name.startswith("mrcal"):
            a = r["all"]
            bx, by = _mm(a["warp_m"][0]), _mm(a["warp_m"][1])
            label = f"mrcal {a['lensmodel'].replace('LENSMODEL_', '')}" + (
                "" if a["seed"].startswith("mrcal") else f", seeded from {a['seed']}")
            rms = a["rms_px"]
        else:
            sd = r["bow_sd"] or [None, None]
            bx, by = (_mm(r["bow"][0], sd[0]), _mm(r["bow"][1], sd[1])) if r["bow"] else (f"held: {r['bow_held']}", "")
            rms = r["rms_px"]
        lines.append(f"| {label} | {rms:.3f} | {bx} | {by} | {cv_text} | {within} | {r['time_s']:.1f} |")
    return lines


def sign_verdict(rows: Dict[str, Dict[str, object]]) -> str:
    """What the render says of the two tools' bow conventions, from its numbers."""
    found = [(n, r["all"]["warp_m"] if n.startswith("mrcal") else r["bow"]) for n, r in rows.items()
             if "error" not in r and (n.startswith("mrcal") or r["bow"])]
    worst = max(abs(b[0] - SYNTH_BOW[0]) for _, b in found) if found else float("nan")
    same = all(np.sign(b[0]) == np.sign(SYNTH_BOW[0]) for _, b in found)
    return (f"Every solve's b_x is {'of the sign of' if same else 'NOT always of the sign of'} the truth, within "
            f"{worst * 1e3:.3f} mm of it: mrcal's board frame (x along a row of corners, y down the columns, "
            "z = x × y) and conica's agree in the sign of z, and the two bows are the same quantity "
            "(tests/calib/test_mrcal_bow.py checks it on every test run).")


def section(synth: Dict[str, object], results: List[tuple], started: str, load_avg: float, total_s: float) -> str:
    out = [SECTION, "",
           "Written by `benchmarks/mrcal_side_by_side.py`. mrcal 2.2 (Debian's `python3-mrcal`, run by "
           "`/usr/bin/python3` in a subprocess, `benchmarks/mrcal_worker.py`) gets the corners conica found, "
           "in its own board layout (weight -1 for a corner not found), seeds with `mrcal.seed_stereographic` "
           "(focal estimate: conica's EUCM fu; where its stereographic solve is left above 5 px RMS, again from "
           "conica's EUCM board poses, said in the row), refines the stereographic core and the board poses, "
           "then solves "
           "LENSMODEL_OPENCV8 (core first, then everything) or a splined stereographic model (order 3, 16 knots "
           "across, fov from the seed plus 10 %) with its `calobject_warp`, outlier rejection and regularisation "
           "as mrcal's defaults. conica solves each parametric model with the bow on (its default). RMS: the RMS "
           "of the inlier corners' residual norms for both tools (mrcal's residuals recomputed in that "
           "convention). The bow: mrcal's `calobject_warp` and conica's `bow` are the same two parabolic "
           "heights of the board's middle above its edges along x and y (mm; conica's with its standard "
           "deviation; mrcal gives none directly). Halves: the two contiguous halves of the frames (first "
           "n // 2, then the rest) calibrated separately, their projection difference at infinity after the "
           "best rotation by each tool's own function (`mrcal.projection_diff` with its default "
           "uncertainty-weighted fit; `conica.diff_files` as `benchmarks/cross_validation_real.py`), median "
           f"and 95th percentile over the {DIFF_COLUMNS}-column grid pixels within {COVERED_PX:.0f} px of a "
           "corner of each half; within uncertainty: the share of those pixels where the difference is at most "
           "the two halves' combined projection uncertainty at infinity, each tool's own "
           "(`mrcal.projection_uncertainty`, worst direction; `conica.uncertainty`). T: the wall time of the "
           "calibration on all the frames (mrcal: from its seed to "
           "its solution, in the worker; conica: `calibrate_observations`, its EUCM start included).", "",
           f"_Measured {started} with conica {conica.__version__}, numpy {np.__version__}, Python "
           f"{platform.python_version()}, on {platform.machine()} with {os.cpu_count()} logical cores, load "
           f"average {load_avg:.1f} at start; {total_s / 60:.1f} min in all._", "",
           "### Sign check: a render with a known bow", "",
           f"`conica.synth.render_dataset(\"wide120\", frames=16, seed=3, bow={SYNTH_BOW})` (b_x = "
           f"{SYNTH_BOW[0] * 1e3:.1f} mm), {synth['frames']} frames detected by conica and given to both tools:", ""]
    out += rows_table(synth["rows"]) + ["", sign_verdict(synth["rows"]), ""]
    for name, rows in results:
        out += [f"### {name}", ""] + rows_table(rows) + [""]
    return "\n".join(out)


def write_section(path: Path, text: str) -> None:
    """Replaces (or adds, before NEXT_SECTION, below KEPT_MARKER) the section in ``path``."""
    old = path.read_text(encoding="utf-8")
    if KEPT_MARKER not in old or NEXT_SECTION not in old:
        raise SystemExit(f"{path}: no {KEPT_MARKER!r} or {NEXT_SECTION!r} to place the section by")
    if SECTION in old:
        start = old.index(SECTION)
        end = old.index("\n## ", start + len(SECTION)) + 1
        new = old[:start] + text + "\n" + old[end:]
    else:
        at = old.index(NEXT_SECTION, old.index(KEPT_MARKER))
        new = old[:at] + text + "\n" + old[at:]
    write_text_atomic(path, new)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", type=Path,
                        default=Path(os.environ.get("CONICA_DATA", REPO.parent / "shared" / "data")))
    parser.add_argument("--output", type=Path, default=REPO / "docs" / "results.md")
    args = parser.parse_args(argv)
    if not args.data.is_dir():
        print(f"mrcal_side_by_side: no data folder at {args.data}", file=sys.stderr)
        return 1
    started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    load_avg, t0 = os.getloadavg()[0], time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        synth = synthetic_check(Path(tmp))
    print("\n".join(["sign check"] + rows_table(synth["rows"])), file=sys.stderr)
    results = []
    for s in SETS:
        start = time.perf_counter()
        models = TABLE_II_MODELS + (("pinhole",) if s.normal_lens else ()) + (FLEXIBLE_MODEL,)
        results.append((s.name, measure(load(args.data, s), models)))
        print("\n".join([s.name] + rows_table(results[-1][1])), f"\n{time.perf_counter() - start:.1f} s",
              file=sys.stderr, flush=True)
    write_section(args.output, section(synth, results, started, load_avg, time.perf_counter() - t0))
    print(f"wrote {args.output}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
