"""Writing files and folders so that a reader never sees half of one:
:func:`write_bytes_atomic` for a file, :func:`replaced_folder` for a whole folder."""

from __future__ import annotations

import ctypes
import fcntl
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterator, Union

from .errors import OutputError

__all__ = ["write_bytes_atomic", "write_text_atomic", "replaced_folder"]


def write_bytes_atomic(path: Union[str, os.PathLike], data: bytes) -> None:
    """Writes ``data`` to ``path`` through a temporary file in the same folder
    and an atomic rename, so an interrupted write leaves the old file intact."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    try:
        # mkstemp makes the file private (0600); give it the mode a plain
        # open() would: the existing file's, or 0666 less the umask.
        try:
            mode = path.stat().st_mode & 0o777
        except FileNotFoundError:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        os.chmod(tmp, mode)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_text_atomic(path: Union[str, os.PathLike], text: str) -> None:
    """:func:`write_bytes_atomic` of ``text`` in UTF-8."""
    write_bytes_atomic(path, text.encode("utf-8"))


@contextmanager
def replaced_folder(out: Union[str, os.PathLike], check: Callable[[Path], None] = lambda out: None) -> Iterator[Path]:
    """Yields an empty folder beside ``out`` to fill; when the block ends
    without an exception it takes ``out``'s place whole (an old ``out`` is
    swapped out and removed), and on any error it is removed and ``out`` is
    left as it was. ``check(out)`` runs first, under an exclusive lock on
    ``out``'s parent that is held until the swap, so two writers cannot
    interleave; it raises to refuse. The lock is ``flock`` on the parent
    folder itself: released when the process ends, no lock file left behind."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(out.parent, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise OutputError(f"{out}: another conica run is writing into {out.parent}; "
                              "try again when it ends") from None
        check(out)
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".new", dir=out.parent))
        try:
            os.chmod(staging, 0o777 & ~_umask())  # mkdtemp makes it private; the result is an ordinary folder
            yield staging
            _swap_in(staging, out)
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    finally:
        os.close(fd)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Swaps two paths atomically (Linux renameat2 RENAME_EXCHANGE); False where unavailable."""
    renameat2 = getattr(ctypes.CDLL(None, use_errno=True), "renameat2", None)
    if renameat2 is None:
        return False
    return renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0


def _swap_in(new: Path, out: Path) -> None:
    """``new`` becomes ``out``; the old ``out`` (if any) ends up in ``new``'s
    place, for the caller to remove."""
    if not out.exists():
        os.rename(new, out)
        return
    if _exchange(new, out):
        return
    old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
    try:
        os.rename(out, old / out.name)
        try:
            os.rename(new, out)
        except OSError:
            os.rename(old / out.name, out)
            raise
        os.rename(old / out.name, new)
    finally:
        shutil.rmtree(old, ignore_errors=True)
