"""Fixtures shared by the tests.

``sample`` runs a test once per sample camera of camera_samples.SAMPLES (the
samples of tests/fixtures/models.json, ids like ``eucm-fe185``;
``sample.camera()`` builds it). ``model`` runs once per registered model in
``conica.MODELS``. Every model must have a sample
(test_model_properties.py::test_every_model_has_a_sample), so a newly
registered model is covered by every property test once it has one.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from camera_samples import SAMPLES, Sample

import conica


@pytest.fixture(params=list(SAMPLES.values()), ids=list(SAMPLES))
def sample(request) -> Sample:
    return request.param


@pytest.fixture(params=list(conica.MODELS))
def model(request) -> str:
    return request.param


@pytest.fixture
def data_dir() -> Path:
    """The shared third-party data (``../shared/data`` beside the repository,
    or ``$CONICA_DATA``); the test is skipped where it is absent."""
    env = os.environ.get("CONICA_DATA")
    path = Path(env) if env else Path(__file__).resolve().parents[2] / "shared" / "data"
    if not path.is_dir():
        pytest.skip(f"shared data not found at {path}")
    return path
