// The per-corner costs of conica/calib/corner_cost.hpp, for every model:
// the residual's sign and value, the analytic Jacobians against automatic
// differentiation of an independent residual (Eigen's quaternion rotation and
// the model instantiated on ceres::Jet, its intrinsics a chunk at a time,
// cpp/tests/jet_chunks.hpp), and the refusals; for CornerCost
// (blocks: intrinsics, T_cam_target, bow) and RigCornerCost (intrinsics,
// T_cam_rig, T_rig_target, bow), on a bowed board (mrcal's parabolic
// calobject_warp written out below).
#include "conica/calib/corner_cost.hpp"

#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <limits>
#include <random>
#include <vector>

#include "calib_cameras.hpp"
#include "calib_test_support.hpp"
#include "jet_chunks.hpp"
#include "synthetic_views.hpp"

namespace conica_calib_test {
namespace {

using conica::kPoseSize;
using conica::calib::Bow;
using conica::calib::BowBasis;
using conica::calib::CornerCost;
using conica::calib::kBowSize;
using conica::calib::RigCornerCost;

// The brief's bound; both sides compute the same exact derivative, so the
// differences seen are ~1e-13 of the Jacobian's scale.
constexpr double kJacobianTolerance = 1e-8;
constexpr double kResidualTolerancePx = 1e-9;

/// R(q) X + t with Eigen's rotation of the w-first block, on any scalar.
template <typename T>
conica::Vec3<T> eigen_transform(const T* pose, const conica::Vec3<T>& X) {
  const Eigen::Quaternion<T> q(pose[0], pose[1], pose[2], pose[3]);
  return q * X + Eigen::Map<const conica::Vec3<T>>(pose + 4);
}

template <typename Camera, typename T>
bool project_residual(const T* params, const conica::Vec3<T>& Xc, const Eigen::Vector2d& observed, T* r) {
  using CameraT = WithScalar<Camera, T>;
  const CameraT camera{typename CameraT::Params(Eigen::Map<const typename CameraT::Params>(params))};
  conica::Vec2<T> uv;
  if (!camera.project(Xc, uv)) return false;
  r[0] = uv[0] - T(observed[0]);
  r[1] = uv[1] - T(observed[1]);
  return true;
}

/// The intrinsics as constants on the scalar T.
template <typename T>
std::vector<T> constant_params(const std::vector<double>& params) {
  return std::vector<T>(params.begin(), params.end());
}

/// X + B b on any scalar.
template <typename T>
conica::Vec3<T> bent(const Eigen::Vector3d& X, const BowBasis& B, const T* bow) {
  return X.cast<T>() + B.cast<T>() * Eigen::Map<const Eigen::Matrix<T, kBowSize, 1>>(bow);
}

/// d r / d params of r = f(Xc) - p by automatic differentiation, a chunk of
/// parameters at a time (conica_test::ChunkJet: a Jet of all of eucm_spline's
/// 295 would not fit on the stack); false where Xc does not project.
template <typename Camera>
bool intrinsics_jacobian(const std::vector<double>& params, const Eigen::Vector3d& Xc, const Eigen::Vector2d& observed,
                         Eigen::Matrix<double, 2, Camera::kNumParams, Eigen::RowMajor>& d_r_d_params) {
  constexpr int N = Camera::kNumParams;
  using J = conica_test::ChunkJet<N>;
  const Eigen::Matrix<double, N, 1> p = Eigen::Map<const Eigen::Matrix<double, N, 1>>(params.data());
  for (int first = 0; first < N; first += J::DIMENSION) {
    using CameraJ = WithScalar<Camera, J>;
    const typename CameraJ::Params jets = conica_test::chunk_jet_params<CameraJ>(p, first);
    J r[2];
    if (!project_residual<Camera>(jets.data(), conica::Vec3<J>(Xc.cast<J>()), observed, r)) return false;
    const int n = conica_test::chunk_size<J>(first, N);
    for (int row = 0; row < 2; ++row) d_r_d_params.row(row).segment(first, n) = r[row].v.head(n).transpose();
  }
  return true;
}

/// r = f(R(q) (X + B b) + t) - p with the intrinsics held (their derivatives: intrinsics_jacobian).
template <typename Camera>
struct IndependentResidual {
  std::vector<double> params;
  Eigen::Vector3d X;
  Eigen::Vector2d observed;
  BowBasis B;

