"""Corners of a board in many images: in parallel, cached, with progress.

:func:`extract_corners` reads every file (its bytes give the cache key, see
:mod:`conica.calib.cache`), detects the misses on all cores, and returns
:class:`~conica.calib.observations.Observations` in the order the images
were given. Files that are not images and images of
another size than the others are not errors: they are named in
``Observations.skipped`` with the reason; images with no board are listed
in ``Observations.no_board``; both are reported through ``log``.

Each detection is put into the cache as soon as it is done. On Ctrl-C
(KeyboardInterrupt) the images still queued are dropped, the ones being
detected finish and are cached too, and the interrupt goes on to the
caller: a second run starts where the first stopped.

Memory: a file's bytes are not kept from hashing to detection (a detection
thread reads its file again), so memory holds one image per thread. The
first image is detected alone; from its size follows what one thread may
take (:func:`memory_per_thread`: the file, decoding, and the detection in a
copy of at most ``DETECT_MAX_SIDE`` pixels a side), and the threads are as
many as ``jobs`` allows and fit in MEMORY_SHARE of the memory free (fewer
are said through ``log``).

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
from collections import Counter, deque
from concurrent.futures import Future, ThreadPoolExecutor, as_completed
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple, Union

from ..limits import available_memory
from ..multiboard import MultiBoard
from .cache import DetectionCache
from .detect import Detection, detection_bytes
from .detect_tags import check_detectable, detect_target
from .images import DECODE_BYTES_PER_PIXEL, ImageReadError, decode_gray, read_image_bytes
from .observations import Frame, Observations
from .poses import MIN_CORNERS_FOR_POSE
from .progress import Progress

__all__ = ["extract_corners", "warn_to_stderr"]

Result = Tuple[Optional[Detection], Tuple[int, int]]
#: Of the memory free when detection starts, the share its threads may take.
MEMORY_SHARE = 0.75


def warn_to_stderr(message: str) -> None:
    print(f"conica: warning: {message}", file=sys.stderr)


def _detect_file(path: Path, key: str, board) -> Union[Result, str]:
    """The Result for the image file ``path``, or why it cannot be used. The
    file is read again here rather than kept from hashing, so that memory
    holds one file per thread; if it no longer hashes to ``key``, it changed."""
    try:
        data = read_image_bytes(path)
        if DetectionCache.key(data, board) != key:
            return "the file changed while conica was reading it"
        gray = decode_gray(data)
    except ImageReadError as e:
        return str(e)
    del data
    return detect_target(gray, board), (gray.shape[1], gray.shape[0])


def memory_per_thread(width: int, height: int, file_bytes: int) -> int:
    """The most memory one detection thread takes on an image of this size:
    the file, decoding (DECODE_BYTES_PER_PIXEL) and the detection itself."""
    return file_bytes + width * height * DECODE_BYTES_PER_PIXEL + detection_bytes(width, height)


def _threads(jobs: int, size: Tuple[int, int], file_bytes: int, log: Callable[[str], None]) -> int:
    """``jobs``, or fewer if that many detections would not fit in MEMORY_SHARE of the memory free."""
    free = available_memory()
    if jobs <= 1 or free is None:
        return jobs
    need = memory_per_thread(size[0], size[1], file_bytes)
    fit = max(1, int(free * MEMORY_SHARE) // need)
    if fit < jobs:
        log(f"detecting on {fit} of {jobs} threads: a {size[0]}x{size[1]} image may take {need / 2 ** 30:.2f} GiB "
            f"and {free / 2 ** 30:.2f} GiB of memory are free")
    return min(jobs, fit)


def _detect_all(todo: Dict[str, Tuple[Path, int]], board, jobs: int, progress: Progress,
                keep: Callable[[str, object], None], log: Callable[[str], None]) -> None:
    """Detects the images in ``todo`` (key -> (path, file size)) and hands each
    Result, or the reason it is unusable, to ``keep(key, result)`` as soon
    as it is done. The first images run alone until one gives the image
    size, from which the number of threads follows (:func:`_threads`). If
    the wait is interrupted (Ctrl-C) or a detection fails, the queued images
    are cancelled, the running ones finish and are kept too, and the
    exception goes on."""
    queue = deque((key, path, size) for key, (path, size) in todo.items())
    threads = 1
    while queue and threads <= 1:
        key, path, file_bytes = queue.popleft()
        result = _detect_file(path, key, board)
        keep(key, result)
        progress.advance()
        if jobs > 1 and len(queue) > 1 and not isinstance(result, str):
            threads = jobs = _threads(jobs, result[1], file_bytes, log)  # one answer for the run
    if not queue:
        return
    kept = set()

    def collect(key: str, future: Future) -> None:
        keep(key, future.result())
        kept.add(key)  # after keep: an interrupt inside keep() is kept again below
        progress.advance()

    pool = ThreadPoolExecutor(max_workers=threads)
    futures = {pool.submit(_detect_file, path, key, board): key for key, path, _ in queue}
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


def extract_corners(images: Sequence[Path], board, *, jobs: Optional[int] = None,
                    cache: Optional[DetectionCache] = None, use_cache: bool = True, quiet: bool = False,
                    log: Callable[[str], None] = warn_to_stderr) -> Observations:
    """Detects ``board`` in every image; see the module text.

    ``jobs`` threads (default: every core); ``cache`` defaults to
    :class:`DetectionCache` in its default folder; ``use_cache=False``
    neither reads nor writes it."""
    if isinstance(board, MultiBoard):
        check_detectable(board)
    jobs = jobs or os.cpu_count() or 1
    cache = cache or DetectionCache()
    skipped: Dict[str, str] = {}
    keys: List[Tuple[str, str]] = []  # (name, key) of readable files, in order
    results: Dict[str, object] = {}
    todo: Dict[str, Tuple[Path, int]] = {}
    for path in images:
        name = str(path)
        try:
            data = read_image_bytes(path)
        except ImageReadError as e:
            skipped[name] = str(e)
            continue
        key, file_bytes = DetectionCache.key(data, board), len(data)
        del data  # read again when detected: memory holds one file per thread, not all of them
        keys.append((name, key))
        if key in results or key in todo:
            continue
        hit, problem = cache.get(key, board) if use_cache else (None, None)
        if problem:
            log(f"{problem}; discarded, detecting {name} again")
        if hit is not None:
            results[key] = hit
        else:
            todo[key] = (Path(path), file_bytes)

    def keep(key: str, result: object) -> None:
        results[key] = result
        if use_cache and not isinstance(result, str):
            cache.put(key, board, result)  # at once, so that an interrupted run keeps it

    with Progress(len(todo), "detecting corners", quiet=quiet) as bar:
        _detect_all(todo, board, jobs, bar, keep, log)

    usable = [(name, results[key]) for name, key in keys]
    sizes = Counter(res[1] for _, res in usable if not isinstance(res, str))
    image_size = sizes.most_common(1)[0][0] if sizes else (0, 0)
    frames: List[Frame] = []
    no_board: List[str] = []
    for name, res in usable:
        if isinstance(res, str):
            skipped[name] = res
        elif res[1] != image_size:
            skipped[name] = (f"image size {res[1][0]}x{res[1][1]} differs from the others' "
                             f"{image_size[0]}x{image_size[1]}")
        elif res[0] is None:
            no_board.append(name)
        elif res[0].corners_px.shape[0] < MIN_CORNERS_FOR_POSE:
            skipped[name] = (f"{res[0].corners_px.shape[0]} corners found, fewer than the {MIN_CORNERS_FOR_POSE} "
                             "a pose needs")
        else:
            frames.append(Frame(name, res[0].point_ids(board), res[0].corners_px))
    for name, why in skipped.items():
        log(f"{name}: {why}; skipped")
    if no_board:
        log(f"no {board.name} found in {len(no_board)} of {len(keys)} images: " + ", ".join(no_board))
    return Observations(image_size, board, frames, skipped, no_board)
