"""``conica calibrate --cross-validate``: the split, cross_validation.json, bad input, and misfit in the verdict.

Corners are exact projections through a known camera (poses from
conica.synth.sample_poses) plus seeded Gaussian noise: no rendering, small
images, a dozen frames. Golden values:

- the halves and the groups of a group file are written out by hand from
  the frame names;
- the covered region and the fraction within the uncertainty are
  recomputed here from their definitions (conica.covered's text: within
  40 px of a corner of both calibrations; the fraction of those pixels with
  difference <= k x combined uncertainty) with plain loops and numpy, on a
  hand-made map and on the two halves calibrated separately;
- the statistics of a hand-made diff map are counted by hand.
"""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from conica import MODELS, Checkerboard
from conica.accuracy import projection_errors
from conica.calib.calibrate import calibrate
from conica.calib.corners_io import write_corners_json
from conica.calib.cross_validation import halves, read_groups
from conica.calib.observations import Frame, Observations
from conica.calib.result import FrameReport
from conica.cli import main
from conica.covered import covered_mask, difference_from_truth
from conica.diff import ProjectionDiff, diff_statistics, projection_diff
from conica.errors import InputError
from conica.report import load_result
from conica.report.assess import assess
from conica.synth.poses import sample_poses
from conica.transforms import transform
from conica.uncertainty import uncertainty_map

BOARD = Checkerboard(7, 5, 0.04)
EUCM = MODELS["eucm"](fu=250.0, fv=250.5, u0=321.0, v0=239.0, alpha=0.6, beta=1.05, size=(640, 480))
#: A fisheye whose higher-order terms no UCM follows (UCM's residuals 1.2 px against 0.2 px of noise).
STRONG_KB4 = MODELS["kb4"](fu=200.0, fv=200.2, u0=320.5, v0=240.5, k1=0.5, k2=-0.3, k3=0.1, k4=-0.012,
                           size=(640, 480))


def quiet(message: str) -> None:
    pass


def views(camera, n: int, seed: int, noise_px: float) -> Observations:
    """``n`` frames named view00.png ... of BOARD seen by ``camera``."""
    rng = np.random.default_rng(seed)
    frames = []
    for k, T in enumerate(sample_poses(camera, BOARD, n, rng)):
        uv, ok = camera.project(transform(T, BOARD.points))
        assert ok.all()
        frames.append(Frame(f"view{k:02d}.png", BOARD.ids, uv + rng.normal(scale=noise_px, size=uv.shape)))
    return Observations(camera.size, BOARD, frames)


def test_halves_are_the_used_frames_in_order_cut_in_two():
    statuses = ["used", "used", "no pose", "used", "used", "used", "used", "used"]
    result = SimpleNamespace(frames=[FrameReport(f"v{k}", 10, 10, 0.1, s) for k, s in enumerate(statuses)],
                             frames_total=8)
    first, second = halves(result, 3)
    assert first.frames == [0, 1, 3] and second.frames == [4, 5, 6, 7]
    assert (first.name, second.name) == ("frames 1-4", "frames 5-8")
    result.frames[5].status = "rejected"
    result.frames[6].status = "rejected"
    with pytest.raises(InputError, match="at least 6 frames used by the calibration.*it used 5 of 8"):
        halves(result, 3)


def test_a_group_file_names_images_and_globs(tmp_path):
    obs = Observations((640, 480), BOARD, [Frame(f"/data/left/view{k:02d}.png", BOARD.ids, np.zeros((35, 2)))
                                           for k in range(8)], no_board=["/data/left/blank.png"])
    groups = tmp_path / "groups.txt"
    groups.write_text("# first capture\nview0[0-2].png blank.png\n\n"
                      "left/view03.png view07.png /data/left/view04.png  # and the last\n")
    got = read_groups(groups, obs, 3)
    assert [g.frames for g in got] == [[0, 1, 2], [3, 4, 7]]
    assert [g.name for g in got] == ["groups.txt line 2", "groups.txt line 4"]
    groups.write_text("view0[0-2].png\nview05.png view06.png view00.png\n")
    with pytest.raises(InputError, match=r"groups.txt: line 2: /data/left/view00.png is in the group of line 1"):
        read_groups(groups, obs, 3)
    groups.write_text("view0[0-2].png\nview03.png view04.png view99.png\n")
    with pytest.raises(InputError, match=r"groups.txt: line 2: 'view99.png' names no image of the inputs"):
        read_groups(groups, obs, 3)
    groups.write_text("view0*.png\n")
    with pytest.raises(InputError, match="groups.txt: 1 group; cross-validation needs at least 2"):
        read_groups(groups, obs, 3)