  template <typename T>
  bool operator()(const T* pose, const T* bow, T* r) const {
    return project_residual<Camera>(constant_params<T>(params).data(), eigen_transform(pose, bent(X, B, bow)), observed,
                                    r);
  }
};

/// r = f(T (X + B b_g)) - p of a point of bow group g in {0, 1} of a
/// two-board target, with the intrinsics held: the bow of the other group
/// does not move it.
template <typename Camera>
struct IndependentTwoGroupResidual {
  std::vector<double> params;
  Eigen::Vector3d X;
  Eigen::Vector2d observed;
  BowBasis B;
  int group = 0;

  template <typename T>
  bool operator()(const T* pose, const T* bow0, const T* bow1, T* r) const {
    return project_residual<Camera>(constant_params<T>(params).data(),
                                    eigen_transform(pose, bent(X, B, group == 0 ? bow0 : bow1)), observed, r);
  }
};

/// r = f(T_cam_rig T_rig_target (X + B b)) - p with the intrinsics held.
template <typename Camera>
struct IndependentRigResidual {
  std::vector<double> params;
  Eigen::Vector3d X;
  Eigen::Vector2d observed;
  BowBasis B;

  template <typename T>
  bool operator()(const T* cam_rig, const T* rig_target, const T* bow, T* r) const {
    const conica::Vec3<T> Xr = eigen_transform(rig_target, bent(X, B, bow));
    return project_residual<Camera>(constant_params<T>(params).data(), eigen_transform(cam_rig, Xr), observed, r);
  }
};

/// cost.Evaluate through the base class, not inlined: as Ceres calls it.
[[gnu::noinline]] bool evaluate(const ceres::CostFunction& cost, const double* const* parameters, double* residuals,
                                double** jacobians) {
  return cost.Evaluate(parameters, residuals, jacobians);
}

/// A T_cam_rig of a rig's second camera: 10 cm baseline, 4 degrees.
Pose rig_extrinsics() {
  return conica::make_pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.07, Eigen::Vector3d(0.2, 1.0, -0.3).normalized())),
                           Eigen::Vector3d(-0.1, 0.004, 0.002));
}

template <typename Camera>
class CornerCostTest : public ::testing::Test {
 protected:
  static constexpr int N = Camera::kNumParams;

  // Noisy corners of a few true views, and the pose blocks of a perturbed start.
  void SetUp() override {
    camera_ = CameraFor<Camera>::get();
    views_ = make_views(typed_camera<Camera>(camera_.truth), camera_.width, camera_.height, 4, 5, 0.5);
    poses_ = perturbed(views_.poses, 6);
    // The same camera as the second of a rig: T_rig_target such that it sees
    // the perturbed views, T_cam_rig moved by a few mm and a fraction of a degree.
    std::mt19937 rng(7);
    std::normal_distribution<double> n(0.0, 1.0);
    cam_rig_ = perturbed(rig_extrinsics(), rng, n, 0.005, 0.003);
    for (const Pose& p : poses_) rig_target_.push_back(conica::compose(conica::inverse(rig_extrinsics()), p));
    basis_ = parabolic_basis(views_.target.points);
  }

  CalibCamera camera_;
  std::vector<BowBasis> basis_;
  Bow bow_ = Bow(0.002, -0.0015);  ///< 2 mm and -1.5 mm on a 200 x 125 mm board
  Bow flat_ = Bow::Zero();
  SyntheticViews views_;
  std::vector<Pose> poses_;
  Pose cam_rig_;
  std::vector<Pose> rig_target_;
};
TYPED_TEST_SUITE(CornerCostTest, ModelTypes, ModelName);

