"""Time the calibration solve (the paper's eq. 52) against OpenCV's on the same corners.

    python benchmarks/bench_solver.py [--frames 40] [--repeats 7] [--output FILE] [--build-dir DIR]

The corners are synthetic (no detection): a 9 x 6 board of 25 mm squares
seen from `--frames` poses spread over the field of view of the
``fisheye185`` lens (conica.synth: EUCM alpha 0.63, beta 1.02 at 1296 x 966,
the paper's FE185C057HA-1), projected exactly and given 0.3 px of Gaussian
noise, all seeded.

conica: each model is first fitted once (untimed) from a rough start given
below; the timed solves start from that fit moved as an automatic initial
approximation would leave it (focal lengths -5 %, principal point +8 px,
every board turned by 1 degree and moved by 1 cm). ``solve`` is the time of
ceres::Solve alone (the issue's target: < 0.1 s for EUCM on 40 frames);
``call`` is the whole binding call, covariance included. OpenCV's
``cv2.omnidir.calibrate`` (Mei's UCM with k1 k2 p1 p2) and
``cv2.fisheye.calibrate`` (KB4) are timed on the same corners, once each
(they take seconds), with their own initialisation; cv2.fisheye also with
the intrinsic guess it needs on these corners (fu = fv = 298, the image
centre). conica's times are medians over `--repeats` runs. RMS is OpenCV's:
sqrt(mean |r|^2) over corners.

``--output`` writes the Markdown body for benchmarks/run_all.py (which passes
``--build-dir``; this script needs no build of its own). Exits non-zero if
conica's solve fails or misses its target.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Callable, Dict, List, Tuple

import numpy as np

import conica
from conica import _core
from conica.synth import sample_poses
from conica.synth.presets import preset
from conica.transforms import transform

BOARD = conica.Checkerboard(cols=9, rows=6, square=0.025)
NOISE_PX = 0.3
TARGET_S = 0.1  # issue 3: EUCM, 40 frames of a 9 x 6 board

# A rough start per model, for the untimed first fit. From the true EUCM
# (fu 298, alpha 0.63, beta 1.02): UCM with xi = alpha / (1 - alpha) and
# fu / (1 - alpha) (the paper's EUCM-UCM relation at beta = 1); DS with xi = 0
# is EUCM with beta = 1; KB4 with k = 0 is equidistant, with the axis focal.
ROUGH_START: Dict[str, List[float]] = {
    "eucm": [298, 298, 648, 483, 0.5, 1.0],
    "ucm": [805, 805, 648, 483, 1.7],
    "ucmd": [805, 805, 648, 483, 1.7, 0, 0, 0, 0, 0],
    "ds": [298, 298, 648, 483, 0.0, 0.63],
    "kb4": [298, 298, 648, 483, 0, 0, 0, 0],
}


def make_corners(n_frames: int, seed: int):
    """Poses (F, 7) qw..tz and noisy corners (F, P, 2) through the fisheye185 lens."""
    lens = preset("fisheye185")
    rng = np.random.default_rng(seed)
    poses = sample_poses(lens.camera, BOARD, n_frames, rng, max_angle=lens.half_fov)
    X = np.stack([transform(T, BOARD.points) for T in poses])
    uv, valid = lens.camera.project(X)
    assert valid.all()
    return lens.camera.size, poses, uv + NOISE_PX * rng.standard_normal(uv.shape)


def moved(params: np.ndarray, poses: np.ndarray, seed: int) -> Tuple[np.ndarray, np.ndarray]:
    """A start as an automatic initial approximation would leave it."""
    rng = np.random.default_rng(seed)
    p = params.copy()
    p[:2] *= 0.95
    p[2:4] += 8.0
    out = poses.copy()
    for pose in out:
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        dq = np.r_[np.cos(0.0087), np.sin(0.0087) * axis]  # 1 degree
        w1, v1, w2, v2 = dq[0], dq[1:], pose[0], pose[1:4]
        pose[:4] = np.r_[w1 * w2 - v1 @ v2, w1 * v2 + w2 * v1 + np.cross(v1, v2)]
        step = rng.standard_normal(3)
        pose[4:] += 0.01 * step / np.linalg.norm(step)
    return p, out


def median_time(run: Callable[[], object], repeats: int) -> Tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = run()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def bench_conica(model: str, poses, uv, repeats: int, threads: int) -> Dict[str, object]:
    n_frames, n_points = uv.shape[:2]
    keys = np.zeros((n_frames * n_points, 4), dtype=np.int32)
    keys[:, 1] = np.repeat(np.arange(n_frames), n_points)
    keys[:, 3] = np.tile(np.arange(n_points), n_frames)
    cls = conica.MODELS[model]

    def solve(params, start_poses):
        r = _core.solve(cameras=[cls.from_params(params)._impl], fixed=[["k3"] if model == "ucmd" else []],
                        T_cam_rig=np.array([[1.0, 0, 0, 0, 0, 0, 0]]), targets=[BOARD.points], num_frames=n_frames,
                        keys=keys, uv=uv.reshape(-1, 2), T_rig_target=start_poses, threads=threads)
        r["params"] = np.asarray(r["cameras"][0].params)
        return r

    fit = solve(np.array(ROUGH_START[model], float), poses)
    if not fit["converged"]:
        raise RuntimeError(f"{model}: the untimed first fit did not converge: {fit['message']}")
    start, start_poses = moved(fit["params"], fit["T_rig_target"], seed=7)
    solves: List[float] = []

    def run():
        r = solve(start, start_poses)
        solves.append(r["solve_s"])
        return r

    call_s, r = median_time(run, repeats)
    if not r["converged"]:
        raise RuntimeError(f"{model}: the timed solve did not converge: {r['message']}")
    rms = float(np.sqrt(np.mean(np.sum(r["residuals"] ** 2, axis=1))))
    return dict(solve_s=float(np.median(solves)), call_s=call_s, iterations=r["iterations"], rms=rms)


OPENCV_RUNS = ("cv2.omnidir.calibrate", "cv2.fisheye.calibrate", "cv2.fisheye.calibrate, intrinsic guess")


def bench_opencv(name: str, size, uv) -> Dict[str, object]:
    import cv2

    obj = [BOARD.points.reshape(-1, 1, 3).astype(np.float64)] * len(uv)
    img = [u.reshape(-1, 1, 2).astype(np.float64) for u in uv]
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 200, 1e-8)
    if name == "cv2.omnidir.calibrate":
        def run():
            return cv2.omnidir.calibrate(obj, img, size, None, None, None, cv2.omnidir.CALIB_FIX_SKEW, criteria)[0]
    else:
        flags = cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC | cv2.fisheye.CALIB_FIX_SKEW
        guess = name.endswith("guess")
        if guess:
            flags |= cv2.fisheye.CALIB_USE_INTRINSIC_GUESS

        def run():
            K = np.array([[298.0, 0, (size[0] - 1) / 2], [0, 298.0, (size[1] - 1) / 2], [0, 0, 1]])
            return cv2.fisheye.calibrate(obj, img, size, K if guess else None, np.zeros((4, 1)) if guess else None,
                                         flags=flags, criteria=criteria)[0]
    try:
        t, rms = median_time(run, 1)
    except cv2.error as e:
        return dict(failed=str(e).strip().splitlines()[-1])
    return dict(call_s=t, rms=float(rms))


def report(frames: int, repeats: int) -> Tuple[str, bool]:
    size, poses, uv = make_corners(frames, 2016)
    lines = [
        f"Synthetic corners: {frames} frames of a 9 x 6 board over the whole field of the `fisheye185` "
        f"lens (EUCM, 1296 x 966, 185 degrees), {NOISE_PX} px noise. conica: medians of {repeats} runs; "
        "`solve` is ceres::Solve only, `call` the whole call (covariance included). OpenCV: one run "
        "each, its initialisation included. RMS: sqrt(mean |r|^2) over corners, as OpenCV reports it.",
        "",
        "| solver | threads | iterations | solve (s) | call (s) | RMS (px) |",
        "|---|---|---|---|---|---|",
    ]
    eucm = {}
    for model in ROUGH_START:
        for threads in ((1, 2) if model == "eucm" else (2,)):
            r = bench_conica(model, poses, uv, repeats, threads)
            if model == "eucm":
                eucm[threads] = r
            lines.append(f"| conica {model} | {threads} | {r['iterations']} | {r['solve_s']:.4f} | "
                         f"{r['call_s']:.4f} | {r['rms']:.3f} |")
    opencv = {name: bench_opencv(name, size, uv) for name in OPENCV_RUNS}
    for name, r in opencv.items():
        if "failed" in r:
            lines.append(f"| {name} | 1 | | | failed: {r['failed']} | |")
        else:
            lines.append(f"| {name} | 1 | | | {r['call_s']:.4f} | {r['rms']:.3f} |")
    solve_s = eucm[2]["solve_s"]
    ok = solve_s < TARGET_S
    lines += ["", f"- Target: EUCM solve < {TARGET_S} s for 40 frames: {solve_s:.4f} s with 2 threads, "
              f"{'PASS' if ok else 'FAIL'}" + ("" if frames == 40 else f" (measured with {frames} frames)") + "."]
    for name, r in opencv.items():
        if "failed" not in r:
            lines.append(f"- conica EUCM's whole call is {r['call_s'] / eucm[2]['call_s']:.0f}x faster than {name}.")
    return "\n".join(lines) + "\n", ok


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--output", type=Path, help="write the Markdown body here instead of stdout")
    parser.add_argument("--build-dir", help="ignored (benchmarks/run_all.py passes it to every script)")
    args = parser.parse_args(argv)
    try:
        text, ok = report(args.frames, args.repeats)
    except RuntimeError as e:
        print(f"bench_solver: {e}", file=sys.stderr)
        return 1
    if args.output:
        args.output.write_text(text)
    else:
        print(text, end="")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
