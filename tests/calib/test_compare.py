"""Models side by side on the same corners (conica.calib.compare, Table II).

The data come from an EUCM with beta = 1.3, which UCM (EUCM with beta = 1,
paper section III) cannot represent: UCM's held-out error must be worse
than EUCM's, and EUCM's must be about the noise (per-axis sigma s gives a
residual norm RMS of s * sqrt(2)). Four corners are moved by 12 px: every
model must be judged without them in the fit and with them in the
cross-validated error."""

from __future__ import annotations

import json

import numpy as np
import pytest
from calib_synthetic import make_observations

import conica
from conica import Checkerboard, _core
from conica.calib import seeds as seeds_module
from conica.calib.calibrate import calibrate
from conica.calib.compare import choose_model, compare_models, comparison_json, comparison_table, cross_validate
from conica.calib.corners_io import write_corners_json
from conica.calib.fit import _problem
from conica.calib.seeds import Seeds
from conica.camera_file import load_with_extra
from conica.cli import main
from conica.errors import CalibrationError

BOARD = Checkerboard(9, 6, 0.04)
NOISE = 0.3
#: Held-out RMS of the true model: the noise's sqrt(2) s, plus the
#: intrinsics' own error seen on new frames (a few per cent with 24 frames).
CV_REL_TOL = 0.15
#: The median norm of 2-D Gaussian noise of sigma s per axis (Rayleigh): s sqrt(2 ln 2).
RAYLEIGH_MEDIAN = np.sqrt(2 * np.log(2))
KEYS = {"model", "n_params", "corners", "frames_used", "sigma_px", "rms_px", "solve_s", "cv_rms_px", "cv_median_px",
        "cv_corners", "cv_invalid"}
MOVED_PX = 12.0
MOVED = {3: 7, 8: 20, 14: 40, 19: 2}  # frame -> corner moved by MOVED_PX


@pytest.fixture(scope="module")
def obs():
    cam = conica.EUCM(fu=420.0, fv=420.5, u0=512.0, v0=384.0, alpha=0.45, beta=1.3, size=(1024, 768))
    o, _ = make_observations(cam, BOARD, np.linspace(0, 45, 24), seed=21, noise_px=NOISE, distance=0.5)
    for k, j in MOVED.items():
        o.frames[k].corners_px[j] += [MOVED_PX * 0.6, MOVED_PX * 0.8]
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
    assert eucm["cv_median_px"] < ucm["cv_median_px"]
    # The median is not moved by the four displaced corners: the noise's.
    assert abs(eucm["cv_median_px"] / (NOISE * RAYLEIGH_MEDIAN) - 1) < CV_REL_TOL
    assert eucm["cv_rms_px"] >= eucm["rms_px"], "held-out frames fit no better than the training ones"


def test_every_model_is_fitted_on_the_same_corners(obs, rows):
    """Each row's RMS is the least-squares RMS of its camera over the EUCM
    seed's inliers (recomputed here: the poses solved again with the row's
    intrinsics fixed), and those are every corner but the moved ones."""
    seed = Seeds(obs).get(range(len(obs.frames)))
    common = seed.status == 0
    frame_index, point_index, _ = obs.flat()
    moved = np.zeros_like(common)
    for k, j in MOVED.items():
        moved[(frame_index == k) & (point_index == j)] = True
    assert not (common & moved).any() and common.sum() >= obs.num_corners - len(MOVED) - 2
    for r in rows:
        assert r["corners"] == common.sum() and r["frames_used"] == len(obs.frames)
        camera = conica.MODELS[r["model"]](size=obs.image_size, **r["params"])
        # The board bent by the model's own bow, held; the poses solved.
        problem = _problem(camera, camera.param_names, obs, seed.poses, r.get("bow_m"), solve_bow=False)
        out = _core.solve(**problem, use=common, loss="none", compute_covariance=False)
        res = np.asarray(out["residuals"])[common]
        assert r["rms_px"] == pytest.approx(np.sqrt(np.mean(np.sum(res ** 2, axis=1))), rel=1e-6), r["model"]