TYPED_TEST(CornerCostTest, ResidualIsProjectedMinusObserved) {
  using Camera = TypeParam;
  const Camera camera(to_params<Camera>(this->camera_.truth));
  for (const auto& o : this->views_.observations) {
    const Pose& pose = this->views_.poses[o.frame];
    Eigen::Vector2d uv, r;
    const Eigen::Vector3d Xc =
        conica::pose_rotation(pose) * this->views_.target.points[o.point] + conica::pose_translation(pose);
    ASSERT_TRUE(camera.project(Xc, uv));
    const CornerCost<Camera> cost(this->views_.target.points[o.point], o.uv, this->basis_[o.point]);
    const double* parameters[] = {this->camera_.truth.data(), pose.data(), this->flat_.data()};
    ASSERT_TRUE(cost.Evaluate(parameters, r.data(), nullptr));
    EXPECT_LT((r - (uv - o.uv)).norm(), kResidualTolerancePx);
  }
}

// A bow moves the corner along the board's normal by B b before the pose.
TYPED_TEST(CornerCostTest, ABowMovesTheCornerAlongTheBoardNormal) {
  using Camera = TypeParam;
  const Camera camera(to_params<Camera>(this->camera_.truth));
  for (const auto& o : this->views_.observations) {
    const Pose& pose = this->views_.poses[o.frame];
    const Eigen::Vector3d& X = this->views_.target.points[o.point];
    const double dz = this->basis_[o.point](2, 0) * this->bow_[0] + this->basis_[o.point](2, 1) * this->bow_[1];
    const Eigen::Vector3d Xc =
        conica::pose_rotation(pose) * (X + Eigen::Vector3d(0, 0, dz)) + conica::pose_translation(pose);
    Eigen::Vector2d uv, r;
    if (!camera.project(Xc, uv)) continue;
    const CornerCost<Camera> cost(X, o.uv, this->basis_[o.point]);
    const double* parameters[] = {this->camera_.truth.data(), pose.data(), this->bow_.data()};
    ASSERT_TRUE(cost.Evaluate(parameters, r.data(), nullptr));
    EXPECT_LT((r - (uv - o.uv)).norm(), kResidualTolerancePx);
  }
}

TYPED_TEST(CornerCostTest, JacobiansMatchAutomaticDifferentiation) {
  using Camera = TypeParam;
  constexpr int N = Camera::kNumParams;
  for (const std::vector<double>& params : {this->camera_.truth, this->camera_.start}) {
    for (const auto& o : this->views_.observations) {
      const Eigen::Vector3d& X = this->views_.target.points[o.point];
      const BowBasis& B = this->basis_[o.point];
      const CornerCost<Camera> analytic(X, o.uv, B);
      const ceres::AutoDiffCostFunction<IndependentResidual<Camera>, 2, kPoseSize, kBowSize> reference(
          new IndependentResidual<Camera>{params, X, o.uv, B});
      const double* parameters[] = {params.data(), this->poses_[o.frame].data(), this->bow_.data()};
      Eigen::Vector2d r_a, r_j;
      Eigen::Matrix<double, 2, N, Eigen::RowMajor> dp_a, dp_j;
      Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor> dq_a, dq_j;
      Eigen::Matrix<double, 2, kBowSize, Eigen::RowMajor> db_a, db_j;
      double* jac_a[] = {dp_a.data(), dq_a.data(), db_a.data()};
      double* jac_j[] = {dq_j.data(), db_j.data()};
      ASSERT_TRUE(analytic.Evaluate(parameters, r_a.data(), jac_a));
      ASSERT_TRUE(reference.Evaluate(parameters + 1, r_j.data(), jac_j));
      const Eigen::Vector3d Xc = eigen_transform(this->poses_[o.frame].data(), bent(X, B, this->bow_.data()));
      ASSERT_TRUE(intrinsics_jacobian<Camera>(params, Xc, o.uv, dp_j));
      EXPECT_LT((r_a - r_j).norm(), kResidualTolerancePx);
      EXPECT_LE((dp_a - dp_j).cwiseAbs().maxCoeff(), kJacobianTolerance * dp_j.cwiseAbs().maxCoeff())
          << "d r / d params at frame " << o.frame << " point " << o.point;
      EXPECT_LE((dq_a - dq_j).cwiseAbs().maxCoeff(), kJacobianTolerance * dq_j.cwiseAbs().maxCoeff())
          << "d r / d pose at frame " << o.frame << " point " << o.point;
      // Corners on the board's edges have B = 0 in one or both columns.
      EXPECT_LE((db_a - db_j).cwiseAbs().maxCoeff(), kJacobianTolerance * dq_j.cwiseAbs().maxCoeff())
          << "d r / d bow at frame " << o.frame << " point " << o.point;
    }
  }
}

