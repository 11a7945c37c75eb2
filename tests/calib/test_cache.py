"""The detection cache validates every entry it reads (issue 10, item 5): an
entry that is damaged, edited, or stored under another image's key is
discarded and the image detected again, with a message naming the entry;
the re-detection is what a run without the cache finds."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest
from calib_render import small_board_image

from conica import Checkerboard
from conica.calib.cache import DetectionCache
from conica.calib.extract import extract_corners

BOARD = Checkerboard(9, 6, 0.03)


@pytest.fixture(scope="module")
def images(tmp_path_factory):
    d = tmp_path_factory.mktemp("cache-images")
    paths = []
    for k, tilt in enumerate([12.0, -18.0]):
        paths.append(d / f"view{k}.png")
        cv2.imwrite(str(paths[-1]), small_board_image(BOARD, tilt)[1])
    return paths


def run(paths, root: Path):
    messages = []
    obs = extract_corners(paths, BOARD, cache=DetectionCache(root), quiet=True, jobs=1, log=messages.append)
    return obs, messages


def only_entry(root: Path) -> Path:
    (entry,) = sorted((root / "detections").rglob("*.json"))
    return entry


@pytest.fixture
def cached(images, tmp_path):
    """One image detected into an empty cache: ``(image, root, entry, observations)``."""
    root = tmp_path / "cache"
    obs, messages = run(images[:1], root)
    assert messages == [] and len(obs.frames) == 1
    return images[0], root, only_entry(root), obs


def edit(entry: Path, change) -> None:
    doc = json.loads(entry.read_text())
    change(doc)
    entry.write_text(json.dumps(doc))


def assert_detected_again(cached, messages, obs) -> None:
    image, root, entry, fresh = cached
    assert len(messages) == 1 and str(entry) in messages[0] and str(image) in messages[0], messages
    assert "discarded" in messages[0]
    assert len(obs.frames) == 1 and obs.no_board == []
    np.testing.assert_array_equal(obs.frames[0].corners_px, fresh.frames[0].corners_px)
    # The entry written by the re-detection is good: the next run reads it silently.
    again, quiet = run([image], root)
    assert quiet == [] and np.array_equal(again.frames[0].corners_px, fresh.frames[0].corners_px)


def test_an_entry_with_the_wrong_corner_count_is_detected_again(cached):
    edit(cached[2], lambda d: d.update(corners_px=d["corners_px"][:-1]))
    obs, messages = run([cached[0]], cached[1])
    assert_detected_again(cached, messages, obs)


def test_an_entry_saying_no_board_for_a_board_image_is_detected_again(cached):
    edit(cached[2], lambda d: d.update(corners_px=None, method=None, orientation=None))
    obs, messages = run([cached[0]], cached[1])
    assert_detected_again(cached, messages, obs)


def test_an_entry_with_corners_moved_40_px_is_detected_again(cached):
    edit(cached[2], lambda d: d.update(corners_px=[[u + 40.0, v] for u, v in d["corners_px"]]))
    obs, messages = run([cached[0]], cached[1])
    assert_detected_again(cached, messages, obs)


def test_an_entry_outside_the_image_is_detected_again(cached):
    edit(cached[2], lambda d: d.update(corners_px=[[u + 1e6, v] for u, v in d["corners_px"]]))
    obs, messages = run([cached[0]], cached[1])
    assert_detected_again(cached, messages, obs)


@pytest.mark.parametrize("damage", [b"", b"{", b"\xff\xfe not json", b"[]", b'{"corners_px": 7}', b"null"])
def test_a_damaged_entry_is_detected_again(cached, damage):
    cached[2].write_bytes(damage)
    obs, messages = run([cached[0]], cached[1])
    assert_detected_again(cached, messages, obs)


def test_an_entry_under_another_images_key_is_detected_again(images, cached):
    # The other image's entry copied over this one's: valid in itself, but not this image's.
    image, root, entry, _ = cached
    other_root = root.parent / "other-cache"
    run(images[1:2], other_root)
    shutil.copy(only_entry(other_root), entry)
    obs, messages = run([image], root)
    assert_detected_again(cached, messages, obs)


def test_an_entry_for_another_board_is_not_used(cached):
    image, root, entry, _ = cached
    other = Checkerboard(6, 9, 0.03)
    key = DetectionCache.key(image.read_bytes(), other)
    target = root / "detections" / key[:2] / f"{key}.json"
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy(entry, target)
    messages = []
    obs = extract_corners([image], other, cache=DetectionCache(root), quiet=True, jobs=1, log=messages.append)
    assert any(str(target) in m and "discarded" in m for m in messages), messages
    assert obs.frames == [] or obs.frames[0].corners_px.shape == (54, 2)
