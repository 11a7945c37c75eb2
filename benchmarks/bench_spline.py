"""The splined model's speed per point beside EUCM's, through the Python batch calls.

``eucm_spline`` (tests/fixtures/models.json's fisheye190_ripple sample) and
the EUCM camera it contains, 1,000,000 directions within its field and their
pixels; wall time per point of ``project`` and ``unproject`` (the core's
batch API, conica/batch.hpp: EUCM's vector kernels, the splined model's
scalar code on every row, split across the cores), median of 7 calls after
one warm-up, and the same with ``jacobians=True`` (project on 10,000 points:
the splined model's parameter Jacobian is 4.7 kB a point).

    PYTHONPATH=src python benchmarks/bench_spline.py

Results: docs/benchmarks.md, "The splined model".
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np

from conica import MODELS

FIXTURES = Path(__file__).resolve().parents[1] / "tests" / "fixtures" / "models.json"
N = 1_000_000
REPEATS = 7


#: Points of the calls with Jacobians (eucm_spline's d_uv_d_params is 2 x 295 doubles a point).
N_JACOBIANS = 10_000


def _median_ns(call, points: int) -> float:
    """Median wall time per point of ``call`` on ``points`` points, in ns."""
    call()
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return float(np.median(times)) / points * 1e9


def main() -> None:
    sample = json.loads(FIXTURES.read_text())["models"]["eucm_spline"]["samples"][0]
    spline = MODELS["eucm_spline"].from_params(sample["params"], size=sample["size"])
    eucm = MODELS["eucm"].from_params(sample["params"][:6], size=sample["size"])
    theta_max = spline.params_dict()["theta_max"]
    rng = np.random.default_rng(0)
    cos_theta = 1 - (1 - np.cos(theta_max * 0.999)) * rng.random(N)
    phi = rng.uniform(0, 2 * np.pi, N)
    sin_theta = np.sqrt(1 - cos_theta ** 2)
    X = np.stack([sin_theta * np.cos(phi), sin_theta * np.sin(phi), cos_theta], axis=1) * rng.uniform(0.5, 5, (N, 1))
    print(f"{N} points, {os.cpu_count()} cores; ns per point, median of {REPEATS}")
    print("| model | project | project + Jacobians | unproject | unproject + Jacobian |")
    print("|---|---|---|---|---|")
    for name, cam in (("eucm", eucm), ("eucm_spline", spline)):
        print(f"| `{name}` | " + " | ".join(f"{t:.1f}" for t in _row(cam, X)) + " |")


def _row(cam, X: np.ndarray) -> list:
    """ns per point of project, project with Jacobians, unproject, unproject with its Jacobian."""
    uv, ok = cam.project(X)
    assert ok.all(), cam.model
    few = X[:N_JACOBIANS]
    return [_median_ns(lambda: cam.project(X), N), _median_ns(lambda: cam.project(few, jacobians=True), N_JACOBIANS),
            _median_ns(lambda: cam.unproject(uv), N), _median_ns(lambda: cam.unproject(uv, jacobians=True), N)]


if __name__ == "__main__":
    main()