// Two boards of a cube corner, each bowing on its own along its own normal
// (a basis with x, y and z rows): a corner's cost takes its board's bow block,
// and its Jacobian against that block is the autodiff one of the two-group
// residual, whose derivative against the other board's bow is zero.
TYPED_TEST(CornerCostTest, BowJacobianOfTwoGroupsMatchesAutomaticDifferentiation) {
  using Camera = TypeParam;
  const Camera truth(to_params<Camera>(this->camera_.truth));
  const SyntheticViews views = make_views(truth, this->camera_.width, this->camera_.height, 3, 8, 0.5, cube_corner());
  const Bow bows[2] = {Bow(0.002, -0.0015), Bow(-0.001, 0.0025)};
  const std::vector<Pose> poses = perturbed(views.poses, 9);
  int checked[2] = {0, 0};
  for (const auto& o : views.observations) {
    const int g = views.target.bow_group[o.point];
    if (g > 1) continue;
    const Eigen::Vector3d& X = views.target.points[o.point];
    const BowBasis& B = views.target.bow_basis[o.point];
    const CornerCost<Camera> analytic(X, o.uv, B);
    const ceres::AutoDiffCostFunction<IndependentTwoGroupResidual<Camera>, 2, kPoseSize, kBowSize, kBowSize> reference(
        new IndependentTwoGroupResidual<Camera>{this->camera_.start, X, o.uv, B, g});
    const double* parameters[] = {this->camera_.start.data(), poses[o.frame].data(), bows[g].data()};
    const double* reference_parameters[] = {poses[o.frame].data(), bows[0].data(), bows[1].data()};
    Eigen::Vector2d r_a, r_j;
    Eigen::Matrix<double, 2, kBowSize, Eigen::RowMajor> db_a, db0_j, db1_j;
    Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor> dq_j;
    double* jac_a[] = {nullptr, nullptr, db_a.data()};
    double* jac_j[] = {dq_j.data(), db0_j.data(), db1_j.data()};
    if (!analytic.Evaluate(parameters, r_a.data(), jac_a)) continue;
    ASSERT_TRUE(reference.Evaluate(reference_parameters, r_j.data(), jac_j));
    const auto& own = g == 0 ? db0_j : db1_j;
    const auto& other = g == 0 ? db1_j : db0_j;
    EXPECT_LT((r_a - r_j).norm(), kResidualTolerancePx);
    // A corner of the board (on two of its edges) has B = 0; every other one moves with its bow.
    if (!B.isZero()) {
      EXPECT_GT(own.cwiseAbs().maxCoeff(), 0.0) << "board " << g << " point " << o.point;
    }
    EXPECT_LE((db_a - own).cwiseAbs().maxCoeff(), kJacobianTolerance * dq_j.cwiseAbs().maxCoeff())
        << "d r / d bow of board " << g << " at frame " << o.frame << " point " << o.point;
    EXPECT_EQ(other.cwiseAbs().maxCoeff(), 0.0);
    ++checked[g];
  }
  EXPECT_GT(checked[0], 0);
  EXPECT_GT(checked[1], 0);
}

