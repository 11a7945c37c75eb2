"""Models side by side on the same corners (conica.calib.compare, Table II).

The data come from an EUCM with beta = 1.3, which UCM (EUCM with beta = 1,
paper section III) cannot represent: UCM's held-out error must be worse
than EUCM's, and EUCM's must be about the noise (per-axis sigma s gives a
residual norm RMS of s * sqrt(2))."""

from __future__ import annotations

import json

import numpy as np
import pytest

import conica
from calib_synthetic import make_observations
from conica import Checkerboard
from conica.calib.seeds import Seeds
from conica.calib.compare import compare_models, comparison_json, comparison_table, cross_validate
from conica.cli import main
from conica.calib.corners_io import write_corners_json

BOARD = Checkerboard(9, 6, 0.04)
NOISE = 0.3
#: Held-out RMS of the true model: the noise's sqrt(2) s, plus the
#: intrinsics' own error seen on new frames (a few per cent with 24 frames).
CV_REL_TOL = 0.15
KEYS = {"model", "n_params", "sigma_px", "rms_px", "solve_s", "cv_rms_px"}


@pytest.fixture(scope="module")
def obs():
    cam = conica.EUCM(fu=420.0, fv=420.5, u0=512.0, v0=384.0, alpha=0.45, beta=1.3, size=(1024, 768))
    o, _ = make_observations(cam, BOARD, np.linspace(0, 45, 24), seed=21, noise_px=NOISE, distance=0.5)
    return o


@pytest.fixture(scope="module")
def rows(obs):
    return compare_models(obs, ["ucm", "eucm"], folds=4)


def test_rows_have_the_table_ii_columns(rows):
    assert [r["model"] for r in rows] == ["ucm", "eucm"]
    for r in rows:
        assert KEYS <= set(r)
    assert rows[0]["n_params"] == 5 and rows[1]["n_params"] == 6


def test_cross_validation_prefers_the_true_model(rows):
    ucm, eucm = rows
    assert eucm["cv_rms_px"] < ucm["cv_rms_px"]
    assert abs(eucm["cv_rms_px"] / (NOISE * np.sqrt(2)) - 1) < CV_REL_TOL
    assert eucm["cv_rms_px"] >= eucm["rms_px"], "held-out frames fit no better than the training ones"


def test_too_few_frames_for_cross_validation(obs):
    assert cross_validate(Seeds(obs.subset([0, 1, 2])), "eucm")["cv_rms_px"] is None


def test_comparison_file_and_table(rows, tmp_path):
    doc = json.loads(comparison_json(rows, "run-1"))
    assert doc["run"] == "run-1"
    assert [r["model"] for r in doc["models"]] == ["ucm", "eucm"]
    table = comparison_table(rows)
    assert len(table.splitlines()) == 3 and "cv_rms_px" in table


def test_cli_compare_writes_comparison_json(obs, tmp_path, capsys):
    write_corners_json(obs.subset(range(12)), tmp_path / "c.json")
    out = tmp_path / "out"
    assert main(["calibrate", str(tmp_path / "c.json"), "--out", str(out), "--compare", "ucm,eucm",
                 "--folds", "3"]) == 0
    doc = json.loads((out / "comparison.json").read_text())
    assert [r["model"] for r in doc["models"]] == ["ucm", "eucm"]
    assert "cv_rms_px" in capsys.readouterr().out


def test_the_eucm_seed_is_computed_once_per_set_of_frames(obs, monkeypatch):
    """One initial approximation (the folds' seeds start from the fit of all
    frames) and one EUCM fit per set of frames (1 + 4 folds), for any number
    of compared models; the old pipeline ran both once per model and fold."""
    from conica.calib import seeds as pipeline

    calls, fits = [], []
    real_initial, real_fit = pipeline.initial_eucm, pipeline.robust_fit
    monkeypatch.setattr(pipeline, "initial_eucm", lambda o: calls.append(len(o.frames)) or real_initial(o))
    monkeypatch.setattr(pipeline, "robust_fit", lambda c, *a, **k: fits.append(c.model) or real_fit(c, *a, **k))
    compare_models(obs, ["ucm", "eucm", "ds", "kb4"], folds=4)
    assert calls == [len(obs.frames)]
    assert fits.count("eucm") == 5 and len(fits) == 5 * 4


def test_fixed_applies_to_the_comparison_too(obs):
    rows = compare_models(obs, ["eucm", "ucm"], folds=4, fixed={"eucm": ["beta"]})
    assert rows[0]["params"]["beta"] == 1.0 and rows[0]["n_params"] == 5