def test_a_group_of_too_few_frames_is_refused(tmp_path):
    obs = Observations((640, 480), BOARD, [Frame(f"view{k:02d}.png", BOARD.ids, np.zeros((35, 2)))
                                           for k in range(6)], no_board=["blank.png"])
    groups = tmp_path / "groups.txt"
    groups.write_text("view00.png view01.png blank.png\nview02.png view03.png view04.png\n")
    with pytest.raises(InputError, match="groups.txt: line 1: 2 frames with corners; a group needs at least 3"):
        read_groups(groups, obs, 3)


def test_the_covered_region_of_a_hand_made_grid():
    u, v = np.array([0.0, 30.0, 60.0, 90.0]), np.array([0.0, 50.0])
    a = np.array([[0.0, 0.0], [90.0, 50.0]])
    b = np.array([[35.0, 0.0], [90.0, 10.0]])
    # Within 40 px of a corner of a: (0,0) (30,0) (90,50) (60,50)=30 away; of b: (0,0)=35, (30,0)=5, (60,0)=25,
    # (90,0)=10, (90,50)=40 (on the boundary: covered), (60,50)=sqrt(30^2+40^2)=50 (not).
    expected = np.array([[True, True, False, False], [False, False, False, True]])
    assert np.array_equal(covered_mask(u, v, [a, b]), expected)


def test_the_difference_from_the_truth_fits_its_rotation_on_the_covered_region_alone():
    # A splined EUCM whose field is zero but on one outermost column of its 12 x 12
    # control values (du at the largest s_x): a cubic B-spline's value depends on the 4 x 4 nearest control
    # values (detail/bspline.hpp), so within 7/9 of the grid's half-width R
    # (|s| < 1.60 here, 77 deg) the camera is its EUCM core exactly, and d(0) = 0.
    # Corners within 50 deg must then give no difference from that core, although
    # the rim's 20 px to the right would turn a rotation fitted over the whole image.
    core = [300.0, 300.5, 640.0, 480.0, 0.6, 1.05]
    field = np.zeros((2, 12, 12))
    field[0, -1, :] = 20.0
    spline = MODELS["eucm_spline"].from_params([*core, 1.6, *field.ravel()], size=(1280, 960))
    truth = MODELS["eucm"].from_params(core, size=(1280, 960))
    rng = np.random.default_rng(5)
    angle, azimuth = np.radians(50) * np.sqrt(rng.uniform(size=400)), rng.uniform(0, 2 * np.pi, 400)
    rays = np.column_stack([np.sin(angle) * np.cos(azimuth), np.sin(angle) * np.sin(azimuth), np.cos(angle)])
    uv, _ = truth.project(rays)
    result = SimpleNamespace(camera=spline, residuals=[(0, 0, u, v, 0.0, 0.0, "inlier") for u, v in uv])
    assert difference_from_truth(truth, result)["median_px"] < 1e-9
    whole_image, pixels = projection_errors(truth, spline)
    near = covered_mask(np.unique(pixels[:, 0]), np.unique(pixels[:, 1]), [uv])
    index_u = np.searchsorted(np.unique(pixels[:, 0]), pixels[:, 0])
    index_v = np.searchsorted(np.unique(pixels[:, 1]), pixels[:, 1])
    assert np.median(whole_image[near[index_v, index_u]]) > 1e-3  # 0.03 px: what the covered fit corrects


def test_statistics_of_a_hand_made_diff_map():
    diff = np.array([[0.5, 1.5, 2.5, np.nan], [0.2, 0.9, 3.0, 9.0]])
    sd = np.array([[1.0, 1.0, 1.0, 1.0], [np.nan, 0.5, 1.0, 1.0]])
    d = ProjectionDiff(u=np.arange(4.0), v=np.arange(2.0), diff_px=diff, R_b_a=np.eye(3), rotation_deg=0.0,
                       fitted=np.ones((2, 4), bool), combined_uncertainty_px=sd)
    region = np.array([[True, True, True, True], [True, True, True, False]])
    s = diff_statistics(d, region)
    # Region pixels with a difference: 0.5 1.5 2.5 0.2 0.9 3.0 (six); median (0.9 + 1.5) / 2, p95 by linear
    # interpolation at rank 0.95 * 5 = 4.75 of the sorted 0.2 0.5 0.9 1.5 2.5 3.0: 2.5 + 0.75 * 0.5.
    assert s["pixels"] == 6 and s["median_px"] == pytest.approx(1.2) and s["p95_px"] == pytest.approx(2.875)
    # With an uncertainty too: 0.5/1 1.5/1 2.5/1 0.9/0.5 3.0/1 (0.2 has none): within 1x: 0.5 only (1 of 5);
    # within 2x: 0.5, 1.5, 0.9 (= 1.8 <= 2) (3 of 5). Median uncertainty 1, median difference 1.5.
    assert s["within"] == {"1": pytest.approx(0.2), "2": pytest.approx(0.6)}
    assert s["median_uncertainty_px"] == 1.0 and s["ratio"] == pytest.approx(1.5)
    assert diff_statistics(d)["pixels"] == 7


