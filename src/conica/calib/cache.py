"""A cache of corner detections, keyed by image content.

The key is the sha256 of the image file's bytes, the board's corner counts
and the detector version (:data:`conica.calib.detect.DETECTOR_VERSION`), so a
renamed or copied image hits the cache and a changed detector misses it.
The square size is not part of the key: it does not change the pixels.
Entries are small JSON files under ``$CONICA_CACHE_DIR`` or
``~/.cache/conica``, in ``detections/``; a damaged entry is ignored.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Optional

import numpy as np

from ..atomic import write_text_atomic
from ..targets import Checkerboard
from .detect import DETECTOR_VERSION, Detection

__all__ = ["DetectionCache", "default_cache_dir"]


def default_cache_dir() -> Path:
    env = os.environ.get("CONICA_CACHE_DIR")
    return Path(env) if env else Path.home() / ".cache" / "conica"


class DetectionCache:
    """Stored results of :func:`conica.calib.detect.detect_checkerboard`,
    including "no board in this image"."""

    def __init__(self, root: Optional[Path] = None) -> None:
        self.root = (Path(root) if root is not None else default_cache_dir()) / "detections"

    @staticmethod
    def key(data: bytes, board: Checkerboard) -> str:
        h = hashlib.sha256(data)
        h.update(f"|{board.kind}|{board.cols}x{board.rows}|{DETECTOR_VERSION}".encode())
        return h.hexdigest()

    def _path(self, key: str) -> Path:
        return self.root / key[:2] / f"{key}.json"

    def get(self, key: str):
        """``(found, detection_or_None, image_size)``; found is False on a miss."""
        try:
            doc = json.loads(self._path(key).read_text(encoding="utf-8"))
            size = tuple(int(s) for s in doc["image_size"])
            if doc["corners_px"] is None:
                return True, None, size
            det = Detection(np.asarray(doc["corners_px"], dtype=np.float64).reshape(-1, 2),
                            str(doc["method"]), str(doc["orientation"]))
            return True, det, size
        except (OSError, ValueError, KeyError, TypeError):
            return False, None, None

    def put(self, key: str, detection: Optional[Detection], image_size) -> None:
        doc = {"image_size": list(image_size),
               "corners_px": None if detection is None else detection.corners_px.tolist(),
               "method": None if detection is None else detection.method,
               "orientation": None if detection is None else detection.orientation}
        path = self._path(key)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            write_text_atomic(path, json.dumps(doc))
        except OSError:
            pass  # a read-only or full cache only costs a re-detection next time
