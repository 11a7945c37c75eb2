"""How well a rig's extrinsics are determined by its data (issue 12): the
rotation and translation errors of synthetic stereo pairs with 0.3 px corner
noise against their truth, beside the rig solve's own covariance, as the
number of views grows; and OpenCV's cv2.fisheye.stereoCalibrate on the same
corners of a KB4 pair.

    python benchmarks/rig_accuracy.py [--frames 60,240,720] [--seeds 7,8,9]

The synthetic rigs are those of tests/calib/rig_synthetic.py (boards 0.35 m
away in directions spread over 90 degrees, whole boards only, 0.3 px
Gaussian noise per axis): an EUCM and a Double Sphere camera 0.12 m apart
turned 8 degrees, solved by ``calibrate_rig_observations`` from no guess.
"Predicted" is the RMS the covariance gives: sqrt(trace) of the rotation's
3 x 3 block (degrees) and of the translation's (mm). The peer row solves a
KB4 pair (the rig test's KB4 lens twice, the second with its centre moved)
with each camera's own cv2.fisheye.calibrate then
cv2.fisheye.stereoCalibrate with the intrinsics fixed, as OpenCV's samples
do, and again with them free, on the views both cameras saw whole; and,
as what the extrinsics alone would give, stereoCalibrate with the true
intrinsics held.

Prints Markdown.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "calib"))  # the rig tests' scene
from rig_synthetic import BOARD, board_in_rig, cameras, observe, pose, rot  # noqa: E402

import conica  # noqa: E402
from conica.calib.rig_calibrate import calibrate_rig_observations  # noqa: E402
from conica.transforms import rotation_from_quaternion  # noqa: E402

IDENTITY = np.array([1.0, 0, 0, 0, 0, 0, 0])
T_RIGHT = pose(rot([0, 1, 0], 8.0) @ rot([1, 0, 0], 1.0), np.array([-0.12, 0.004, 0.002]))
CRITERIA = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 200, 1e-10)


def angle_deg(R: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))))


def scene(seed: int, frames: int, lenses):
    rng = np.random.default_rng(seed)
    boards = [board_in_rig(rng, a) for a in rng.uniform(-40, 50, frames)]
    return {"left": observe(lenses[0], IDENTITY, boards, rng, "left"),
            "right": observe(lenses[1], T_RIGHT, boards, rng, "right")}


def conica_errors(obs, models):
    start = time.perf_counter()
    result = calibrate_rig_observations(obs, models, log=lambda m: None)
    seconds = time.perf_counter() - start
    got, C = result.rig.T_cam_rig[1], result.cameras[1].extrinsics_covariance
    R = rotation_from_quaternion(got[:4]) @ rotation_from_quaternion(T_RIGHT[:4]).T
    return {"rotation": angle_deg(R), "translation": 1e3 * float(np.linalg.norm(got[4:] - T_RIGHT[4:])),
            "rotation_sd": float(np.degrees(np.sqrt(np.trace(C[:3, :3])))),
            "translation_sd": 1e3 * float(np.sqrt(np.trace(C[3:, 3:]))), "s": seconds}


def intrinsic_matrix(camera) -> tuple:
    """(K, D) of a KB4 camera as cv2.fisheye takes them."""
    p = camera.params_dict()
    return (np.array([[p["fu"], 0.0, p["u0"]], [0.0, p["fv"], p["v0"]], [0.0, 0.0, 1.0]]),
            np.array([p["k1"], p["k2"], p["k3"], p["k4"]]))


def opencv_errors(obs, fix_intrinsic: bool, truth=None):
    left = {f.name[5:]: f for f in obs["left"].frames}
    right = {f.name[6:]: f for f in obs["right"].frames}
    names = sorted(set(left) & set(right))
    obj = [BOARD.points[left[n].ids].reshape(-1, 1, 3) for n in names]
    il = [left[n].corners_px.reshape(-1, 1, 2) for n in names]
    ir = [right[n].corners_px.reshape(-1, 1, 2) for n in names]
    size = obs["left"].image_size
    flags = cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC | cv2.fisheye.CALIB_FIX_SKEW
    start = time.perf_counter()
    try:
        if truth is None:
            _, K1, D1, _, _ = cv2.fisheye.calibrate(obj, il, size, None, None, flags=flags, criteria=CRITERIA)
            _, K2, D2, _, _ = cv2.fisheye.calibrate(obj, ir, size, None, None, flags=flags, criteria=CRITERIA)
        else:
            (K1, D1), (K2, D2) = (intrinsic_matrix(c) for c in truth)
        out = cv2.fisheye.stereoCalibrate(obj, il, ir, K1, D1, K2, D2, size, criteria=CRITERIA,
                                          flags=cv2.fisheye.CALIB_FIX_INTRINSIC if fix_intrinsic else
                                          cv2.fisheye.CALIB_FIX_SKEW)
    except cv2.error as e:
        return {"error": " ".join(str(e).split())[-120:]}
    R, T = np.asarray(out[5]), np.asarray(out[6]).ravel()  # X_right = R X_left + T, i.e. T_cam_rig of right
    return {"rotation": angle_deg(R @ rotation_from_quaternion(T_RIGHT[:4]).T),
            "translation": 1e3 * float(np.linalg.norm(T - T_RIGHT[4:])), "s": time.perf_counter() - start,
            "pairs": len(names)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", default="60,240,720", help="views per run, comma-separated")
    ap.add_argument("--seeds", default="7,8,9", help="scenes per view count, comma-separated")
    args = ap.parse_args(argv)
    eucm, ds, kb4 = cameras()
    seeds = [int(s) for s in args.seeds.split(",")]
    print("| pair | views | seed | rotation error (deg) | predicted RMS (deg) | translation error (mm) "
          "| predicted RMS (mm) | solve (s) |\n|---|---:|---:|---:|---:|---:|---:|---:|")
    for frames in (int(n) for n in args.frames.split(",")):
        for seed in seeds:
            e = conica_errors(scene(seed, frames, (eucm, ds)), {"left": "eucm", "right": "ds"})
            print(f"| EUCM + DS, conica | {frames} | {seed} | {e['rotation']:.4f} | {e['rotation_sd']:.4f} | "
                  f"{e['translation']:.3f} | {e['translation_sd']:.3f} | {e['s']:.1f} |", flush=True)
    kb4b = conica.KannalaBrandt4(**{**dict(zip(kb4.param_names, kb4.params)), "u0": 505.0, "v0": 390.0},
                                 size=kb4.size)
    frames = int(args.frames.split(",")[0])
    print("\n| pair | views | seed | tool | rotation error (deg) | translation error (mm) | s |\n"
          "|---|---:|---:|---|---:|---:|---:|")
    for seed in seeds:
        obs = scene(seed, frames, (kb4, kb4b))
        e = conica_errors(obs, "kb4")
        print(f"| KB4 + KB4 | {frames} | {seed} | conica rig, predicted {e['rotation_sd']:.4f} deg / "
              f"{e['translation_sd']:.3f} mm | {e['rotation']:.4f} | {e['translation']:.3f} | {e['s']:.1f} |")
        for fix, truth in ((True, None), (False, None), (True, (kb4, kb4b))):
            o = opencv_errors(obs, fix, truth)
            tool = ("cv2.fisheye.stereoCalibrate, intrinsics fixed at the truth" if truth else
                    f"cv2.fisheye.stereoCalibrate, intrinsics {'fixed' if fix else 'free'}")
            if "error" in o:
                print(f"| KB4 + KB4 | {frames} | {seed} | {tool}: failed, {o['error']} | | | |")
            else:
                print(f"| KB4 + KB4 | {frames} | {seed} | {tool} ({o['pairs']} shared views) | "
                      f"{o['rotation']:.4f} | {o['translation']:.3f} | {o['s']:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
