"""Fixtures of the calibration tests: the detection cache in a temporary
folder (never the user's) and the ``slow`` marker."""

from __future__ import annotations

import os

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
