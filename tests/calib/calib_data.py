"""Where the shared third-party data is: ``../shared/data`` beside the
repository, or ``$CONICA_DATA``."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Optional


def shared_data() -> Optional[Path]:
    """``../shared/data`` beside the repository (or ``$CONICA_DATA``), or None."""
    env = os.environ.get("CONICA_DATA")
    path = Path(env) if env else Path(__file__).resolve().parents[3] / "shared" / "data"
    return path if path.is_dir() else None
