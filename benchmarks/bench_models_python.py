"""conica's Python batch calls against the libraries a user would pick instead.

For each camera of bench_models.cpp, one million points in front of the camera
whose pixels fall inside the image are projected, and their pixels
unprojected, by conica and by a peer: pycolmap's EUCM (``img_from_cam``,
``cam_from_img``), OpenCV's ``omnidir`` (UCM, UCM-D), ``fisheye`` (KB4) and
``projectPoints`` / ``undistortPoints`` (pinhole). All calls run in the same
process on the same arrays; conica's call and its peer's alternate, so that
both see the same machine (memory bandwidth on a shared VM drifts within
seconds), and each call's time is the median wall time of its repeats after
one warm-up, what the caller waits. conica splits batches this
large across the cores (pycolmap and OpenCV's calls run on one thread), so
the table also gives conica's time on one core (the same call in chunks of
2^14 points, below the size at which it starts threads). The outputs are compared, so that a row
only counts if both sides computed the same thing.

Run it alone to print the table; run_models.py writes it to docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time
from typing import Callable, List, Optional

import cv2
import numpy as np
import pycolmap

import conica
from conica import _core

N_POINTS = 1_000_000
REPEATS = 9
SEED = 2016
DEPTH_RANGE_M = (0.5, 20.0)
# pycolmap's cam_from_img and OpenCV's undistortPoints return (x/z, y/z), so
# every point is kept in front of the camera, with a margin to z = 0.
MAX_RAY_ANGLE_RAD = np.radians(85.0)
# Agreement: closed forms in double precision agree to rounding (~1e-12 px);
# iterative inverses stop at conica's 1e-10 px and OpenCV's criteria below,
# both far inside these bounds, while any formula mismatch is far outside.
PIXEL_TOLERANCE = 1e-6
RAY_TOLERANCE_RAD = 1e-8
# OpenCV's pinhole undistortPoints runs 5 iterations unless told otherwise;
# this asks it to converge like conica (1e-10 px, conica's iterative.hpp).
CV_CONVERGED = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-10)
# The target: conica's batch calls at least this much faster than pycolmap's EUCM.
EUCM_SPEEDUP_TARGET = 4.0

_TUMVI_XI = 0.6291 / (1 - 0.6291)  # the UCM nearest the TUM-VI EUCM (bench_models.cpp)

# The cameras of bench_models.cpp (whose comments give their sources).
CAMERAS = {
    "eucm": conica.EUCM(fu=191.148, fv=191.132, u0=254.959, v0=256.882, alpha=0.6291, beta=1.0418,
                        size=(512, 512)),
    "ucm": conica.UCM(fu=191.148 * (1 + _TUMVI_XI), fv=191.132 * (1 + _TUMVI_XI), u0=254.959, v0=256.882,
                      xi=_TUMVI_XI, size=(512, 512)),
    "ucmd": conica.UCMD(fu=191.148 * (1 + _TUMVI_XI), fv=191.132 * (1 + _TUMVI_XI), u0=254.959, v0=256.882,
                        xi=_TUMVI_XI, k1=-0.05, k2=0.01, k3=0.0, k4=2e-4, k5=-1e-4, size=(512, 512)),
    "kb4": conica.KannalaBrandt4(fu=558.478, fv=560.507, u0=620.459, v0=381.939, k1=-0.0014613,
                                 k2=-0.0032986, k3=0.0060576, k4=-0.0037421, size=(1280, 800)),
    "pinhole": conica.Pinhole(fu=535.91573, fv=535.91573, u0=342.28315, v0=235.57083, k1=-0.26637261,
                              k2=-0.038588899, p1=0.0017831947, p2=-0.00028122100, k3=0.23839153, k4=0.0,
                              k5=0.0, k6=0.0, size=(640, 480)),
}


@dataclasses.dataclass
class Row:
    """One timed comparison: conica's call and the peer's on the same input."""

    model: str
    operation: str
    peer: str
    conica_ns: float  # per point
    peer_ns: float
    max_difference: float
    unit: str
    tolerance: float
    target_speedup: Optional[float] = None
    conica_one_core_ns: Optional[float] = None  # the same call in chunks that run on one thread
    isa: Optional[str] = None  # the batch ISA forced for conica's call (conica._core.set_batch_isa); None: default

    @property
    def agrees(self) -> bool:
        return bool(self.max_difference <= self.tolerance)  # False for NaN

    @property
    def speedup(self) -> float:
        return self.peer_ns / self.conica_ns

    @property
    def passed(self) -> Optional[bool]:
        if self.target_speedup is None:
            return None
        return self.agrees and self.speedup >= self.target_speedup


@dataclasses.dataclass
class Workload:
    points: np.ndarray  # (n, 3), camera frame
    pixels: np.ndarray  # (n, 2), the points' pixels


def make_workload(cam: conica.CameraModel, n: int, rng: np.random.Generator) -> Workload:
    """Pixels drawn uniformly over the image whose rays are valid and within
    MAX_RAY_ANGLE_RAD of the axis, and points at random depths on those rays."""
    width, height = cam.size
    chunks_px, chunks_rays, have = [], [], 0
    while have < n:
        uv = np.column_stack([rng.uniform(-0.5, width - 0.5, n), rng.uniform(-0.5, height - 0.5, n)])
        rays, valid = cam.unproject(uv)
        keep = valid & (rays[:, 2] > np.cos(MAX_RAY_ANGLE_RAD))
        chunks_px.append(uv[keep])
        chunks_rays.append(rays[keep])
        have += int(keep.sum())
    pixels = np.concatenate(chunks_px)[:n]
    rays = np.concatenate(chunks_rays)[:n]
    points = rays * rng.uniform(*DEPTH_RANGE_M, size=(n, 1))
    return Workload(np.ascontiguousarray(points), np.ascontiguousarray(pixels))


def time_ns_per_point(*calls: Callable[[], object], n: int, repeats: int) -> List[float]:
    """Median wall time per point, in ns, of each call; the calls take turns,
    one of each per round, so that a drift of the machine reaches them all."""
    for call in calls:
        call()  # warm-up: first-touch of caches and lazily bound code
    times: List[List[float]] = [[] for _ in calls]
    for _ in range(repeats):
        for call, own in zip(calls, times):
            start = time.perf_counter()
            call()
            own.append(time.perf_counter() - start)
    return [statistics.median(own) * 1e9 / n for own in times]


ONE_CORE_CHUNK = 1 << 14  # below conica's threading threshold (2^15 rows per thread)


def on_one_core(method: Callable, data: np.ndarray) -> Callable[[], object]:
    """The batch call `method(data)` made in chunks small enough to run on one thread."""
    return lambda: [method(data[s:s + ONE_CORE_CHUNK]) for s in range(0, len(data), ONE_CORE_CHUNK)]


def rays_from_normalized(xy: np.ndarray) -> np.ndarray:
    """Unit rays through (x/z, y/z) on the plane z = 1."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    p = np.column_stack([xy, np.ones(len(xy))])
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def pixel_difference(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(np.asarray(a).reshape(-1, 2) - np.asarray(b).reshape(-1, 2))))


