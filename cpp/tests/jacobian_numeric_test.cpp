// The analytic Jacobians of every model against central differences
// (issue 2: 1e-6 relative): d_uv_d_X, d_uv_d_params and d_ray_d_uv, on and
// near the optical axis, inside the valid region and just inside its boundary.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "jacobian_points.hpp"
#include "numeric_derivative.hpp"

namespace conica_test {
namespace {

constexpr double kNumericTolerance = 1e-6;  // relative, per column (issue 2)

/// Whether a numeric Jacobian is good enough to judge by: every column's error
/// estimate below the tolerance times the Jacobian's scale (a column far
/// smaller than that, like KB4's k4 column near the axis, is then judged
/// against its absolute error).
inline bool credible(const Eigen::MatrixXd& numeric, const Eigen::VectorXd& error) {
  return !numeric.hasNaN() && !error.hasNaN() && error.maxCoeff() <= kNumericTolerance * numeric.cwiseAbs().maxCoeff();
}

/// Records a failure at `where` unless the numeric Jacobian is credible and
/// the analytic one matches it.
template <typename Analytic>
void compare_with_numeric(const Analytic& analytic, const Eigen::MatrixXd& numeric, const Eigen::VectorXd& error,
                          const std::string& where, Failures& failures) {
  if (!credible(numeric, error)) {
    failures.add(where, " no numeric reference: error estimates ", str(error));
  } else {
    compare_jacobians(analytic, numeric, kNumericTolerance, error, where, failures);
  }
}

// First steps: a tenth of the distance to where the function changes
// character. A point moves by 0.1 |X| or a tenth of its angular margin to the
// validity boundary; a parameter by 1% of max(|p|, 1) (steps that make the
// point invalid are skipped); a pixel by a tenth of its scale (below) or of
// its distance to the image of the validity boundary.
constexpr double kFirstStep = 0.1;
constexpr double kFirstParamStep = 1e-2;

template <typename Model>
Vec2d project_or_nan(const Model& cam, const Eigen::VectorXd& X) {
  Vec2d uv;
  cam.project(Vec3d(X), uv);
  return uv;
}

template <typename Model>
class NumericJacobian : public ::testing::Test {};
TYPED_TEST_SUITE(NumericJacobian, ModelTypes, ModelName);

TYPED_TEST(NumericJacobian, DuvDXMatchesCentralDifferences) {
  using Model = TypeParam;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const Model cam = make_model<Model>(s);
    Failures failures;
    for (const JacobianPoint& p : jacobian_points(cam)) {
      Vec2d uv;
      conica::Mat23<double> analytic;
      if (!cam.project(p.X, uv, &analytic)) {
        failures.add("X=", str(p.X), " does not project");
        continue;
      }
      const Eigen::VectorXd h0 = Eigen::VectorXd::Constant(3, kFirstStep * std::min(1.0, p.margin) * p.X.norm());
      Eigen::VectorXd error;
      const Eigen::MatrixXd numeric =
          ridders_jacobian([&](const Eigen::VectorXd& X) { return project_or_nan(cam, X); }, p.X, h0, error);
      compare_with_numeric(analytic, numeric, error, text("X=", str(p.X)), failures);
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
  }
}

// Every difference in a parameter rebuilds the model (UCM-D's and the
// pinhole's constructors search their distortion's fold, ~0.2 ms), so this
// test takes every other point: still the axis, below the series switch,
// interior and near-boundary points.
constexpr std::size_t kParamPointStride = 2;

TYPED_TEST(NumericJacobian, DuvDParamsMatchesCentralDifferences) {
  using Model = TypeParam;
  constexpr int N = Model::kNumParams;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const typename Model::Params params = params_of<Model>(s);
    const Model cam(params);
    Failures failures;
    const std::vector<JacobianPoint> points = jacobian_points(cam);
    for (std::size_t i = 0; i < points.size(); i += kParamPointStride) {
      const JacobianPoint& p = points[i];
      Vec2d uv;
      conica::Mat2N<double, N> analytic;
      if (!cam.project(p.X, uv, nullptr, &analytic)) {
        failures.add("X=", str(p.X), " does not project");
        continue;
      }
      const Eigen::VectorXd h0 = kFirstParamStep * params.cwiseAbs().cwiseMax(1.0);
      Eigen::VectorXd error;
      const Eigen::MatrixXd numeric = ridders_jacobian(
          [&](const Eigen::VectorXd& q) {
            return project_or_nan(Model(typename Model::Params(q)), Eigen::VectorXd(p.X));
          },
          Eigen::VectorXd(params), h0, error);
      compare_with_numeric(analytic, numeric, error, text("X=", str(p.X)), failures);
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
  }
}

TYPED_TEST(NumericJacobian, DrayDuvMatchesCentralDifferences) {
  using Model = TypeParam;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const Model cam = make_model<Model>(s);
    Failures failures;
    for (const JacobianPoint& p : jacobian_points(cam)) {
      Vec2d uv, uv_boundary;
      Vec3d ray;
      conica::Mat32<double> analytic;
      if (!cam.project(p.X, uv) || !cam.unproject(uv, ray, &analytic)) {
        failures.add("X=", str(p.X), " does not round-trip");
        continue;
      }
      // Distance in pixels to the image of the validity boundary on this meridian.
      cam.project(meridian_point(p.theta + p.margin, p.phi), uv_boundary);
      const double distance = (uv_boundary - uv).norm();
      // The mapping is smooth on the scale of the larger of the focal length
      // and the distance from the principal point (it is radial about it).
      const double focal = std::min(cam.params()[0], cam.params()[1]);
      const double radius = (uv - Vec2d(cam.params()[2], cam.params()[3])).norm();
      const Eigen::VectorXd h0 = Eigen::VectorXd::Constant(2, kFirstStep * std::min(std::max(focal, radius), distance));
      Eigen::VectorXd error;
      const Eigen::MatrixXd numeric = ridders_jacobian(
          [&](const Eigen::VectorXd& q) {
            Vec3d r;
            cam.unproject(Vec2d(q), r);
            return r;
          },
          Eigen::VectorXd(uv), h0, error);
      compare_with_numeric(analytic, numeric, error, text("uv=", str(uv), " (X=", str(p.X), ")"), failures);
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
  }
}

}  // namespace
}  // namespace conica_test
