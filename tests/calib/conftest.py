"""Fixtures of the calibration tests: the detection cache in a temporary
folder (never the user's), the ``slow`` marker, and the shared real data for
module-scoped fixtures."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Optional

import pytest


def pytest_configure(config) -> None:
    config.addinivalue_line("markers", "slow: takes more than a few seconds (real-data calibrations)")


@pytest.fixture(autouse=True, scope="session")
def _private_detection_cache(tmp_path_factory):
    """Detections cached once per test session, outside the user's ~/.cache."""
    old = os.environ.get("CONICA_CACHE_DIR")
    os.environ["CONICA_CACHE_DIR"] = str(tmp_path_factory.mktemp("conica-cache"))
    yield
    if old is None:
        del os.environ["CONICA_CACHE_DIR"]
    else:
        os.environ["CONICA_CACHE_DIR"] = old


def shared_data() -> Optional[Path]:
    """``../shared/data`` beside the repository (or ``$CONICA_DATA``), or None."""
    env = os.environ.get("CONICA_DATA")
    path = Path(env) if env else Path(__file__).resolve().parents[3] / "shared" / "data"
    return path if path.is_dir() else None
