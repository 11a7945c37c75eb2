"""Timing of the synthetic renderer (conica.synth), per preset.

    python benchmarks/bench_render.py [--repeat 5] [--supersample 3] [--output FILE] [--build-dir DIR]

For each lens preset it reports, in seconds (best of ``--repeat``):
  setup   Renderer(...): unprojecting every sub-pixel through the true model
          (one batch call) and the per-pixel lighting tables; done once per
          camera, however many frames follow;
  frame   Renderer.render: one image at a pose from sample_poses;
  single  render_board: setup and one frame, what a lone call costs.
The target (issue 4) is under 1 s for a 1296 x 966 image with 3 x 3
supersampling. ``--output`` writes the Markdown body for
benchmarks/run_all.py (which also passes ``--build-dir``, unused here);
without it the table goes to stdout.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from conica.synth import DEFAULT_BOARD, PRESETS, Renderer, preset, render_board, sample_poses


def best_of(repeat: int, fn) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


TARGET_S = 1.0  # issue 4: a 1296 x 966 image with 3 x 3 supersampling in under 1 s
TARGET_PRESET = "fisheye185"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--supersample", type=int, default=3)
    parser.add_argument("--output", type=Path, help="write the Markdown body here instead of stdout")
    parser.add_argument("--build-dir", help="unused: this benchmark needs only the installed package")
    args = parser.parse_args()
    lines = [
        f"Best of {args.repeat}, {args.supersample} x {args.supersample} supersampling. `setup` unprojects "
        "every sub-pixel (one batch call) and builds the lighting tables, once per camera; `frame` renders "
        "one image at a pose from `sample_poses`; `single` is `render_board`, setup and one frame, what a "
        "lone call costs.",
        "",
        "| preset | image | setup, s | frame, s | single, s | target | |",
        "|---|---|---:|---:|---:|---|---|",
    ]
    for name in PRESETS:
        lens = preset(name)
        T = sample_poses(lens.camera, DEFAULT_BOARD, 1, rng=0, max_angle=lens.half_fov)[0]
        setup = best_of(args.repeat, lambda lens=lens: Renderer(lens.camera, args.supersample, lens.half_fov))
        renderer = Renderer(lens.camera, args.supersample, lens.half_fov)
        frame = best_of(args.repeat, lambda renderer=renderer, T=T: renderer.render(DEFAULT_BOARD, T, rng=1))
        single = best_of(args.repeat, lambda lens=lens, T=T: render_board(
            lens.camera, DEFAULT_BOARD, T, args.supersample, max_angle=lens.half_fov, rng=1))
        w, h = lens.camera.size
        target, verdict = "", ""
        if name == TARGET_PRESET and args.supersample == 3:
            target, verdict = f"single < {TARGET_S:g} s", "PASS" if single < TARGET_S else "FAIL"
        lines.append(f"| {name} | {w} x {h} | {setup:.3f} | {frame:.3f} | {single:.3f} | {target} | {verdict} |")
    text = "\n".join(lines) + "\n"
    if args.output:
        args.output.write_text(text)
    else:
        print(text, end="")


if __name__ == "__main__":
    main()
