// conica/calib/prior_cost.hpp — a model's prior on its intrinsics as one
// residual block (registry.hpp, HasPrior): the splined model's curvature and
// magnitude penalty on its correction field (models/eucm_spline.hpp), added
// to every solve of such a camera beside its corners' terms of eq. 52.
#pragma once

#include <ceres/sized_cost_function.h>

namespace conica::calib {

template <typename Camera>
class PriorCost final : public ceres::SizedCostFunction<Camera::kNumPriorResiduals, Camera::kNumParams> {
 public:
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    Camera::prior_residuals(parameters[0], residuals, jacobians ? jacobians[0] : nullptr);
    return true;
  }
};

}  // namespace conica::calib
