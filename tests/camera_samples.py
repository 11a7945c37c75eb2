"""Sample cameras for every registered model, one place for all tests.

Provenance of the parameter sets:
- eucm alpha/beta: the paper's Table I (1296 x 966 images; the table gives no
  focal lengths, so fu/fv/u0/v0 are chosen to frame the lens on that sensor);
  alpha in {0, 0.5, 1} are the named edge cases of issue 2.
- ucm / ucmd: OpenCV's omnidir unit test (modules/ccalib/test/test_omnidir.cpp,
  1280 x 960: K, xi and D = k1 k2 p1 p2), with k3 = 0 for ucmd.
- kb4: OpenCV's fisheye unit test (modules/calib3d/test/test_fisheye.cpp,
  1280 x 800) and the TUM-VI cam0 "equidistant" calibration (512 x 512).
- ds: the TUM-VI cam0 double-sphere calibration published with Basalt.
- the remaining sets are edge cases chosen here (named in their comments).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Tuple

import conica


@dataclass(frozen=True)
class Sample:
    """A named camera for the tests: its model, keyword parameters and image
    size, and whether the model projects rays more than 90 deg from the
    optical axis (so round trips must include some)."""

    model: str
    params: Dict[str, float]
    size: Tuple[int, int]
    past_90: bool

    def camera(self) -> conica.CameraModel:
        return conica.MODELS[self.model](**self.params, size=self.size)


def _intrinsics(fu, fv, u0, v0):
    return dict(fu=fu, fv=fv, u0=u0, v0=v0)


# OpenCV's fisheye and omnidir unit tests share these distortion values.
_OPENCV_TEST_D = (-0.0014613319981768, -0.00329861110580401, 0.00605760088590183, -0.00374209380722371)

SAMPLES: Dict[str, Sample] = {
    # A 185 deg fisheye (Table I, FE185C057HA-1) framed so that the image
    # circle is cut by the top and bottom of the 1296 x 966 image.
    "eucm-fe185": Sample("eucm", dict(_intrinsics(370.0, 370.5, 647.5, 482.5), alpha=0.63, beta=1.02),
                         (1296, 966), past_90=True),
    # Table I, CF5M1414: ellipse with a wide reach past 90 deg.
    "eucm-cf5m1414": Sample("eucm", dict(_intrinsics(505.0, 505.0, 640.0, 480.0), alpha=0.571, beta=1.18),
                            (1296, 966), past_90=True),
    # Table I, COMP-M0814-MP: the narrow lens, beta = 46.2, hyperbola.
    "eucm-narrow-beta46": Sample("eucm", dict(_intrinsics(1100.0, 1101.0, 648.0, 483.0), alpha=0.007, beta=46.2),
                                 (1296, 966), past_90=True),
    "eucm-beta0.01": Sample("eucm", dict(_intrinsics(500.0, 500.0, 320.0, 240.0), alpha=0.57, beta=0.01),
                            (640, 480), past_90=True),
    # alpha = 0: eta = z, the plain pinhole; nothing at or past 90 deg.
    "eucm-alpha0": Sample("eucm", dict(_intrinsics(500.0, 500.0, 320.0, 240.0), alpha=0.0, beta=1.0),
                          (640, 480), past_90=False),
    # alpha = 0.5: the parabola of eq. 26, the singular case of eq. 34.
    "eucm-alpha0.5": Sample("eucm", dict(_intrinsics(300.0, 300.0, 320.0, 240.0), alpha=0.5, beta=1.3),
                            (640, 480), past_90=True),
    # alpha = 1: eta = rho, an ellipse whose widest point is at z = 0 (90 deg).
    "eucm-alpha1": Sample("eucm", dict(_intrinsics(300.0, 300.0, 320.0, 240.0), alpha=1.0, beta=1.5),
                          (640, 480), past_90=False),
    "ucm-omnidir": Sample("ucm", dict(_intrinsics(384.8114878905080, 386.6814375399752,
                                                  631.9609941699916, 432.6685449908914), xi=0.936087907397598),
                          (1280, 960), past_90=True),
    # xi > 1: the projection folds back at z / rho = -1 / xi (128.7 deg).
    "ucm-fold-xi1.6": Sample("ucm", dict(_intrinsics(300.0, 300.0, 320.0, 240.0), xi=1.6), (640, 480), past_90=True),
    "ucm-xi0": Sample("ucm", dict(_intrinsics(500.0, 500.0, 320.0, 240.0), xi=0.0), (640, 480), past_90=False),
    "ucmd-omnidir": Sample("ucmd", dict(_intrinsics(384.8114878905080, 386.6814375399752,
                                                    631.9609941699916, 432.6685449908914),
                                        xi=0.936087907397598, k1=_OPENCV_TEST_D[0], k2=_OPENCV_TEST_D[1], k3=0.0,
                                        k4=_OPENCV_TEST_D[2], k5=_OPENCV_TEST_D[3]),
                           (1280, 960), past_90=True),
    "ucmd-k3": Sample("ucmd", dict(_intrinsics(280.0, 281.0, 320.0, 240.0), xi=1.2, k1=-0.1, k2=0.02, k3=-0.002,
                                   k4=1e-3, k5=-5e-4), (640, 480), past_90=True),
    "ds-tumvi": Sample("ds", dict(_intrinsics(158.28600034966977, 158.2743455478755,
                                              254.96116578191653, 256.8894394501779),
                                  xi=-0.17213086034353243, alpha=0.5931177593944744), (512, 512), past_90=True),
    # alpha <= 0.5 takes the other branch of the DS validity weight w1.
    "ds-xi0.5-alpha0.3": Sample("ds", dict(_intrinsics(300.0, 300.0, 320.0, 240.0), xi=0.5, alpha=0.3),
                                (640, 480), past_90=True),
    "kb4-opencv": Sample("kb4", dict(_intrinsics(558.478087865323, 560.506767351568,
                                                 620.458515360843, 381.939424848348),
                                     k1=_OPENCV_TEST_D[0], k2=_OPENCV_TEST_D[1], k3=_OPENCV_TEST_D[2],
                                     k4=_OPENCV_TEST_D[3]), (1280, 800), past_90=True),
    "kb4-tumvi": Sample("kb4", dict(_intrinsics(190.97847715128717, 190.9733070521226,
                                                254.93170605935475, 256.8974428996504),
                                    k1=0.0034823894022493434, k2=0.0007150348452162257,
                                    k3=-0.0020532361418706202, k4=0.00020293673591811182), (512, 512), past_90=True),
    # OpenCV's rational model with tangential terms (a wide-angle lens).
    "pinhole-rational": Sample("pinhole", dict(_intrinsics(600.0, 601.0, 320.0, 240.0), k1=0.4, k2=-0.05, p1=1e-3,
                                               p2=-5e-4, k3=0.01, k4=0.7, k5=-0.04, k6=0.02), (640, 480), past_90=False),
    # Barrel distortion whose radial mapping r - 0.3 r^3 + 0.02 r^5 folds where
    # 1 - 0.9 r^2 + 0.1 r^4 = 0: r^2 = 1.2984, 48.7 deg from the axis.
    "pinhole-barrel": Sample("pinhole", dict(_intrinsics(450.0, 450.0, 320.0, 240.0), k1=-0.3, k2=0.02, p1=2e-4,
                                             p2=-3e-4, k3=0.0, k4=0.0, k5=0.0, k6=0.0), (640, 480), past_90=False),
    "pinhole-plain": Sample("pinhole", dict(_intrinsics(500.0, 500.0, 320.0, 240.0), k1=0.0, k2=0.0, p1=0.0, p2=0.0,
                                            k3=0.0, k4=0.0, k5=0.0, k6=0.0), (640, 480), past_90=False),
}


def samples_of(model: str) -> Dict[str, Sample]:
    """The samples of one model, by id."""
    return {k: s for k, s in SAMPLES.items() if s.model == model}

