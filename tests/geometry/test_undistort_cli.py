"""``conica undistort``: outputs, refusals, skips and exit codes."""

import cv2
import numpy as np
import pytest

import conica
from conica.camera_file import load_with_extra
from conica.cli import main
from conica.rectify import PinholeView, rectify_image, rectify_maps


@pytest.fixture
def setup(tmp_path):
    camera = conica.EUCM(fu=120.0, fv=120.0, u0=79.5, v0=59.5, alpha=0.6, beta=1.0, size=(160, 120))
    camera_file = tmp_path / "camera.yaml"
    conica.save(camera, camera_file)
    rng = np.random.default_rng(1)
    images = []
    for name in ("a.png", "b.jpg"):
        path = tmp_path / name
        cv2.imwrite(str(path), rng.integers(0, 255, (120, 160, 3), dtype=np.uint8))
        images.append(path)
    return camera, camera_file, images, tmp_path / "out"


def test_writes_one_png_per_image_equal_to_rectify_image(setup):
    camera, camera_file, images, out = setup
    rc = main(["undistort", str(camera_file), *map(str, images), "--fov", "80", "--yaw", "10", "--size", "100x80",
               "--out", str(out)])
    assert rc == 0
    assert sorted(p.name for p in out.iterdir()) == ["a.png", "b.png", "camera.yaml"]
    expected = rectify_image(cv2.imread(str(images[0]), cv2.IMREAD_UNCHANGED), camera,
                             PinholeView(size=(100, 80), fov_deg=80, yaw_deg=10))
    np.testing.assert_array_equal(cv2.imread(str(out / "a.png"), cv2.IMREAD_UNCHANGED), expected)


def test_a_pinhole_view_writes_its_virtual_camera(setup):
    camera, camera_file, images, out = setup
    assert main(["undistort", str(camera_file), str(images[0]), "--fov", "80", "--yaw", "10", "--pitch", "-5",
                 "--size", "100x80", "--out", str(out)]) == 0
    view = PinholeView(size=(100, 80), fov_deg=80, yaw_deg=10, pitch_deg=-5)
    virtual, extra = load_with_extra(out / "camera.yaml")
    assert virtual == view.as_camera()
    np.testing.assert_allclose(extra["virtual_view"]["R_source_from_virtual"], view.R_source_from_virtual,
                               rtol=0, atol=1e-15)
    assert extra["virtual_view"]["source_model"] == camera.model
    # A source ray seen in the output image: the virtual camera and the rotation put it where the maps do.
    X = np.array([0.2, -0.1, 1.0])
    uv_virtual, ok = virtual.project(view.R_source_from_virtual.T @ X)
    map_x, map_y, _ = rectify_maps(camera, view)
    u, v = np.round(uv_virtual).astype(int)
    source_uv, _ = camera.project(view.R_source_from_virtual @ virtual.unproject(np.array([u, v], float))[0])
    assert ok and np.hypot(map_x[v, u] - source_uv[0], map_y[v, u] - source_uv[1]) < 1e-3


def test_an_existing_virtual_camera_file_is_not_overwritten_without_force(setup, capsys):
    _, camera_file, images, out = setup
    out.mkdir()
    (out / "camera.yaml").write_text("keep me")
    assert main(["undistort", str(camera_file), str(images[0]), "--out", str(out)]) == 2
    assert "camera.yaml already exists" in capsys.readouterr().err
    assert (out / "camera.yaml").read_text() == "keep me" and not (out / "a.png").exists()


@pytest.mark.parametrize("kind", ["cylindrical", "equirect"])
def test_other_views(setup, kind):
    _, camera_file, images, out = setup
    assert main(["undistort", str(camera_file), str(images[0]), "--to", kind, "--out", str(out)]) == 0
    assert cv2.imread(str(out / "a.png")).shape == (120, 160, 3)  # the camera's size by default


def test_refuses_to_overwrite_without_force(setup, capsys):
    _, camera_file, images, out = setup
    out.mkdir()
    (out / "b.png").write_bytes(b"keep me")
    assert main(["undistort", str(camera_file), *map(str, images), "--out", str(out)]) == 2
    assert "already exists" in capsys.readouterr().err
    assert (out / "b.png").read_bytes() == b"keep me"
    assert not (out / "a.png").exists()  # nothing written when any output is refused
    assert main(["undistort", str(camera_file), *map(str, images), "--out", str(out), "--force"]) == 0
    assert cv2.imread(str(out / "b.png")) is not None