def ray_difference(a: np.ndarray, b: np.ndarray) -> float:
    """Largest angle between corresponding unit rays (the chord, exact to O(angle^3))."""
    return float(np.max(np.linalg.norm(a - b, axis=1)))


def camera_matrix(cam: conica.CameraModel) -> np.ndarray:
    fu, fv, u0, v0 = cam.params[:4]
    return np.array([[fu, 0.0, u0], [0.0, fv, v0], [0.0, 0.0, 1.0]])


def compare_eucm(cam, w: Workload, repeats: int, isa: Optional[str] = None) -> List[Row]:
    """conica's EUCM against pycolmap's, with the batch ISA `isa` forced (None: the default)."""
    if isa is None:
        return _compare_eucm(cam, w, repeats, None)
    before = _core.batch_isa()
    _core.set_batch_isa(isa)
    try:
        return _compare_eucm(cam, w, repeats, isa)
    finally:
        _core.set_batch_isa(before)


def _compare_eucm(cam, w: Workload, repeats: int, isa: Optional[str]) -> List[Row]:
    colmap = pycolmap.Camera(model="EUCM", width=cam.size[0], height=cam.size[1], params=list(cam.params))
    n, peer = len(w.points), f"pycolmap {pycolmap.__version__} EUCM"
    uv_peer = colmap.img_from_cam(w.points)
    uv_conica, _ = cam.project(w.points)
    rays_conica, _ = cam.unproject(w.pixels)
    project_ns, colmap_project_ns, one_core_project_ns = time_ns_per_point(
        lambda: cam.project(w.points), lambda: colmap.img_from_cam(w.points),
        on_one_core(cam.project, w.points), n=n, repeats=repeats)
    unproject_ns, colmap_unproject_ns, one_core_unproject_ns = time_ns_per_point(
        lambda: cam.unproject(w.pixels), lambda: colmap.cam_from_img(w.pixels),
        on_one_core(cam.unproject, w.pixels), n=n, repeats=repeats)
    return [
        Row("eucm", "project", peer + " img_from_cam", project_ns, colmap_project_ns,
            pixel_difference(uv_conica, uv_peer), "px", PIXEL_TOLERANCE, EUCM_SPEEDUP_TARGET,
            one_core_project_ns, isa),
        Row("eucm", "unproject", peer + " cam_from_img", unproject_ns, colmap_unproject_ns,
            ray_difference(rays_conica, rays_from_normalized(colmap.cam_from_img(w.pixels))), "rad",
            RAY_TOLERANCE_RAD, EUCM_SPEEDUP_TARGET, one_core_unproject_ns, isa),
    ]


