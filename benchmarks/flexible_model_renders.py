"""The splined model against EUCM on renders through a lens no closed form of EUCM's fits.

Issue 15: "Renders through a lens that no parametric model fits exactly (for
example a KB4 lens with strong higher-order terms, fitted with EUCM): the
flexible model's error against the truth at least 5x below EUCM's." The lens
is Kannala-Brandt (eq. 13 of Kannala and Brandt) with k1..k4 = 0.15, -0.05,
-0.02, 0.006, 195 degrees across its 470 px image circle: its distortion
profile has a turn that EUCM's two shape parameters cannot follow (converted
over 100 degrees, EUCM is 2.8 px RMS from it; conica.model_conversion). It
renders ``--frames`` checkerboard images (``conica synth``'s poses, in a
temporary folder), detects the corners, calibrates EUCM, the splined EUCM
and, for reference, the lens's own model KB4 on the same corners, and gives
each one's difference from the true lens over the covered region
(conica.covered.difference_from_truth: at infinity, after the best rotation
fitted on that region), median and 95th percentile, as the markdown table of
docs/results.md.

    PYTHONPATH=src python benchmarks/flexible_model_renders.py [--frames 40] [--seed 3]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from conica import MODELS, Checkerboard, camera_file
from conica.calib.calibrate import calibrate
from conica.covered import difference_from_truth
from conica.synth.dataset import render_dataset

#: The lens's distortion terms, and the ray angle (deg) it puts at the image circle's radius (px).
KB4_K = (0.15, -0.05, -0.02, 0.006)
CIRCLE = (97.5, 470.0)
MODELS_COMPARED = ("eucm", "eucm_spline", "kb4")


def true_lens():
    """The KB4 lens of the module text, its focal length putting CIRCLE's angle at CIRCLE's radius."""
    theta = np.radians(CIRCLE[0])
    f = CIRCLE[1] / (theta * (1 + sum(k * theta ** (2 * i + 2) for i, k in enumerate(KB4_K))))
    return MODELS["kb4"](fu=f, fv=0.999 * f, u0=640.7, v0=481.3, k1=KB4_K[0], k2=KB4_K[1], k3=KB4_K[2],
                         k4=KB4_K[3], size=(1280, 960))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=40)
    ap.add_argument("--seed", type=int, default=3)
    args = ap.parse_args()
    lens = true_lens()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        lens_file, images = Path(tmp) / "lens.yaml", Path(tmp) / "images"
        camera_file.save(lens, lens_file)
        render_dataset(lens_file, images, frames=args.frames, seed=args.seed)
        for model in MODELS_COMPARED:
            start = time.time()
            result = calibrate([images], Checkerboard(9, 6, 0.03), model=model, cross_validate=None, quiet=True)
            d = difference_from_truth(lens, result)
            rows.append((model, result.rms_px, d["median_px"], d["p95_px"], time.time() - start))
    eucm = rows[0][2]
    print(f"KB4 lens k = {KB4_K}, {args.frames} renders (seed {args.seed})\n")
    print("| model | RMS (px) | from the truth over the covered region: median (px) | p95 (px) "
          "| EUCM's median / this | time (s) |")
    print("|---|---:|---:|---:|---:|---:|")
    for model, rms, median, p95, seconds in rows:
        print(f"| {model} | {rms:.3f} | {median:.3f} | {p95:.3f} | {eucm / median:.1f}x | {seconds:.0f} |")


if __name__ == "__main__":
    main()
