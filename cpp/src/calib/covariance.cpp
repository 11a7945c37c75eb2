#include "covariance.hpp"

#include <ceres/covariance.h>

#include <utility>
#include <vector>

namespace conica::calib::detail {

CovarianceOutcome intrinsics_covariance(ceres::Problem& problem, const double* intrinsics, int n, double sigma2,
                                        int threads) {
  if (problem.IsParameterBlockConstant(intrinsics)) {
    return {Eigen::MatrixXd::Zero(n, n), "all intrinsics are fixed"};
  }
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::SPARSE_QR;  // reports rank deficiency instead of a pseudo-inverse
  options.num_threads = threads;
  ceres::Covariance covariance(options);
  const std::vector<std::pair<const double*, const double*>> blocks = {{intrinsics, intrinsics}};
  if (!covariance.Compute(blocks, &problem)) {
    return {std::nullopt,
            "the Jacobian is rank deficient: some free intrinsics are not observable from these views "
            "(fix them or add views)"};
  }
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(n, n);
  if (!covariance.GetCovarianceBlock(intrinsics, intrinsics, c.data()) || !c.allFinite()) {
    return {std::nullopt, "ceres::Covariance returned no finite covariance"};
  }
  return {Eigen::MatrixXd(sigma2 * c), "ok"};
}

}  // namespace conica::calib::detail