def _covered_by_hand(u, v, corner_sets, radius=40.0):
    out = np.zeros((v.size, u.size), bool)
    for i, y in enumerate(v):
        for j, x in enumerate(u):
            out[i, j] = all(np.min(np.hypot(c[:, 0] - x, c[:, 1] - y)) <= radius for c in corner_sets)
    return out


@pytest.fixture(scope="module")
def eucm_folder(tmp_path_factory):
    obs = views(EUCM, 10, 3, 0.3)
    out = tmp_path_factory.mktemp("xval") / "calib"
    result = calibrate(obs, model="eucm", out=out, cross_validate="halves", log=quiet)
    return obs, result, out


def test_cross_validation_json_against_the_halves_calibrated_apart(eucm_folder, tmp_path, capsys):
    obs, result, out = eucm_folder
    doc = json.loads((out / "cross_validation.json").read_text())
    assert doc["split"] == "halves" and doc["covered_px"] == 40.0 and doc["grid"] == [64, 48]
    assert [g["frames"] for g in doc["groups"]] == [[f"view{k:02d}.png" for k in range(5)],
                                                    [f"view{k:02d}.png" for k in range(5, 10)]]
    assert [r["model"] for r in doc["models"]] == ["eucm"]
    pair = doc["models"][0]["pairs"][0]
    halves_apart = []
    for part, name in ((range(5), "first"), (range(5, 10), "second")):
        calibrate(obs.subset(part), model="eucm", out=tmp_path / name, log=quiet)
        halves_apart.append(load_result(tmp_path / name))
    a, b = halves_apart
    assert [c["rms_px"] for c in doc["models"][0]["calibrations"]] == pytest.approx([a.rms_px, b.rms_px], rel=1e-5)
    u, v = np.linspace(0, 639, 64), np.linspace(0, 479, 48)
    corners = [np.array([(r[2], r[3]) for r in x.residuals if r[6] == "inlier"]) for x in (a, b)]
    covered = _covered_by_hand(u, v, corners)
    sd = [uncertainty_map(x, None, 64).stddev_px for x in (a, b)]
    d = projection_diff(a.camera, b.camera, 64, None, sd[0], sd[1], fit_on=covered)
    combined = np.sqrt(sd[0] ** 2 + sd[1] ** 2)
    ok = covered & np.isfinite(d.diff_px) & np.isfinite(combined)
    assert pair["covered"]["pixels"] == int((covered & np.isfinite(d.diff_px)).sum())
    assert pair["covered"]["median_px"] == pytest.approx(float(np.median(d.diff_px[ok])), rel=1e-4)
    for k in (1, 2):
        assert pair["covered"]["within"][str(k)] == pytest.approx(float(np.mean(d.diff_px[ok] <= k * combined[ok])),
                                                                  abs=1e-3)
    # conica diff on the two halves' folders prints the same covered numbers.
    assert main(["diff", str(tmp_path / "first" / "camera.yaml"), str(tmp_path / "second" / "camera.yaml")]) == 0
    printed = capsys.readouterr().out
    assert f"over the covered region (within 40 px of corners used by both) ({pair['covered']['pixels']} pixels): " \
           f"median {pair['covered']['median_px']:.4f} px" in printed
    assert f"{100 * pair['covered']['within']['2']:.1f} % within 2x" in printed


def test_a_model_that_fits_is_consistent_between_the_halves(eucm_folder):
    _, result, out = eucm_folder
    pair = result.cross_validation["models"][0]["pairs"][0]
    # Noise alone: the median difference about the combined deviation, far from 2x; most pixels within 2x.
    assert pair["covered"]["ratio"] < 2.0 and pair["covered"]["within"]["2"] > 0.8
    assert assess(result).misfit is None
    text = (out / "report.txt").read_text()
    assert "cross-validation (halves" in text and "model misfit" not in text
    page = (out / "report.html").read_text()
    assert "<h2>Cross-validation (halves)</h2>" in page and "extrapolated" in page
    (out / "report.txt").unlink()
    assert main(["report", str(out)]) == 0  # rebuilt from the folder, cross_validation.json included
    rebuilt = (out / "report.txt").read_text()
    assert rebuilt[rebuilt.index("cross-validation ("):] == text[text.index("cross-validation ("):]


