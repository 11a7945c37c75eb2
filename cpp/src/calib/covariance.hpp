// The covariance of the intrinsics after a solve (section IV-A's estimate
// alpha), with the pose blocks in the problem so that their uncertainty is
// accounted for.
#pragma once

#include <ceres/problem.h>

#include <Eigen/Core>

#include <optional>
#include <string>

namespace conica::calib::detail {

struct CovarianceOutcome {
  std::optional<Eigen::MatrixXd> matrix;  ///< none when it cannot be computed
  std::string message;                    ///< why not, or how it was scaled
};

/// sigma2 (J^T J)^-1 restricted to the intrinsics block (n values), in its
/// ambient coordinates: rows and columns of coordinates that the block's
/// SubsetManifold holds fixed are zero. A rank-deficient Jacobian (an
/// unobservable parameter) is reported, never returned as a matrix.
CovarianceOutcome intrinsics_covariance(ceres::Problem& problem, const double* intrinsics, int n, double sigma2,
                                        int threads);

}  // namespace conica::calib::detail
