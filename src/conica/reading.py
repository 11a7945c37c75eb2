"""Reading input files so that no input can block conica or exhaust memory.

:func:`read_bytes` opens without blocking (a FIFO would otherwise wait for a
writer), reads only regular files (``/dev/zero`` never ends) and refuses a
file over its size bound before reading it. :func:`read_text` adds UTF-8
decoding. Each problem is raised as ``error(problem)``, so every reader
raises its own type (:mod:`conica.errors`) with the file's name.
:func:`brief` shows a value in a message without writing all of it.
"""

from __future__ import annotations

import os
import reprlib
import stat
from typing import Any, Callable, Union

from .errors import ConicaError

__all__ = ["read_bytes", "read_text", "brief"]

PathLike = Union[str, os.PathLike]
ErrorFactory = Callable[[str], ConicaError]

_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))
_BRIEF = reprlib.Repr()
_BRIEF.maxlevel, _BRIEF.maxlist, _BRIEF.maxtuple, _BRIEF.maxdict = 3, 4, 4, 4
_BRIEF.maxstring, _BRIEF.maxother, _BRIEF.maxlong = 40, 40, 40


def brief(value: Any) -> str:
    """``repr(value)`` cut to about 80 characters."""
    return _BRIEF.repr(value)


def read_bytes(path: PathLike, max_bytes: int, error: ErrorFactory, what: str = "file") -> bytes:
    """The bytes of the regular file ``path``, at most ``max_bytes`` of them."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as e:
        raise error(f"cannot read the file ({e.strerror})") from None
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        os.close(fd)
        kind = next((name for test, name in _KINDS if test(st.st_mode)), "not a regular file")
        raise error(f"cannot read the file: it is {kind}, not a regular file")
    with os.fdopen(fd, "rb") as f:
        too_big = f"more than the {max_bytes} bytes a {what} may have; not read"
        if st.st_size > max_bytes:
            raise error(f"{st.st_size} bytes, {too_big}")
        try:
            # As many bytes as the file has (a buffer of max_bytes would be
            # allocated whole), then on in 1 MiB steps if it is still growing.
            parts = [f.read(st.st_size + 1)]
            size = len(parts[0])
            while st.st_size < size <= max_bytes and parts[-1]:
                parts.append(f.read(min(1 << 20, max_bytes + 1 - size)))
                size += len(parts[-1])
        except OSError as e:
            raise error(f"cannot read the file ({e.strerror})") from None
    if size > max_bytes:
        raise error(f"grew to {too_big}")
    return parts[0] if len(parts) == 1 else b"".join(parts)


def read_text(path: PathLike, max_bytes: int, error: ErrorFactory, what: str = "file") -> str:
    """The UTF-8 text of the regular file ``path`` (see :func:`read_bytes`)."""
    data = read_bytes(path, max_bytes, error, what)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise error(f"not UTF-8 text (byte {e.start} is {data[e.start]:#04x}); is it the right file?") from None