def opencv_project_rows(model: str, cam, w: Workload, peer: str, project: Callable[[], tuple],
                        repeats: int) -> List[Row]:
    """project and project + Jacobians against one OpenCV projectPoints call:
    OpenCV's Python binding always computes its Jacobian (2n x 10 or more)."""
    n = len(w.points)
    uv_peer = project()[0]
    uv_conica, _ = cam.project(w.points)
    conica_ns, conica_jacobians_ns, peer_ns = time_ns_per_point(
        lambda: cam.project(w.points), lambda: cam.project(w.points, jacobians=True), project,
        n=n, repeats=repeats)
    diff = pixel_difference(uv_conica, uv_peer)
    return [
        Row(model, "project", peer, conica_ns, peer_ns, diff, "px", PIXEL_TOLERANCE),
        Row(model, "project + Jacobians", peer, conica_jacobians_ns, peer_ns, diff, "px", PIXEL_TOLERANCE),
    ]


def unproject_row(model: str, cam, w: Workload, peer: str, unproject: Callable[[], np.ndarray],
                  repeats: int) -> Row:
    n = len(w.points)
    rays_conica, _ = cam.unproject(w.pixels)
    conica_ns, peer_ns = time_ns_per_point(lambda: cam.unproject(w.pixels), unproject, n=n, repeats=repeats)
    return Row(model, "unproject", peer, conica_ns, peer_ns,
               ray_difference(rays_conica, rays_from_normalized(unproject())), "rad", RAY_TOLERANCE_RAD)


def compare_omnidir(model: str, cam, w: Workload, repeats: int) -> List[Row]:
    K = camera_matrix(cam)
    xi = np.array([[cam.params[4]]])
    if model == "ucm":
        D = np.zeros((1, 4))
    else:  # conica's k4, k5 are omnidir's p1, p2; omnidir has no k3 (zero here)
        k1, k2, k3, p1, p2 = cam.params[5:]
        if k3 != 0.0:
            raise ValueError(f"CAMERAS['{model}']: k3 = {k3} must be 0, cv2.omnidir has no k3")
        D = np.array([[k1, k2, p1, p2]])
    X = w.points.reshape(1, -1, 3)
    uv = w.pixels.reshape(1, -1, 2)
    zero = np.zeros(3)
    peer = "cv2.omnidir"
    rows = opencv_project_rows(model, cam, w, peer + ".projectPoints",
                               lambda: cv2.omnidir.projectPoints(X, zero, zero, K, float(xi[0, 0]), D), repeats)
    rows.append(unproject_row(model, cam, w, peer + ".undistortPoints",
                              lambda: cv2.omnidir.undistortPoints(uv, K, D, xi, np.eye(3)), repeats))
    return rows


