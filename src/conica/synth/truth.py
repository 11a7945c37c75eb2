"""The ground truth of a synthetic dataset, ``truth.json`` (docs/synthetic.md).

::

    {
      "format": "conica-synth-truth", "version": 2,
      "model": "eucm", "params": {"fu": 298.0, ...}, "image_size": [1296, 966],
      "lens": "fisheye185", "image_circle_deg": 185.0,
      "board": {"type": "checkerboard", "cols": 9, "rows": 6, "square": 0.03},
      "seed": 0, "supersample": 3, "appearance": {...}, "board_bow_m": [0.0005, -0.0003],
      "frames": [{"image": "img_000.png", "T_cam_board": [qw, qx, qy, qz, tx, ty, tz],
                  "corners_px": [[u, v], ...]}, ...]
    }

``corners_px`` lists the true pixel of every board corner in id order (the
order a detection is reported in once its flips are resolved), computed by
projecting the corners through the true model at ``T_cam_board``;
``board_bow_m`` (b_x, b_y, :mod:`conica.bow`; one pair per board of a
multi-board target; absent for a flat board) bends the board, and the
corners are those of the bent board.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np

from ..atomic import write_text_atomic
from ..bow import bow_list, is_multiboard, target_bent_points
from ..models import MODELS, CameraModel
from ..targets import Checkerboard
from ..transforms import POSE_SIZE, transform

__all__ = ["FrameTruth", "Truth", "TruthFileError", "load_truth", "truth_json", "write_truth"]

FORMAT = "conica-synth-truth"
VERSION = 2  # 2: T_cam_board as a pose (qw qx qy qz tx ty tz) instead of a 4 x 4 matrix


class TruthFileError(ValueError):
    """A truth file that cannot be read; the message names the file and field."""

    def __init__(self, path, field_name: str, problem: str) -> None:
        where = f"{path}: field '{field_name}'" if field_name else str(path)
        super().__init__(f"{where}: {problem}")


@dataclass
class FrameTruth:
    image: str  #: the image's file name, in the dataset folder
    T_cam_board: np.ndarray  #: (7,) board frame to camera frame (conica.transforms)
    corners_px: np.ndarray  #: (num_points, 2), true pixels in board-id order


@dataclass
class Truth:
    camera: CameraModel  #: the true camera, with its image size
    board: Checkerboard  #: or an AprilGrid, a ChArUco board (written; read back for checkerboards only)
    frames: List[FrameTruth]
    lens: str = ""  #: the preset or camera file rendered through
    image_circle_deg: Optional[float] = None  #: the lens's image circle (full angle), None: the model's limit
    seed: Optional[int] = None
    supersample: Optional[int] = None
    appearance: Dict[str, Any] = field(default_factory=dict)
    #: (2,) the board's bow b_x, b_y in metres, (K, 2) one per board of a multi-board target; None: flat
    bow: Optional[np.ndarray] = None

    def covered_angle(self) -> float:
        """The largest angle (radians) from the optical axis of any true
        corner: how far out the dataset constrains the lens."""
        points = target_bent_points(self.board, self.bow)
        X = np.concatenate([transform(f.T_cam_board, points) for f in self.frames])
        return float(np.arccos(np.clip(X[:, 2] / np.linalg.norm(X, axis=1), -1.0, 1.0)).max())

    def to_dict(self) -> dict:
        return {
            "format": FORMAT, "version": VERSION,
            "model": self.camera.model,
            "params": self.camera.params_dict(),
            "image_size": list(self.camera.size),
            "lens": self.lens,
            "image_circle_deg": self.image_circle_deg,
            "board": self.board.to_dict(),
            "seed": self.seed,
            "supersample": self.supersample,
            "appearance": self.appearance,
            **({} if self.bow is None else {"board_bow_m": bow_list(self.bow)}),
            "frames": [{"image": f.image, "T_cam_board": np.asarray(f.T_cam_board).tolist(),
                        "corners_px": [[float(u), float(v)] if np.isfinite(u) and np.isfinite(v) else None
                                       for u, v in np.asarray(f.corners_px)]} for f in self.frames],
        }


def truth_json(truth: Truth) -> str:
    """``truth`` as JSON text: one line per top-level field and per frame,
    floats in full precision (Python's shortest round-tripping form)."""
    doc = truth.to_dict()
    fields = [f"  {json.dumps(key)}: {json.dumps(value)}" for key, value in doc.items() if key != "frames"]
    frames = ",\n".join(f"    {json.dumps(frame)}" for frame in doc["frames"])
    return "{\n" + ",\n".join(fields + [f'  "frames": [\n{frames}\n  ]']) + "\n}\n"


def write_truth(truth: Truth, path) -> None:
    """Writes ``truth`` as JSON (see :func:`truth_json`), atomically."""
    write_text_atomic(path, truth_json(truth))


def _require(path, doc: dict, key: str, kind, what: str):
    if key not in doc:
        raise TruthFileError(path, key, "missing")
    value = doc[key]
    if not isinstance(value, kind) or isinstance(value, bool):
        raise TruthFileError(path, key, f"expected {what}, got {value!r}")
    return value


def _finite_array(path, field_name: str, value, shape) -> np.ndarray:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TruthFileError(path, field_name, f"expected numbers of shape {shape}") from None
    if arr.shape != shape or not np.isfinite(arr).all():
        raise TruthFileError(path, field_name, f"expected finite numbers of shape {shape}, got shape {arr.shape}")
    return arr


def load_truth(path) -> Truth:
    """Reads a ``truth.json`` written by :func:`write_truth`."""
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as e:
        raise TruthFileError(path, "", f"cannot read the file ({e.strerror})") from None
    except json.JSONDecodeError as e:
        raise TruthFileError(path, "", f"not valid JSON ({e})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise TruthFileError(path, "format", f"expected {FORMAT!r}")
    name = _require(path, doc, "model", str, "a model name")
    if name not in MODELS:
        raise TruthFileError(path, "model", f"unknown model {name!r} (known: {', '.join(MODELS)})")
    cls = MODELS[name]
    params = _require(path, doc, "params", dict, "a mapping of parameter name to value")
    if set(params) != set(cls.param_names):
        raise TruthFileError(path, "params", f"expected exactly {' '.join(cls.param_names)}")
    size = _require(path, doc, "image_size", list, "[width, height]")
    try:
        camera = cls.from_params([float(params[n]) for n in cls.param_names], size=size)
    except (TypeError, ValueError) as e:
        raise TruthFileError(path, "params", str(e)) from None
    board_doc = _require(path, doc, "board", dict, "a board mapping")
    if board_doc.get("type") != "checkerboard":
        raise TruthFileError(path, "board.type", f"expected 'checkerboard', got {board_doc.get('type')!r}")
    try:
        board = Checkerboard(int(board_doc["cols"]), int(board_doc["rows"]), float(board_doc["square"]))
    except (KeyError, TypeError, ValueError) as e:
        raise TruthFileError(path, "board", f"expected cols, rows and square ({e})") from None
    frames = []
    for i, frame in enumerate(_require(path, doc, "frames", list, "a list of frames")):
        where = f"frames[{i}]"
        if not isinstance(frame, dict) or not isinstance(frame.get("image"), str):
            raise TruthFileError(path, where, "expected image, T_cam_board and corners_px")
        frames.append(FrameTruth(
            image=frame["image"],
            T_cam_board=_finite_array(path, f"{where}.T_cam_board", frame.get("T_cam_board"), (POSE_SIZE,)),
            corners_px=_finite_array(path, f"{where}.corners_px", frame.get("corners_px"), (board.num_points, 2))))
    circle = doc.get("image_circle_deg")
    if circle is not None and not (isinstance(circle, (int, float)) and math.isfinite(circle)):
        raise TruthFileError(path, "image_circle_deg", f"expected a number or null, got {circle!r}")
    bow = doc.get("board_bow_m")
    return Truth(camera=camera, board=board, frames=frames, lens=str(doc.get("lens", "")),
                 image_circle_deg=circle, seed=doc.get("seed"), supersample=doc.get("supersample"),
                 appearance=doc.get("appearance") or {},
                 bow=None if bow is None else _finite_array(path, "board_bow_m", bow, (
                     (len(board.boards), 2) if is_multiboard(board) else (2,))))
