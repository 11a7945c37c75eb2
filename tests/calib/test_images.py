"""Reading images as 8-bit gray (conica.calib.images)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from conica.calib.images import ImageReadError, decode_gray, list_inputs, read_gray


def encode(image: np.ndarray, ext: str) -> bytes:
    ok, buf = cv2.imencode(ext, image)
    assert ok
    return buf.tobytes()


def test_twelve_bit_data_in_a_sixteen_bit_png_fills_the_range():
    # A 12-bit ramp (0..4095) stored in 16 bits: divided by 256 it would peak
    # at 16 and look black; stretched by its own range it spans 0..255.
    ramp = np.tile(np.linspace(0, 4095, 256).astype(np.uint16), (8, 1))
    gray = decode_gray(encode(ramp, ".png"), "ramp.png")
    assert gray.dtype == np.uint8 and gray.shape == ramp.shape
    assert gray.min() <= 1 and gray.max() >= 254
    assert np.all(np.diff(gray[0].astype(int)) >= 0), "the stretch keeps the order of the values"


def test_colour_image_is_converted_like_opencv():
    rng = np.random.default_rng(5)
    bgr = rng.integers(0, 256, size=(20, 30, 3), dtype=np.uint8)
    gray = decode_gray(encode(bgr, ".png"), "c.png")
    np.testing.assert_array_equal(gray, cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY))


@pytest.mark.parametrize("ext", [".png", ".pgm", ".bmp", ".tif"])
def test_lossless_formats_round_trip(ext):
    rng = np.random.default_rng(6)
    img = rng.integers(0, 256, size=(16, 24), dtype=np.uint8)
    np.testing.assert_array_equal(decode_gray(encode(img, ext), "x" + ext), img)


def test_a_text_file_is_named_in_the_error(tmp_path):
    path = tmp_path / "notes.png"
    path.write_text("not an image")
    with pytest.raises(ImageReadError, match="notes.png"):
        read_gray(path)


def test_list_inputs_expands_folders_and_rejects_missing_names(tmp_path):
    (tmp_path / "b.png").write_bytes(b"")
    (tmp_path / "a.JPG").write_bytes(b"")
    (tmp_path / "readme.txt").write_text("x")
    assert [p.name for p in list_inputs([tmp_path])] == ["a.JPG", "b.png"]
    with pytest.raises(FileNotFoundError, match="nowhere"):
        list_inputs([tmp_path / "nowhere"])


def test_a_folder_of_images_leaves_other_json_beside_them_alone(tmp_path):
    # A `conica synth` folder: images and truth.json. The JSON is not a corner file.
    for name in ("img_000.png", "img_001.png", "truth.json"):
        (tmp_path / name).write_bytes(b"")
    assert [p.name for p in list_inputs([tmp_path])] == ["img_000.png", "img_001.png"]


def test_a_folder_without_images_gives_its_corner_files(tmp_path):
    for name in ("a.json", "b.orpc", "notes.txt"):
        (tmp_path / name).write_bytes(b"")
    assert [p.name for p in list_inputs([tmp_path])] == ["a.json", "b.orpc"]