def test_every_held_out_corner_counts(obs, rows):
    """No held-out corner is dropped as an outlier: the four moved corners
    are in the cross-validated RMS, each about MOVED_PX off."""
    for r in rows:
        assert r["cv_corners"] + r["cv_invalid"] == obs.num_corners
        assert r["cv_invalid"] == 0
        assert r["cv_rms_px"] ** 2 * r["cv_corners"] >= 0.8 * len(MOVED) * MOVED_PX ** 2


def test_a_model_never_fits_worse_than_one_it_contains():
    """Exact corners of a UCM over a narrow field: from their own starts
    EUCM and UCM-D stopped at 1.0e-9 and 0.86e-9 px, above UCM's 1.3e-10 px
    (the solver's tolerance, not the models); started also from UCM's
    solution they cannot be worse than it, but for the rounding of the
    residuals (differences of pixel coordinates near 500 px, each rounded to
    about 1e-13 px)."""
    rounding_px = 1e-12
    cam = conica.UCM(fu=330.0, fv=330.0, u0=512.0, v0=384.0, xi=0.1, size=(1024, 768))
    o, _ = make_observations(cam, BOARD, np.linspace(0, 20, 10), seed=2, noise_px=0.0, distance=0.5)
    ucm, eucm, ucmd = compare_models(o, ["ucm", "eucm", "ucmd"], folds=4)
    assert eucm["rms_px"] <= ucm["rms_px"] + rounding_px and ucmd["rms_px"] <= ucm["rms_px"] + rounding_px
    assert eucm["params"]["beta"] == pytest.approx(1.0, abs=1e-6)


def test_too_few_frames_for_cross_validation(obs):
    assert cross_validate(Seeds(obs.subset([0, 1, 2])), ["eucm"])["eucm"]["cv_rms_px"] is None


def test_comparison_file_and_table(rows, tmp_path):
    choice = choose_model(rows)
    doc = json.loads(comparison_json(rows, "run-1", choice))
    assert doc["run"] == "run-1" and doc["choice"]["model"] == "eucm"
    assert [r["model"] for r in doc["models"]] == ["ucm", "eucm"]
    table = comparison_table(rows)
    assert len(table.splitlines()) == 3
    for column in ("corners", "cv_rms_px", "cv_median_px", "cv_invalid"):
        assert column in table.splitlines()[0]


def test_cli_compare_writes_comparison_json(obs, tmp_path, capsys):
    write_corners_json(obs.subset(range(12)), tmp_path / "c.json")
    out = tmp_path / "out"
    assert main(["calibrate", str(tmp_path / "c.json"), "--out", str(out), "--compare", "ucm,eucm",
                 "--folds", "3"]) == 0
    doc = json.loads((out / "comparison.json").read_text())
    assert [r["model"] for r in doc["models"]] == ["ucm", "eucm"] and "choice" not in doc
    assert "cv_rms_px" in capsys.readouterr().out


def test_the_eucm_seed_is_computed_once_per_set_of_frames(obs, monkeypatch):
    """One initial approximation (the folds' seeds start from the fit of all
    frames) and one robust fit, EUCM's, per set of frames (1 + 4 folds), for
    any number of compared models; every other model is one least-squares
    solve per set of frames from its start, and EUCM one more from UCM's
    solution (it contains UCM)."""
    calls, fits, solves = [], [], []
    real_initial, real_fit, real_solve = seeds_module.initial_eucm, seeds_module.robust_fit, seeds_module.least_squares
    monkeypatch.setattr(seeds_module, "initial_eucm", lambda o: calls.append(len(o.frames)) or real_initial(o))
    monkeypatch.setattr(seeds_module, "robust_fit", lambda c, *a, **k: fits.append(c.model) or real_fit(c, *a, **k))
    monkeypatch.setattr(seeds_module, "least_squares",
                        lambda c, *a, **k: solves.append(c.model) or real_solve(c, *a, **k))
    compare_models(obs, ["ucm", "eucm", "ds", "kb4"], folds=4)
    assert calls == [len(obs.frames)]
    assert fits == ["eucm"] * 5
    assert sorted(solves) == sorted(["ucm", "ds", "kb4", "eucm"] * 5)