TYPED_TEST(CornerCostTest, ACornerBehindTheCameraFailsTheEvaluation) {
  using Camera = TypeParam;
  const CornerCost<Camera> cost(Eigen::Vector3d::Zero(), Eigen::Vector2d(600, 400));
  const Pose behind = (Pose() << 1, 0, 0, 0, 0, 0, -1).finished();  // X_cam = (0, 0, -1): invalid for every model here
  Eigen::Vector2d r(0, 0);
  Eigen::Matrix<double, 2, Camera::kNumParams, Eigen::RowMajor> dp;
  Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor> dq;
  Eigen::Matrix<double, 2, kBowSize, Eigen::RowMajor> db;
  double* jacobians[] = {dp.data(), dq.data(), db.data()};
  const double* parameters[] = {this->camera_.truth.data(), behind.data(), this->flat_.data()};
  EXPECT_FALSE(cost.Evaluate(parameters, r.data(), nullptr));
  EXPECT_FALSE(cost.Evaluate(parameters, r.data(), jacobians));
}

TYPED_TEST(CornerCostTest, IntrinsicsOutsideTheDomainFailTheEvaluation) {
  using Camera = TypeParam;
  const CornerCost<Camera> cost(Eigen::Vector3d::Zero(), Eigen::Vector2d(600, 400));
  const Pose ahead = (Pose() << 1, 0, 0, 0, 0, 0, 1).finished();
  std::vector<double> params = this->camera_.truth;
  params[0] = 0.0;  // fu = 0 is on the optimiser's bound but outside every model's domain
  Eigen::Vector2d r;
  const double* parameters[] = {params.data(), ahead.data(), this->flat_.data()};
  EXPECT_FALSE(cost.Evaluate(parameters, r.data(), nullptr));
}

// The camera cache is keyed by values: changing the intrinsics in place (as
// Ceres does between iterations) must change the residual.
TYPED_TEST(CornerCostTest, ChangedIntrinsicsAreSeenThroughTheCache) {
  using Camera = TypeParam;
  const auto& o = this->views_.observations.front();
  const CornerCost<Camera> cost(this->views_.target.points[o.point], o.uv);
  std::vector<double> params = this->camera_.truth;
  const double* parameters[] = {params.data(), this->poses_[o.frame].data(), this->flat_.data()};
  Eigen::Vector2d before, after;
  ASSERT_TRUE(cost.Evaluate(parameters, before.data(), nullptr));
  params[2] += 3.0;  // u0: the residual's x moves by exactly 3 px
  ASSERT_TRUE(cost.Evaluate(parameters, after.data(), nullptr));
  EXPECT_NEAR(after[0] - before[0], 3.0, kResidualTolerancePx);
  EXPECT_NEAR(after[1], before[1], kResidualTolerancePx);
}

// ---- RigCornerCost ----

TYPED_TEST(CornerCostTest, RigResidualIsProjectedMinusObserved) {
  using Camera = TypeParam;
  const Camera camera(to_params<Camera>(this->camera_.truth));
  for (const auto& o : this->views_.observations) {
    const Pose& T_rig_target = this->rig_target_[o.frame];
    const Eigen::Vector3d& X = this->views_.target.points[o.point];
    const Eigen::Vector3d Xc = conica::pose_rotation(this->cam_rig_) *
                                   (conica::pose_rotation(T_rig_target) * X + conica::pose_translation(T_rig_target)) +
                               conica::pose_translation(this->cam_rig_);
    Eigen::Vector2d uv, r;
    ASSERT_TRUE(camera.project(Xc, uv));
    const RigCornerCost<Camera> cost(X, o.uv, this->basis_[o.point]);
    const double* parameters[] = {this->camera_.truth.data(), this->cam_rig_.data(), T_rig_target.data(),
                                  this->flat_.data()};
    ASSERT_TRUE(cost.Evaluate(parameters, r.data(), nullptr));
    EXPECT_LT((r - (uv - o.uv)).norm(), kResidualTolerancePx);
  }
}

