"""Two-view geometry with calibrated wide-angle cameras, on bearing vectors.

- :func:`estimate_homography`, :func:`decompose_homography`: the homography
  of a plane seen by two calibrated cameras (paper section III-D, eq. 40-47).
- :func:`estimate_essential`, :func:`relative_pose`: the essential matrix and
  the relative pose, with the cheirality check along the rays.
- :func:`triangulate_midpoint`, :func:`triangulate_optimal`,
  :func:`reprojection_errors`: points from ray pairs.
- :func:`epipolar_curve`: where a pixel's ray appears in the other image.

Frames: camera a is the reference; ``X_b = R_b_a X_a + t_b_a`` (eq. 44).
Every function takes rays in any direction (beyond 90 deg from the optical
axis too) and raises ValueError for degenerate input. See docs/geometry.md.
"""

from .epipolar import epipolar_curve
from .essential import (
                        EssentialEstimate,
                        RelativePose,
                        essential_errors,
                        essential_from_pose,
                        estimate_essential,
                        pose_candidates,
                        relative_pose,
)
from .homography import HomographyEstimate, PlanarMotion, decompose_homography, estimate_homography, homography_errors
from .lifting import lift_pairs, lift_to_surface
from .triangulation import (
                        MIN_PARALLAX,
                        Triangulation,
                        angular_errors,
                        reprojection_errors,
                        triangulate_midpoint,
                        triangulate_optimal,
)

__all__ = [
    "EssentialEstimate", "HomographyEstimate", "MIN_PARALLAX", "PlanarMotion", "RelativePose", "Triangulation",
    "angular_errors", "decompose_homography", "epipolar_curve", "essential_errors", "essential_from_pose",
    "estimate_essential", "estimate_homography", "homography_errors", "lift_pairs", "lift_to_surface",
    "pose_candidates", "relative_pose", "reprojection_errors", "triangulate_midpoint", "triangulate_optimal",
]