def test_unreadable_images_are_named_and_skipped(setup, capsys):
    _, camera_file, images, out = setup
    broken = images[0].parent / "broken.png"
    broken.write_bytes(b"not an image")
    missing = images[0].parent / "missing.png"
    assert main(["undistort", str(camera_file), str(broken), str(missing), str(images[1]), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"skipping {broken}: cannot read" in err and f"skipping {missing}: no such file" in err
    assert sorted(p.name for p in out.iterdir()) == ["b.png", "camera.yaml"]


def test_image_of_another_size_is_skipped(setup, capsys):
    _, camera_file, images, out = setup
    small = images[0].parent / "small.png"
    cv2.imwrite(str(small), np.zeros((10, 10), np.uint8))
    assert main(["undistort", str(camera_file), str(small), str(images[0]), "--out", str(out)]) == 0
    assert "the image is 10x10, the camera's size is 160x120" in capsys.readouterr().err


def test_fails_when_no_image_could_be_done(setup, capsys):
    _, camera_file, images, out = setup
    assert main(["undistort", str(camera_file), str(images[0].parent / "missing.png"), "--out", str(out)]) == 2
    assert "none of the 1 images" in capsys.readouterr().err
    assert not out.exists()


def test_two_inputs_with_one_output_name(setup, capsys):
    _, camera_file, images, out = setup
    other = images[0].parent / "sub"
    other.mkdir()
    clash = other / "a.jpg"
    cv2.imwrite(str(clash), np.zeros((120, 160), np.uint8))
    assert main(["undistort", str(camera_file), str(images[0]), str(clash), "--out", str(out)]) == 2
    assert "would both be written" in capsys.readouterr().err
    assert not out.exists()


def test_bad_camera_file(setup, capsys):
    _, camera_file, images, out = setup
    camera_file.write_text("model: eucm\nimage_size: [160, 120]\nparams: {fu: 1}\n")
    assert main(["undistort", str(camera_file), str(images[0]), "--out", str(out)]) == 2
    assert "params.fv" in capsys.readouterr().err


def test_bad_size_argument(setup, capsys):
    _, camera_file, images, out = setup
    with pytest.raises(SystemExit) as exc:
        main(["undistort", str(camera_file), str(images[0]), "--size", "100by80", "--out", str(out)])
    assert exc.value.code == 2
    assert "expected WIDTHxHEIGHT" in capsys.readouterr().err


def test_pinhole_field_of_view_of_180_is_refused(setup, capsys):
    _, camera_file, images, out = setup
    assert main(["undistort", str(camera_file), str(images[0]), "--fov", "180", "--out", str(out)]) == 2
    assert "fov_deg must be in (0, 180)" in capsys.readouterr().err


# --- an input is never an output (issue 10, item 1) -----------------------------

def test_the_input_camera_file_is_never_written_over(setup, capsys):
    # --out is the calibration's own folder: its camera.yaml is the input.
    _, camera_file, images, _ = setup
    before = camera_file.read_bytes()
    out = camera_file.parent
    assert main(["undistort", str(camera_file), str(images[1]), "--out", str(out), "--force"]) == 2
    err = capsys.readouterr().err
    assert str(camera_file) in err and "input" in err
    assert camera_file.read_bytes() == before
    assert not (out / "b.png").exists()  # nothing written


def test_the_input_camera_file_is_recognised_through_a_link(setup, capsys):
    _, camera_file, images, _ = setup
    link = camera_file.parent / "linked"
    link.symlink_to(camera_file.parent, target_is_directory=True)
    before = camera_file.read_bytes()
    assert main(["undistort", str(camera_file), str(images[1]), "--out", str(link), "--force"]) == 2
    assert "input" in capsys.readouterr().err
    assert camera_file.read_bytes() == before


def test_an_input_image_is_never_written_over(setup, capsys):
    # a.png undistorted into its own folder would become a.png.
    _, camera_file, images, _ = setup
    before = images[0].read_bytes()
    assert main(["undistort", str(camera_file), str(images[0]), "--to", "equirect", "--out",
                 str(images[0].parent), "--force"]) == 2
    err = capsys.readouterr().err
    assert str(images[0]) in err and "input" in err
    assert images[0].read_bytes() == before


def test_the_help_names_every_file_written(capsys):
    with pytest.raises(SystemExit):
        main(["undistort", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "DIR/NAME.png" in text and "DIR/camera.yaml" in text


def test_the_library_names_no_flag_and_the_command_does(setup, capsys):
    from conica.errors import OutputExistsError
    from conica.rectify import undistort_files

    camera, camera_file, images, out = setup
    out.mkdir()
    (out / "a.png").write_bytes(b"keep me")
    with pytest.raises(OutputExistsError) as e:
        undistort_files(camera, [images[0]], PinholeView(size=(100, 80), fov_deg=80), out)
    assert "a.png already exists" in str(e.value) and "--" not in str(e.value)
    assert main(["undistort", str(camera_file), str(images[0]), "--out", str(out)]) == 2
    assert "use --force to overwrite" in capsys.readouterr().err
