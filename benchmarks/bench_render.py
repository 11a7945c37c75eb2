"""Timing of the synthetic renderer (conica.synth), per preset.

    python benchmarks/bench_render.py [--repeat 5] [--supersample 3]

For each lens preset it reports, in seconds (best of ``--repeat``):
  setup   Renderer(...): unprojecting every sub-pixel through the true model
          (one batch call) and the per-pixel lighting tables; done once per
          camera, however many frames follow;
  frame   Renderer.render: one image at a pose from sample_poses;
  single  render_board: setup and one frame, what a lone call costs.
The target (issue 4) is under 1 s for a 1296 x 966 image with 3 x 3
supersampling. Prints the machine and the date so results can be compared.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import time

import numpy as np

from conica.synth import DEFAULT_BOARD, PRESETS, Renderer, preset, render_board, sample_poses


def best_of(repeat: int, fn) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--supersample", type=int, default=3)
    args = parser.parse_args()
    print(f"# {platform.node()} {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python {platform.python_version()}, numpy {np.__version__}, {datetime.date.today()}")
    print(f"{'preset':<11} {'image':>10} {'ss':>3} {'setup s':>8} {'frame s':>8} {'single s':>9}")
    for name in PRESETS:
        lens = preset(name)
        T = sample_poses(lens.camera, DEFAULT_BOARD, 1, rng=0, max_angle=lens.half_fov)[0]
        setup = best_of(args.repeat, lambda: Renderer(lens.camera, args.supersample, lens.half_fov))
        renderer = Renderer(lens.camera, args.supersample, lens.half_fov)
        frame = best_of(args.repeat, lambda: renderer.render(DEFAULT_BOARD, T, rng=1))
        single = best_of(args.repeat, lambda: render_board(lens.camera, DEFAULT_BOARD, T, args.supersample,
                                                           max_angle=lens.half_fov, rng=1))
        w, h = lens.camera.size
        print(f"{name:<11} {w:>4} x {h:<4} {args.supersample:>3} {setup:8.3f} {frame:8.3f} {single:9.3f}")


if __name__ == "__main__":
    main()