// With the true T_cam_rig, the rig cost of a view equals the single-camera
// cost of T_cam_rig T_rig_target, and so do the intrinsics' Jacobians.
TYPED_TEST(CornerCostTest, RigCostAgreesWithTheComposedPose) {
  using Camera = TypeParam;
  constexpr int N = Camera::kNumParams;
  const Pose cam_rig = rig_extrinsics();
  for (const auto& o : this->views_.observations) {
    const Eigen::Vector3d& X = this->views_.target.points[o.point];
    const Pose& rig_target = this->rig_target_[o.frame];
    const Pose composed = conica::compose(cam_rig, rig_target);
    const double* rig_parameters[] = {this->camera_.start.data(), cam_rig.data(), rig_target.data(), this->bow_.data()};
    const double* parameters[] = {this->camera_.start.data(), composed.data(), this->bow_.data()};
    Eigen::Vector2d r_rig, r;
    // NaN until written: an element that Evaluate leaves unwritten fails the comparison.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    Eigen::Matrix<double, 2, N, Eigen::RowMajor> dp_rig = Eigen::Matrix<double, 2, N, Eigen::RowMajor>::Constant(nan);
    Eigen::Matrix<double, 2, N, Eigen::RowMajor> dp = dp_rig;
    Eigen::Matrix<double, 2, kBowSize, Eigen::RowMajor> db_rig =
        Eigen::Matrix<double, 2, kBowSize, Eigen::RowMajor>::Constant(nan);
    Eigen::Matrix<double, 2, kBowSize, Eigen::RowMajor> db = db_rig;
    double* jac_rig[] = {dp_rig.data(), nullptr, nullptr, db_rig.data()};
    double* jac[] = {dp.data(), nullptr, db.data()};
    const BowBasis& B = this->basis_[o.point];
    ASSERT_TRUE(RigCornerCost<Camera>(X, o.uv, B).Evaluate(rig_parameters, r_rig.data(), jac_rig));
    ASSERT_TRUE(CornerCost<Camera>(X, o.uv, B).Evaluate(parameters, r.data(), jac));
    EXPECT_LT((r_rig - r).norm(), kResidualTolerancePx);
    EXPECT_LE((dp_rig - dp).cwiseAbs().maxCoeff(), kJacobianTolerance * dp.cwiseAbs().maxCoeff());
    EXPECT_LE((db_rig - db).cwiseAbs().maxCoeff(), kJacobianTolerance * dp.cwiseAbs().maxCoeff());
  }
}

