"""Corners of a board in many images: in parallel, cached, with progress.

:func:`extract_corners` reads every file once (its bytes give the cache key,
see :mod:`conica.calib.cache`), detects the misses on all cores, and returns :class:`~conica.calib.observations.Observations`
in the order the images were given. Files that are not images and images of
another size than the others are not errors: they are named in
``Observations.skipped`` with the reason; images with no board are listed
in ``Observations.no_board``; both are reported through ``log``.

Each detection is put into the cache as soon as it is done. On Ctrl-C
(KeyboardInterrupt) the images still queued are dropped, the ones being
detected finish and are cached too, and the interrupt goes on to the
caller: a second run starts where the first stopped.

The workers are threads: OpenCV's decoding and detection release the GIL,
so they run on every core. A process pool was tried first and dropped: a
forked worker of a process whose OpenCV threads were already running hung
(seen in the test suite), and the spawn and forkserver methods re-import the
caller's main script, which breaks any script that calls this function
without an ``if __name__ == "__main__"`` guard.
"""

from __future__ import annotations

import os
import sys
from collections import Counter
from concurrent.futures import Future, ThreadPoolExecutor, as_completed
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple

from ..targets import Checkerboard
from .cache import DetectionCache
from .detect import Detection, detect_checkerboard
from .images import ImageReadError, decode_gray, read_image_bytes
from .observations import Frame, Observations
from .progress import Progress

__all__ = ["extract_corners", "warn_to_stderr"]

Result = Tuple[Optional[Detection], Tuple[int, int]]


def warn_to_stderr(message: str) -> None:
    print(f"conica: warning: {message}", file=sys.stderr)


def _detect_bytes(data: bytes, name: str, board: Checkerboard) -> Result:
    gray = decode_gray(data, name)
    return detect_checkerboard(gray, board), (gray.shape[1], gray.shape[0])


def _detect_all(todo: Dict[str, Tuple[str, bytes]], board: Checkerboard, jobs: int, progress: Progress,
                keep: Callable[[str, object], None]) -> None:
    """Detects the images in ``todo`` (key -> (name, bytes)) and hands each
    Result, or ImageReadError, to ``keep(key, result)`` as soon as it is
    done. If the wait is interrupted (Ctrl-C) or a detection fails, the
    queued images are cancelled, the running ones finish and are kept
    too, and the exception goes on."""
    if jobs <= 1 or len(todo) <= 1:
        for key, (name, data) in todo.items():
            try:
                result: object = _detect_bytes(data, name, board)
            except ImageReadError as e:
                result = e
            keep(key, result)
            progress.advance()
        return
    kept = set()

    def collect(key: str, future: Future) -> None:
        try:
            result: object = future.result()
        except ImageReadError as e:
            result = e
        keep(key, result)
        kept.add(key)  # after keep: an interrupt inside keep() is kept again below
        progress.advance()

    pool = ThreadPoolExecutor(max_workers=jobs)
    futures = {pool.submit(_detect_bytes, data, name, board): key for key, (name, data) in todo.items()}
    try:
        for future in as_completed(futures):
            collect(futures[future], future)
    except BaseException:
        pool.shutdown(wait=True, cancel_futures=True)
        for future, key in futures.items():
            if key not in kept and future.done() and not future.cancelled() and future.exception() is None:
                collect(key, future)
        raise
    finally:
        pool.shutdown(wait=True)


def extract_corners(images: Sequence[Path], board: Checkerboard, *, jobs: Optional[int] = None,
                    cache: Optional[DetectionCache] = None, use_cache: bool = True, quiet: bool = False,
                    log: Callable[[str], None] = warn_to_stderr) -> Observations:
    """Detects ``board`` in every image; see the module text.

    ``jobs`` threads (default: every core); ``cache`` defaults to
    :class:`DetectionCache` in its default folder; ``use_cache=False``
    neither reads nor writes it."""
    jobs = jobs or os.cpu_count() or 1
    cache = cache or DetectionCache()
    skipped: Dict[str, str] = {}
    keys: List[Tuple[str, str]] = []  # (name, key) of readable files, in order
    results: Dict[str, object] = {}
    todo: Dict[str, Tuple[str, bytes]] = {}
    for path in images:
        name = str(path)
        try:
            data = read_image_bytes(path)
        except ImageReadError as e:
            skipped[name] = str(e)
            continue
        key = DetectionCache.key(data, board)
        keys.append((name, key))
        if key in results or key in todo:
            continue
        hit, problem = cache.get(key, board) if use_cache else (None, None)
        if problem:
            log(f"{problem}; discarded, detecting {name} again")
        if hit is not None:
            results[key] = hit
        else:
            todo[key] = (name, data)

    def keep(key: str, result: object) -> None:
        results[key] = result
        if use_cache and not isinstance(result, ImageReadError):
            cache.put(key, board, result)  # at once, so that an interrupted run keeps it

    with Progress(len(todo), "detecting corners", quiet=quiet) as bar:
        _detect_all(todo, board, jobs, bar, keep)

    usable = [(name, results[key]) for name, key in keys]
    sizes = Counter(res[1] for _, res in usable if not isinstance(res, ImageReadError))
    image_size = sizes.most_common(1)[0][0] if sizes else (0, 0)
    frames: List[Frame] = []
    no_board: List[str] = []
    for name, res in usable:
        if isinstance(res, ImageReadError):
            skipped[name] = "not an image that OpenCV can decode"
        elif res[1] != image_size:
            skipped[name] = f"image size {res[1][0]}x{res[1][1]} differs from the others' {image_size[0]}x{image_size[1]}"
        elif res[0] is None:
            no_board.append(name)
        else:
            frames.append(Frame(name, board.ids, res[0].corners_px))
    for name, why in skipped.items():
        log(f"{name}: {why}; skipped")
    if no_board:
        log(f"no {board.cols}x{board.rows} checkerboard found in {len(no_board)} of {len(keys)} images: "
            + ", ".join(no_board))
    return Observations(image_size, board, frames, skipped, no_board)
