"""Board poses: every corner usable, the field of view covered, tilts spread."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conica.synth import PRESETS, preset, sample_poses
from conica.transforms import pose_rotation, transform

FRAMES = 30
MAX_TILT_DEG = 50.0


def corners_in_camera(board, T):
    return transform(T, board.points)


def ray_angles_deg(X):
    return np.degrees(np.arccos(X[..., 2] / np.linalg.norm(X, axis=-1)))


@pytest.fixture(scope="module", params=list(PRESETS))
def lens_and_poses(request):
    from conica.synth import DEFAULT_BOARD

    lens = preset(request.param)
    return lens, sample_poses(lens.camera, DEFAULT_BOARD, FRAMES, rng=7, max_angle=lens.half_fov)


def test_every_corner_projects_inside_the_image_and_the_circle(lens_and_poses, board):
    lens, poses = lens_and_poses
    w, h = lens.camera.size
    assert poses.shape == (FRAMES, 7)
    for T in poses:
        X = corners_in_camera(board, T)
        uv, valid = lens.camera.project(X)
        assert valid.all()
        assert ((uv >= 0) & (uv <= np.array([w - 1, h - 1]))).all()
        if lens.half_fov is not None:
            assert (ray_angles_deg(X) < math.degrees(lens.half_fov)).all()
        assert (X[:, 2] > 0).any()  # not the whole board behind the camera


def test_the_camera_sees_the_printed_side_tilted_by_at_most_the_limit(lens_and_poses, board):
    _, poses = lens_and_poses
    centre = board.points.mean(axis=0)
    tilts = []
    for T in poses:
        normal = pose_rotation(T)[:, 2]  # the board's z, into the scene
        line_of_sight = transform(T, centre)
        tilts.append(math.degrees(math.acos(normal @ line_of_sight / np.linalg.norm(line_of_sight))))
    assert max(tilts) <= MAX_TILT_DEG + 1e-9
    assert max(tilts) > 0.6 * MAX_TILT_DEG  # the views really are tilted, not all frontal


def test_the_corners_cover_the_field_of_view(lens_and_poses, board):
    # Split the image into 8 x 8 cells; of the cells whose centre sees a ray
    # inside the image circle (with a 10 deg margin), nearly all must hold a corner.
    lens, poses = lens_and_poses
    w, h = lens.camera.size
    uv = np.concatenate([lens.camera.project(corners_in_camera(board, T))[0] for T in poses])
    cells = 8
    hit = np.zeros((cells, cells), bool)
    hit[(uv[:, 1] * cells / h).astype(int), (uv[:, 0] * cells / w).astype(int)] = True
    centres = np.stack(np.meshgrid((np.arange(cells) + 0.5) * w / cells, (np.arange(cells) + 0.5) * h / cells),
                       axis=-1)
    rays, valid = lens.camera.unproject(centres)
    limit = math.degrees(lens.max_angle) - 10
    with np.errstate(invalid="ignore"):
        usable = valid & (ray_angles_deg(rays) < limit)
    assert hit[usable].mean() >= 0.9


def usable_radius(lens, direction) -> float:
    """How far from the principal point, along ``direction`` in the image,
    pixels stay inside the image and see rays inside the image circle
    (marched in 0.5 px steps)."""
    w, h = lens.camera.size
    steps = np.arange(0, np.hypot(w, h), 0.5)
    pixels = np.asarray(lens.camera.params[2:4]) + steps[:, None] * direction
    rays, valid = lens.camera.unproject(pixels)
    with np.errstate(invalid="ignore"):
        usable = (valid & (ray_angles_deg(rays) <= math.degrees(lens.max_angle))
                  & (pixels >= 0).all(axis=1) & (pixels <= np.array([w - 1, h - 1])).all(axis=1))
    return float(steps[np.argmin(usable)])


SECTORS = 8
# Corners must reach this fraction of the way from the principal point to
# the edge of the usable image (image border or image circle) in every
# 45 deg sector; 30 poses of these boards reach 0.85-1.0 (the inner corners
# stay 1.5 squares inside the edge, to leave the detector a white margin).
REACH = 0.75


def test_the_border_of_the_field_of_view_is_reached(lens_and_poses, board):
    lens, poses = lens_and_poses
    uv = np.concatenate([lens.camera.project(corners_in_camera(board, T))[0] for T in poses])
    offsets = uv - np.asarray(lens.camera.params[2:4])
    azimuth = np.arctan2(offsets[:, 1], offsets[:, 0])
    for k in range(SECTORS):
        centre = 2 * np.pi * k / SECTORS
        in_sector = np.abs((azimuth - centre + np.pi) % (2 * np.pi) - np.pi) <= np.pi / SECTORS
        reach = np.linalg.norm(offsets[in_sector], axis=1).max(initial=0.0)
        assert reach >= REACH * usable_radius(lens, np.array([np.cos(centre), np.sin(centre)])), f"sector {k}"


def test_the_same_seed_gives_the_same_poses(small_fisheye, board):
    cam, fov = small_fisheye.camera, small_fisheye.half_fov
    first = sample_poses(cam, board, 5, np.random.default_rng(3), max_angle=fov)
    again = sample_poses(cam, board, 5, np.random.default_rng(3), max_angle=fov)
    other = sample_poses(cam, board, 5, np.random.default_rng(4), max_angle=fov)
    assert np.array_equal(first, again)
    assert not np.array_equal(first, other)


def test_impossible_limits_raise(small_fisheye, board):
    with pytest.raises(RuntimeError, match="usable poses"):
        sample_poses(small_fisheye.camera, board, 2, rng=0, min_square_px=500)
