// The analytic Jacobians of every model against automatic differentiation:
// the same model templates instantiated with ceres::Jet scalars (issue 2:
// 1e-10, relative to the Jacobian's scale). Same points as the numeric test.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "jacobian_points.hpp"
#include "jet_chunks.hpp"

namespace conica_test {
namespace {

// Jets and the analytic formulas are both exact up to rounding; 1e-10 of a
// column's size leaves room for a few hundred ulp of cancellation.
constexpr double kJetTolerance = 1e-10;

/// The parameters of `params` as constant Jets.
template <typename JetModel, typename Params>
typename JetModel::Params constant_jet_params(const Params& params) {
  using J = typename JetModel::Scalar;
  typename JetModel::Params out;
  for (int i = 0; i < params.size(); ++i) out[i] = J(params[i]);
  return out;
}

/// The derivative parts of a vector of Jets, one row per entry.
template <typename JetVector>
Eigen::MatrixXd jet_jacobian(const JetVector& v) {
  using J = typename JetVector::Scalar;
  Eigen::MatrixXd out(v.size(), J::DIMENSION);
  for (int i = 0; i < v.size(); ++i) out.row(i) = v[i].v.transpose();
  return out;
}

inline Eigen::VectorXd no_floor(int n) { return Eigen::VectorXd::Zero(n); }

template <typename Model>
class JetJacobian : public ::testing::Test {};
TYPED_TEST_SUITE(JetJacobian, ModelTypes, ModelName);

TYPED_TEST(JetJacobian, DuvDXMatchesAutomaticDifferentiation) {
  using Model = TypeParam;
  using J = ceres::Jet<double, 3>;
  using JetModel = WithScalar<Model, J>;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const Model cam = make_model<Model>(s);
    const JetModel jet_cam(constant_jet_params<JetModel>(cam.params()));
    Failures failures;
    for (const JacobianPoint& p : jacobian_points(cam)) {
      Vec2d uv;
      conica::Mat23<double> analytic;
      const conica::Vec3<J> X(J(p.X[0], 0), J(p.X[1], 1), J(p.X[2], 2));
      conica::Vec2<J> uv_jet;
      if (!cam.project(p.X, uv, &analytic) || !jet_cam.project(X, uv_jet)) {
        failures.add("X=", str(p.X), " does not project");
        continue;
      }
      const Eigen::MatrixXd automatic = jet_jacobian(uv_jet);
      compare_jacobians(analytic, automatic, kJetTolerance, no_floor(3), text("X=", str(p.X)), failures);
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
  }
}

TYPED_TEST(JetJacobian, DuvDParamsMatchesAutomaticDifferentiation) {
  using Model = TypeParam;
  constexpr int N = Model::kNumParams;
  using J = ChunkJet<N>;
  using JetModel = WithScalar<Model, J>;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const Model cam = make_model<Model>(s);
    Failures failures;
    for (const JacobianPoint& p : jacobian_points(cam)) {
      Vec2d uv;
      conica::Mat2N<double, N> analytic;
      const conica::Vec3<J> X(J(p.X[0]), J(p.X[1]), J(p.X[2]));
      if (!cam.project(p.X, uv, nullptr, &analytic)) {
        failures.add("X=", str(p.X), " does not project");
        continue;
      }
      Eigen::MatrixXd automatic(2, N);
      bool projected = true;
      for (int first = 0; first < N && projected; first += J::DIMENSION) {
        const JetModel jet_cam(chunk_jet_params<JetModel>(cam.params(), first));
        conica::Vec2<J> uv_jet;
        projected = jet_cam.project(X, uv_jet);
        automatic.middleCols(first, chunk_size<J>(first, N)) = jet_jacobian(uv_jet).leftCols(chunk_size<J>(first, N));
      }
      if (!projected) {
        failures.add("X=", str(p.X), " does not project with Jet parameters");
        continue;
      }
      compare_jacobians(analytic, automatic, kJetTolerance, no_floor(N), text("X=", str(p.X)), failures);
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
  }
}

TYPED_TEST(JetJacobian, DrayDuvMatchesAutomaticDifferentiation) {
  using Model = TypeParam;
  using J = ceres::Jet<double, 2>;
  using JetModel = WithScalar<Model, J>;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const Model cam = make_model<Model>(s);
    const JetModel jet_cam(constant_jet_params<JetModel>(cam.params()));
    Failures failures;
    for (const JacobianPoint& p : jacobian_points(cam)) {
      Vec2d uv;
      Vec3d ray;
      conica::Mat32<double> analytic;
      conica::Vec3<J> ray_jet;
      if (!cam.project(p.X, uv) || !cam.unproject(uv, ray, &analytic) ||
          !jet_cam.unproject(conica::Vec2<J>(J(uv[0], 0), J(uv[1], 1)), ray_jet)) {
        failures.add("X=", str(p.X), " does not round-trip");
        continue;
      }
      const Eigen::MatrixXd automatic = jet_jacobian(ray_jet);
      compare_jacobians(analytic, automatic, kJetTolerance, no_floor(2), text("uv=", str(uv), " (X=", str(p.X), ")"),
                        failures);
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
  }
}

}  // namespace
}  // namespace conica_test
