"""Synthetic board images with ground truth (docs/synthetic.md).

>>> import conica.synth as synth
>>> truth = synth.render_dataset("fisheye185", "out-folder", frames=30)  # doctest: +SKIP

- :func:`render_board` / :class:`Renderer`: ray-cast a checkerboard through
  any camera model, anti-aliased, blurred, lit unevenly and noisy.
- :func:`sample_poses`: board poses that cover the field of view.
- :mod:`conica.synth.presets`: lenses like real ones (:data:`PRESETS`).
- :func:`render_dataset`: images plus ``truth.json`` in a folder;
  :func:`load_truth` reads it back.
"""

from . import presets
from .dataset import DEFAULT_BOARD, render_dataset
from .lens import Lens, lens_from_camera_file
from .poses import PoseLimits, pose_problem, sample_poses
from .presets import PRESETS, preset, resolve_lens
from .render import Appearance, Renderer, render_board
from .truth import FrameTruth, Truth, TruthFileError, load_truth, write_truth

__all__ = [
    "Appearance", "DEFAULT_BOARD", "FrameTruth", "Lens", "PRESETS", "PoseLimits", "Renderer", "Truth",
    "TruthFileError", "lens_from_camera_file", "load_truth", "pose_problem", "preset", "presets", "render_board",
    "render_dataset", "resolve_lens", "sample_poses", "write_truth",
]
