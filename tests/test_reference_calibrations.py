"""Real calibrations as fixtures: Basalt's EUCM and Double Sphere fits of the
EuRoC and TUM-VI cameras (shared data, tumvi_euroc_aprilgrid_frames/
reference_basalt; skipped where the shared data is absent).

The two models were fitted by Basalt to the same images, so within the image
they must map every ray to nearly the same pixel: an independent check of
both models on parameters nobody chose for a test."""

from __future__ import annotations

import json

import numpy as np
import pytest
from sampling import interior_directions, sphere_directions

import conica

# Both fits reach ~0.2 px residuals on the board corners; they part only
# where no corner was seen (the far corners of TUM-VI's 195 deg image).
MODELS_AGREE_MEDIAN_PX = 0.05
MODELS_AGREE_MAX_PX = 2.0
RAY_TOL = 1e-9  # as in test_model_properties.py
CAMERAS = [("euroc", 0), ("euroc", 1), ("tumvi_512", 0), ("tumvi_512", 1)]


def _basalt_cameras(data_dir, name, index):
    """conica's EUCM and DoubleSphere built from Basalt's JSON calibrations."""
    folder = data_dir / "tumvi_euroc_aprilgrid_frames" / "reference_basalt"
    out = {}
    for model in ("eucm", "ds"):
        calib = json.loads((folder / f"{name}_{model}_calib.json").read_text())["value0"]
        entry = calib["intrinsics"][index]
        assert entry["camera_type"] == model
        p = entry["intrinsics"]
        shape = dict(alpha=p["alpha"], beta=p["beta"]) if model == "eucm" else dict(xi=p["xi"], alpha=p["alpha"])
        out[model] = conica.MODELS[model](fu=p["fx"], fv=p["fy"], u0=p["cx"], v0=p["cy"], **shape,
                                          size=tuple(calib["resolution"][index]))
    return out["eucm"], out["ds"]


@pytest.mark.parametrize("name,index", CAMERAS)
def test_eucm_and_ds_fits_of_one_camera_agree(data_dir, name, index):
    eucm, ds = _basalt_cameras(data_dir, name, index)
    X = sphere_directions(20_000)
    uv_e, valid_e = eucm.project(X)
    uv_d, valid_d = ds.project(X)
    w, h = eucm.size
    in_image = valid_e & valid_d & (uv_e[:, 0] >= -0.5) & (uv_e[:, 0] <= w - 0.5) & (uv_e[:, 1] >= -0.5) \
        & (uv_e[:, 1] <= h - 0.5)
    assert in_image.sum() > 1000
    gap = np.linalg.norm(uv_e[in_image] - uv_d[in_image], axis=1)
    assert np.median(gap) < MODELS_AGREE_MEDIAN_PX and gap.max() < MODELS_AGREE_MAX_PX


@pytest.mark.parametrize("name,index", CAMERAS)
def test_real_calibrations_round_trip(data_dir, name, index):
    for cam in _basalt_cameras(data_dir, name, index):
        rays = interior_directions(cam, 20_000, 1e-3)
        assert np.count_nonzero(rays[:, 2] < 0) > 0  # both lenses see past 90 deg
        uv, _ = cam.project(rays)
        back, ok = cam.unproject(uv)
        assert ok.all()
        np.testing.assert_allclose(back, rays, rtol=0, atol=RAY_TOL)