def test_fixed_applies_to_the_comparison_too(obs):
    rows = compare_models(obs, ["eucm", "ucm"], folds=4, fixed={"eucm": ["beta"]})
    assert rows[0]["params"]["beta"] == 1.0 and rows[0]["n_params"] == 5


# --- model="auto" ---------------------------------------------------------------------------------------

def test_auto_calibrates_the_model_with_the_lowest_cross_validated_error(obs, tmp_path):
    out = tmp_path / "out"
    result = calibrate(obs, model="auto", compare=["ucm", "eucm"], folds=4, out=out, log=lambda m: None)
    assert result.camera.model == "eucm" and result.choice["model"] == "eucm"
    ucm, eucm = result.comparison
    assert result.choice["runner_up"] == "ucm"
    assert result.choice["margin_px"] == pytest.approx(ucm["cv_rms_px"] - eucm["cv_rms_px"]) and eucm["cv_rms_px"] > 0
    cam, extra = load_with_extra(out / "camera.yaml")
    assert cam.model == "eucm" and "eucm" in extra["calibration"]["model_choice"]
    assert json.loads((out / "comparison.json").read_text())["choice"]["model"] == "eucm"


def test_auto_compares_every_closed_form_model_by_default(obs, monkeypatch):
    import conica.calib.calibrate as pipeline

    asked = []
    real = pipeline.compare_models

    def cheaper(o, models, **kwargs):  # the two that tell the lens apart, to keep the test fast
        asked.append(list(models))
        return real(o, ["ucm", "eucm"], **kwargs)

    monkeypatch.setattr(pipeline, "compare_models", cheaper)
    result = calibrate(obs, model="auto", folds=3, log=lambda m: None)
    assert asked == [list(conica.CLOSED_FORM_MODELS)] and result.camera.model == "eucm"
    # Every registered model but the one with a correction field (and a prior).
    assert set(conica.MODELS) - set(conica.CLOSED_FORM_MODELS) == {"eucm_spline"}


def test_cli_auto_prints_the_table_and_the_choice(obs, tmp_path, capsys):
    write_corners_json(obs.subset(range(12)), tmp_path / "c.json")
    out = tmp_path / "out"
    assert main(["calibrate", str(tmp_path / "c.json"), "--out", str(out), "--model", "auto",
                 "--compare", "ucm,eucm", "--folds", "3"]) == 0
    printed = capsys.readouterr().out
    assert "cv_rms_px" in printed and "model chosen: eucm" in printed
    assert load_with_extra(out / "camera.yaml")[0].model == "eucm"


def _row(model, cv_rms, cv_invalid=0):
    return {"model": model, "n_params": 6, "rms_px": cv_rms, "cv_rms_px": cv_rms, "cv_invalid": cv_invalid}


def test_a_model_that_leaves_held_out_corners_unprojected_is_not_chosen():
    choice = choose_model([_row("eucm", 0.40), _row("pinhole", 0.35, cv_invalid=12), _row("ucm", 0.45)])
    assert choice["model"] == "eucm" and choice["runner_up"] == "ucm"
    assert choice["margin_px"] == pytest.approx(0.05) and "pinhole (12 held-out corners not projected)" in choice["why"]


def test_no_cross_validated_error_means_no_choice():
    with pytest.raises(CalibrationError, match="cross-validated"):
        choose_model([dict(_row("eucm", None)), {"model": "ucm", "n_params": 5, "error": "failed"}])