def test_ucm_on_a_strong_kb4_lens_is_called_model_error():
    obs = views(STRONG_KB4, 12, 3, 0.2)
    result = calibrate(obs, model="ucm", compare=["ucm", "kb4"], folds=2, cross_validate="halves", log=quiet)
    rows = {r["model"]: r["pairs"][0]["covered"] for r in result.cross_validation["models"]}
    assert rows["ucm"]["median_px"] > 5.0 and rows["ucm"]["ratio"] > 3.0  # far above the combined uncertainty
    assert rows["kb4"]["ratio"] < 1.0  # the true model is consistent
    assert result.cross_validation["best"]["model"] == "kb4"
    a = assess(result)
    assert a.verdict != "good"
    assert any("lower bound dominated by model error" in r for r in a.reasons)
    assert any("kb4 differs least" in x and "--model kb4" in x for x in a.advice)


def test_residual_misfit_without_a_cross_validation():
    result = calibrate(views(STRONG_KB4, 8, 5, 0.2), model="ucm", log=quiet)
    a = assess(result)
    assert a.noise_px is not None and result.rms_px / np.sqrt(2) > 1.5 * a.noise_px
    assert any("times the corner noise estimated from neighbouring corners" in r for r in a.reasons)


@pytest.fixture(scope="module")
def four_frames(tmp_path_factory):
    folder = tmp_path_factory.mktemp("few")
    write_corners_json(views(EUCM, 4, 7, 0.3), folder / "corners.json")
    return folder


def test_halves_of_four_frames_are_refused_and_nothing_is_written(four_frames, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["calibrate", str(four_frames / "corners.json"), "--out", str(out), "--quiet",
                 "--cross-validate"]) == 2
    assert "--cross-validate halves needs at least 6 frames used by the calibration" in capsys.readouterr().err
    assert not out.exists()


def test_a_group_file_naming_a_missing_image_is_refused_before_calibrating(four_frames, tmp_path, capsys):
    groups = tmp_path / "groups.txt"
    out = tmp_path / "out"
    groups.write_text("view00.png view01.png view02.png\nview03.png missing.png\n")
    assert main(["calibrate", str(four_frames / "corners.json"), "--out", str(out), "--quiet",
                 f"--cross-validate={groups}"]) == 2
    assert f"{groups}: line 2: 'missing.png' names no image of the inputs" in capsys.readouterr().err
    assert not out.exists()


def test_a_rig_is_not_cross_validated(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["calibrate", "--rig", f"l={tmp_path}", f"r={tmp_path}", "--out", str(out), "--cross-validate"]) == 2
    assert "--cross-validate calibrates one camera" in capsys.readouterr().err
    assert not out.exists()


def test_the_halves_are_checked_by_default_and_do_not_hide_the_residuals():
    """Without --cross-validate, 16 frames or more of a closed-form model are
    cross-validated by halves for that model alone. UCM on the strong KB4
    lens inflates its own uncertainty with its residuals (sigma 0.78 px from
    0.2 px of noise), so its halves differ by only about 1.5 times it: the
    residual check must still call the misfit."""
    result = calibrate(views(STRONG_KB4, 16, 3, 0.2), model="ucm", log=quiet)
    assert [r["model"] for r in result.cross_validation["models"]] == ["ucm"]
    assert result.cross_validation["split"] == "halves"
    reasons = assess(result).reasons
    assert any("times the corner noise estimated from neighbouring corners" in r for r in reasons), reasons


def test_no_automatic_check_below_16_frames_for_the_splined_model_or_when_asked(tmp_path):
    assert calibrate(views(EUCM, 15, 4, 0.2), model="eucm", log=quiet).cross_validation is None
    assert calibrate(views(EUCM, 16, 4, 0.2), model="eucm", cross_validate=None, log=quiet).cross_validation is None
    folder = tmp_path / "in"
    folder.mkdir()
    write_corners_json(views(EUCM, 16, 4, 0.2), folder / "corners.json")
    out = tmp_path / "out"
    assert main(["calibrate", str(folder / "corners.json"), "--out", str(out), "--quiet", "--no-cross-validate"]) == 0
    assert not (out / "cross_validation.json").exists()
    assert main(["calibrate", str(folder / "corners.json"), "--out", str(out), "--quiet", "--force"]) == 0
    doc = json.loads((out / "cross_validation.json").read_text())
    assert [r["model"] for r in doc["models"]] == ["eucm"] and "misfit" not in (out / "report.txt").read_text()
