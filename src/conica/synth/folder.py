"""Writing a whole output folder so that a reader never sees half of one.

:func:`new_folder` checks the destination first (a non-empty folder is
refused unless ``force``), hands out a temporary folder beside it to fill,
and only when everything succeeded swaps it into place; on any error the
temporary folder is removed and the destination is left as it was.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterator, Optional

__all__ = ["OutputFolderError", "check_destination", "new_folder"]


class OutputFolderError(ValueError):
    """The destination folder cannot be written (exists, not a folder, ...)."""


def check_destination(out: Path, force: bool, may_replace: Optional[Callable[[Path], bool]] = None) -> None:
    """Raises OutputFolderError unless ``out`` is absent, an empty folder,
    or (with ``force``, or where ``may_replace(out)`` says so) a folder."""
    if not out.exists():
        if not out.parent.is_dir():
            raise OutputFolderError(f"{out}: its parent folder {out.parent} does not exist")
        return
    if not out.is_dir():
        raise OutputFolderError(f"{out}: exists and is not a folder")
    if any(out.iterdir()) and not force and not (may_replace and may_replace(out)):
        raise OutputFolderError(f"{out}: the folder is not empty (use --force to replace it)")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def new_folder(out, force: bool = False, may_replace: Optional[Callable[[Path], bool]] = None) -> Iterator[Path]:
    """Yields an empty temporary folder that replaces ``out`` when the block
    ends without an exception (see the module docstring)."""
    out = Path(out)
    check_destination(out, force, may_replace)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent))
    os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes it private; the result is an ordinary folder
    try:
        yield tmp
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
            os.replace(out, old / out.name)
            os.replace(tmp, out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