TYPED_TEST(CornerCostTest, RigJacobiansMatchAutomaticDifferentiation) {
  using Camera = TypeParam;
  constexpr int N = Camera::kNumParams;
  for (const std::vector<double>& params : {this->camera_.truth, this->camera_.start}) {
    for (const auto& o : this->views_.observations) {
      const Eigen::Vector3d& X = this->views_.target.points[o.point];
      const BowBasis& B = this->basis_[o.point];
      const RigCornerCost<Camera> analytic(X, o.uv, B);
      const ceres::AutoDiffCostFunction<IndependentRigResidual<Camera>, 2, kPoseSize, kPoseSize, kBowSize> reference(
          new IndependentRigResidual<Camera>{params, X, o.uv, B});
      const double* parameters[] = {params.data(), this->cam_rig_.data(), this->rig_target_[o.frame].data(),
                                    this->bow_.data()};
      Eigen::Vector2d r_a, r_j;
      Eigen::Matrix<double, 2, N, Eigen::RowMajor> dp_a, dp_j;
      Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor> dcr_a, dcr_j, drt_a, drt_j;
      Eigen::Matrix<double, 2, kBowSize, Eigen::RowMajor> db_a, db_j;
      double* jac_a[] = {dp_a.data(), dcr_a.data(), drt_a.data(), db_a.data()};
      double* jac_j[] = {dcr_j.data(), drt_j.data(), db_j.data()};
      ASSERT_TRUE(analytic.Evaluate(parameters, r_a.data(), jac_a));
      ASSERT_TRUE(reference.Evaluate(parameters + 1, r_j.data(), jac_j));
      const Eigen::Vector3d Xc = eigen_transform(
          this->cam_rig_.data(), eigen_transform(this->rig_target_[o.frame].data(), bent(X, B, this->bow_.data())));
      ASSERT_TRUE(intrinsics_jacobian<Camera>(params, Xc, o.uv, dp_j));
      EXPECT_LT((r_a - r_j).norm(), kResidualTolerancePx);
      EXPECT_LE((dp_a - dp_j).cwiseAbs().maxCoeff(), kJacobianTolerance * dp_j.cwiseAbs().maxCoeff())
          << "d r / d params at frame " << o.frame << " point " << o.point;
      EXPECT_LE((dcr_a - dcr_j).cwiseAbs().maxCoeff(), kJacobianTolerance * dcr_j.cwiseAbs().maxCoeff())
          << "d r / d T_cam_rig at frame " << o.frame << " point " << o.point;
      EXPECT_LE((drt_a - drt_j).cwiseAbs().maxCoeff(), kJacobianTolerance * drt_j.cwiseAbs().maxCoeff())
          << "d r / d T_rig_target at frame " << o.frame << " point " << o.point;
      EXPECT_LE((db_a - db_j).cwiseAbs().maxCoeff(), kJacobianTolerance * drt_j.cwiseAbs().maxCoeff())
          << "d r / d bow at frame " << o.frame << " point " << o.point;

      // Each Jacobian alone, as Ceres asks when the other blocks are constant
      // (through the base class, as Ceres calls it).
      for (int only = 0; only < 4; ++only) {
        Eigen::Matrix<double, 2, N, Eigen::RowMajor> dp = Eigen::Matrix<double, 2, N, Eigen::RowMajor>::Zero();
        Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor> dcr, drt;
        Eigen::Matrix<double, 2, kBowSize, Eigen::RowMajor> db;
        dcr.setZero();
        drt.setZero();
        db.setZero();
        double* jac[] = {only == 0 ? dp.data() : nullptr, only == 1 ? dcr.data() : nullptr,
                         only == 2 ? drt.data() : nullptr, only == 3 ? db.data() : nullptr};
        Eigen::Vector2d r;
        ASSERT_TRUE(evaluate(analytic, parameters, r.data(), jac));
        EXPECT_LT((r - r_a).norm(), kResidualTolerancePx);
        if (only == 0) {
          EXPECT_LE((dp - dp_a).cwiseAbs().maxCoeff(), kJacobianTolerance * dp_a.cwiseAbs().maxCoeff());
        } else if (only == 1) {
          EXPECT_LE((dcr - dcr_a).cwiseAbs().maxCoeff(), kJacobianTolerance * dcr_a.cwiseAbs().maxCoeff());
        } else if (only == 2) {
          EXPECT_LE((drt - drt_a).cwiseAbs().maxCoeff(), kJacobianTolerance * drt_a.cwiseAbs().maxCoeff());
        } else {
          EXPECT_LE((db - db_a).cwiseAbs().maxCoeff(), kJacobianTolerance * drt_a.cwiseAbs().maxCoeff());
        }
      }
    }
  }
}

TYPED_TEST(CornerCostTest, RigCornerBehindTheCameraOrOutsideTheDomainFailsTheEvaluation) {
  using Camera = TypeParam;
  const RigCornerCost<Camera> cost(Eigen::Vector3d::Zero(), Eigen::Vector2d(600, 400));
  const Pose shift = (Pose() << 1, 0, 0, 0, 0, 0, -0.5).finished();  // X_cam = (0, 0, -1) after both
  Eigen::Vector2d r(0, 0);
  Eigen::Matrix<double, 2, Camera::kNumParams, Eigen::RowMajor> dp;
  Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor> dcr, drt;
  Eigen::Matrix<double, 2, kBowSize, Eigen::RowMajor> db;
  double* jacobians[] = {dp.data(), dcr.data(), drt.data(), db.data()};
  const double* behind[] = {this->camera_.truth.data(), shift.data(), shift.data(), this->flat_.data()};
  EXPECT_FALSE(cost.Evaluate(behind, r.data(), nullptr));
  EXPECT_FALSE(cost.Evaluate(behind, r.data(), jacobians));
  const Pose ahead = (Pose() << 1, 0, 0, 0, 0, 0, 0.5).finished();
  std::vector<double> params = this->camera_.truth;
  params[0] = 0.0;
  const double* outside[] = {params.data(), ahead.data(), ahead.data(), this->flat_.data()};
  EXPECT_FALSE(cost.Evaluate(outside, r.data(), nullptr));
}

}  // namespace
}  // namespace conica_calib_test
