"""The check of a synthetic dataset's output folder; the folder itself is
written whole or not at all by :func:`conica.atomic.replaced_folder`."""

from __future__ import annotations

from pathlib import Path
from typing import Callable, ContextManager, Optional

from ..atomic import replaced_folder
from ..errors import OutputError, OutputExistsError

__all__ = ["check_destination", "new_folder"]


def check_destination(out: Path, force: bool, may_replace: Optional[Callable[[Path], bool]] = None) -> None:
    """Raises OutputError unless ``out`` is absent, an empty folder, or
    (with ``force``, or where ``may_replace(out)`` says so) a folder."""
    if not out.exists():
        if not out.parent.is_dir():
            raise OutputError(f"{out}: its parent folder {out.parent} does not exist")
        return
    if not out.is_dir():
        raise OutputError(f"{out}: exists and is not a folder")
    if any(out.iterdir()) and not force and not (may_replace and may_replace(out)):
        raise OutputExistsError(f"{out}: the folder is not empty")


def new_folder(out, force: bool = False, may_replace: Optional[Callable[[Path], bool]] = None) -> ContextManager[Path]:
    """A folder to fill that replaces ``out`` whole when the block ends
    without an exception (:func:`conica.atomic.replaced_folder`), after
    :func:`check_destination`."""
    out = Path(out)
    check_destination(out, force, may_replace)
    return replaced_folder(out, lambda o: check_destination(o, force, may_replace))
