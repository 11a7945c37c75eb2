"""Reading calibration images as 8-bit gray, whatever their file format.

PNG, JPEG, PGM/PPM, BMP and TIFF, 8 or 16 bits, gray or colour. A 16-bit
image is scaled by its own range (the 0.1 and 99.9 percentiles map to 0 and
255) rather than divided by 256, because cameras often store 10 or 12
significant bits in a 16-bit container, which a plain shift would leave
nearly black.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import List, Optional, Sequence, Tuple, Union

import cv2
import numpy as np

from ..errors import ImageReadError, InputError
from ..limits import MAX_IMAGE_FILE_BYTES
from ..reading import read_bytes
from .corners_io import CORNER_SUFFIXES

__all__ = ["IMAGE_SUFFIXES", "ImageReadError", "decode_gray", "read_image_bytes", "read_gray", "list_inputs"]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".pgm", ".ppm", ".pnm", ".bmp", ".tif", ".tiff")

#: Percentiles of a 16-bit image's values that map to black and white.
_STRETCH_PERCENTILES = (0.1, 99.9)
#: The most memory decoding takes, per pixel: a 16-bit colour image (6 bytes),
#: its 16-bit gray (2), the float32 stretch (4) and the 8-bit result (1).
DECODE_BYTES_PER_PIXEL = 13


def _to_gray8(image: np.ndarray) -> np.ndarray:
    if image.ndim == 3:
        code = cv2.COLOR_BGRA2GRAY if image.shape[2] == 4 else cv2.COLOR_BGR2GRAY
        image = cv2.cvtColor(image, code)
    if image.dtype == np.uint8:
        return image
    lo, hi = np.percentile(image, _STRETCH_PERCENTILES)
    if not hi > lo:
        hi = lo + 1.0
    scaled = image.astype(np.float32)  # in place from here: 4 bytes a pixel, not float64's three 8-byte copies
    scaled -= np.float32(lo)
    scaled *= np.float32(255.0 / (hi - lo))
    np.clip(scaled, 0, 255, out=scaled)
    return np.rint(scaled, out=scaled).astype(np.uint8)


def decode_gray(data: bytes, name: Optional[str] = None) -> np.ndarray:
    """The 8-bit gray image encoded in ``data`` (the bytes of a file called
    ``name``, which the :class:`ImageReadError` names if given)."""
    buf = np.frombuffer(data, dtype=np.uint8)
    image = cv2.imdecode(buf, cv2.IMREAD_UNCHANGED) if buf.size else None
    where = f"{name}: " if name is not None else ""
    if image is None:
        raise ImageReadError(f"{where}not an image that OpenCV can decode")
    if image.dtype not in (np.uint8, np.uint16) or image.ndim not in (2, 3):
        raise ImageReadError(f"{where}unsupported image type {image.dtype} with shape {image.shape}")
    return _to_gray8(image)


def read_image_bytes(path: Union[str, os.PathLike]) -> bytes:
    """The bytes of the image file ``path``: a regular file of at most
    :data:`~conica.limits.MAX_IMAGE_FILE_BYTES` (not a device or a FIFO).
    The :class:`ImageReadError` says only what is wrong, not the name."""
    return read_bytes(path, MAX_IMAGE_FILE_BYTES, ImageReadError, "image file")


def read_gray(path: Union[str, os.PathLike]) -> Tuple[np.ndarray, bytes]:
    """The image at ``path`` as 8-bit gray, and the file's bytes."""
    try:
        data = read_image_bytes(path)
    except ImageReadError as e:
        raise ImageReadError(f"{path}: {e}") from None
    return decode_gray(data, str(path)), data


def _utf8_name(path: Path) -> Path:
    try:
        str(path).encode("utf-8")
    except UnicodeEncodeError:
        shown = os.fsencode(path).decode("utf-8", "backslashreplace")
        raise InputError(f"{shown}: the file name is not valid UTF-8, so the results could not name it; "
                         "rename the file") from None
    return path


def list_inputs(inputs: Sequence[Union[str, os.PathLike]]) -> List[Path]:
    """The files named by ``inputs``: files as given; a folder expanded to the
    images directly inside it or, where it holds none, to its corner files
    (so other JSON beside the images, such as a ``conica synth`` truth.json,
    is left alone), sorted by name. A name that does not exist raises
    FileNotFoundError; a file name that is not valid UTF-8 (the results
    could not name it) raises :class:`~conica.errors.InputError`."""
    files: List[Path] = []
    for item in inputs:
        p = Path(item)
        if p.is_dir():
            inside = sorted(f for f in p.iterdir() if f.is_file())
            images = [f for f in inside if f.suffix.lower() in IMAGE_SUFFIXES]
            files.extend(images or [f for f in inside if f.suffix.lower() in CORNER_SUFFIXES])
        elif p.exists():
            files.append(p)
        else:
            raise FileNotFoundError(f"{p}: no such file or folder")
    return [_utf8_name(f) for f in files]
