"""Corner observations: what the calibration solves from.

A :class:`Frame` is one view of the board: the ids of the corners seen and
their pixels. :class:`Observations` holds the frames of one camera with the
image size and the board. Observations are keyed by (frame, board point id),
so partial views (ChArUco, AprilGrid, BabelCalib's corner files) fit the same
shape as full checkerboard detections.

A frame that repeats an earlier frame's ids and corners exactly (a copy of
an image, the same corner file named twice) is the same view, not another
one: :meth:`Observations.without_copies` keeps the first.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Dict, List, Tuple

import numpy as np

from ..targets import Checkerboard

__all__ = ["Frame", "Observations"]


@dataclass
class Frame:
    name: str  #: the image (or corner file) it came from
    ids: np.ndarray  #: (K,) int, board point ids
    corners_px: np.ndarray  #: (K, 2) float64 pixels

    def __post_init__(self) -> None:
        self.ids = np.asarray(self.ids, dtype=np.int64).reshape(-1)
        self.corners_px = np.asarray(self.corners_px, dtype=np.float64).reshape(-1, 2)
        if self.ids.shape[0] != self.corners_px.shape[0]:
            raise ValueError(f"{self.name}: {self.ids.shape[0]} ids but {self.corners_px.shape[0]} corners")


@dataclass
class Observations:
    image_size: Tuple[int, int]  #: (width, height) pixels
    board: Checkerboard
    frames: List[Frame]
    #: Files that were named but could not be used, and why (not an image, another size, ...).
    skipped: Dict[str, str] = field(default_factory=dict)
    #: Images in which no board was found.
    no_board: List[str] = field(default_factory=list)

    @property
    def num_corners(self) -> int:
        return int(sum(f.ids.size for f in self.frames))

    def subset(self, indices) -> "Observations":
        """The observations of the frames at ``indices`` (same board and size)."""
        return Observations(self.image_size, self.board, [self.frames[i] for i in indices])

    def without_copies(self) -> Tuple["Observations", List[Tuple[str, str]]]:
        """These observations without the frames whose ids and corners repeat
        an earlier frame's exactly, each named in ``skipped`` with the frame
        it repeats; and the ``(copy, original)`` names. A frame is named by
        its name, with its position (``"name (frame k)"``, from 1) where
        several frames have that name. ``self`` when nothing repeats."""
        first: Dict[Tuple[bytes, bytes], int] = {}
        copies: List[Tuple[int, int]] = []
        for k, f in enumerate(self.frames):
            key = (f.ids.tobytes(), f.corners_px.tobytes())
            if key in first:
                copies.append((k, first[key]))
            else:
                first[key] = k
        if not copies:
            return self, []
        counts = Counter(f.name for f in self.frames)

        def label(k: int) -> str:
            name = self.frames[k].name
            return name if counts[name] == 1 else f"{name} (frame {k + 1})"

        named = [(label(c), label(o)) for c, o in copies]
        skipped = dict(self.skipped)
        skipped.update({c: f"the same corners as {o}: one view, counted once" for c, o in named})
        dropped = {c for c, _ in copies}
        kept = [f for k, f in enumerate(self.frames) if k not in dropped]
        return Observations(self.image_size, self.board, kept, skipped, list(self.no_board)), named

    def flat(self):
        """All corners as solver arrays: ``frame_index`` (M,), ``point_index``
        (M,) and ``uv`` (M, 2), frames in order."""
        frame_index = np.concatenate([np.full(f.ids.size, i, dtype=np.int32) for i, f in enumerate(self.frames)])
        point_index = np.concatenate([f.ids for f in self.frames]).astype(np.int32)
        uv = np.concatenate([f.corners_px for f in self.frames])
        return frame_index, point_index, uv
