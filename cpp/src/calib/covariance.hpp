// The covariance of each camera's intrinsics after a solve (section IV-A's
// estimate alpha), with the pose blocks in the problem so that their
// uncertainty is accounted for.
#pragma once

#include <ceres/problem.h>

#include <vector>

#include "conica/calib/solve.hpp"

namespace conica::calib::detail {

/// One camera's intrinsics block in the problem: its address and size.
struct IntrinsicsBlock {
  const double* values;
  int size;
};

/// sigma2 (J^T J)^-1 restricted to each block, in its ambient coordinates:
/// rows and columns of coordinates that the block's SubsetManifold holds
/// fixed are zero. A rank-deficient Jacobian (an unobservable parameter) is
/// reported, never returned as a matrix.
std::vector<Covariance> intrinsics_covariance(ceres::Problem& problem, const std::vector<IntrinsicsBlock>& blocks,
                                              double sigma2, int threads);

}  // namespace conica::calib::detail