def compare_fisheye(cam, w: Workload, repeats: int) -> List[Row]:
    K = camera_matrix(cam)
    D = np.array(cam.params[4:])
    X = w.points.reshape(-1, 1, 3)
    uv = w.pixels.reshape(-1, 1, 2)
    zero = np.zeros(3)
    rows = opencv_project_rows("kb4", cam, w, "cv2.fisheye.projectPoints",
                               lambda: cv2.fisheye.projectPoints(X, zero, zero, K, D), repeats)
    rows.append(unproject_row("kb4", cam, w, "cv2.fisheye.undistortPoints",
                              lambda: cv2.fisheye.undistortPoints(uv, K, D), repeats))
    return rows


def compare_pinhole(cam, w: Workload, repeats: int) -> List[Row]:
    K = camera_matrix(cam)
    k1, k2, p1, p2, k3, k4, k5, k6 = cam.params[4:]
    D = np.array([k1, k2, p1, p2, k3, k4, k5, k6])
    X = w.points.reshape(-1, 1, 3)
    uv = w.pixels.reshape(-1, 1, 2)
    zero = np.zeros(3)
    rows = opencv_project_rows("pinhole", cam, w, "cv2.projectPoints",
                               lambda: cv2.projectPoints(X, zero, zero, K, D), repeats)
    rows.append(unproject_row("pinhole", cam, w, "cv2.undistortPoints, converged",
                              lambda: cv2.undistortPoints(uv, K, D, criteria=CV_CONVERGED), repeats))
    rows.append(unproject_row("pinhole", cam, w, "cv2.undistortPoints, 5 iterations (its default)",
                              lambda: cv2.undistortPoints(uv, K, D), repeats))
    return rows


def measure(n: int = N_POINTS, repeats: int = REPEATS) -> List[Row]:
    """Every comparison, on n points per camera, each call timed `repeats` times."""
    cv2.setNumThreads(1)  # conica and pycolmap run these loops on one thread
    rng = np.random.default_rng(SEED)
    work = {name: make_workload(cam, n, rng) for name, cam in CAMERAS.items()}
    rows = compare_eucm(CAMERAS["eucm"], work["eucm"], repeats)
    # What a CPU with a narrower vector unit gets: the same calls with each narrower batch ISA forced.
    for isa in _core.available_batch_isas()[:-1]:
        rows += compare_eucm(CAMERAS["eucm"], work["eucm"], repeats, isa)
    for model in ("ucm", "ucmd"):
        rows += compare_omnidir(model, CAMERAS[model], work[model], repeats)
    rows += compare_fisheye(CAMERAS["kb4"], work["kb4"], repeats)
    rows += compare_pinhole(CAMERAS["pinhole"], work["pinhole"], repeats)
    return rows


def versions() -> dict:
    return {"python": sys.version.split()[0], "numpy": np.__version__, "opencv": cv2.__version__,
            "pycolmap": pycolmap.__version__, "conica": getattr(conica, "__version__", "unknown")}


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=N_POINTS, help="points per camera (default 1e6)")
    parser.add_argument("--repeats", type=int, default=REPEATS, help="timed repeats per call (median)")
    args = parser.parse_args(argv)
    if args.points < 1 or args.repeats < 1:
        parser.error("--points and --repeats must be >= 1")
    print(" ".join(f"{k} {v}" for k, v in versions().items()))
    for r in measure(args.points, args.repeats):
        verdict = "" if r.passed is None else ("PASS" if r.passed else "FAIL")
        operation = r.operation + (f" ({r.isa})" if r.isa else "")
        print(f"{r.model:8} {operation:20} conica {r.conica_ns:8.2f} ns  {r.peer:40} {r.peer_ns:8.2f} ns"
              f"  x{r.speedup:5.2f}  max diff {r.max_difference:.1e} {r.unit}"
              f" {'agrees' if r.agrees else 'DIFFERS'} {verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
