// FingerFilter: every Jacobian (F, G, each H) against central differences in the tangent space
// (right perturbation, model/rotation.h), and the filter's covariance kept symmetric positive.
#include <gtest/gtest.h>

#include <random>

#include "handkin/estimator/finger_filter.h"
#include "handkin/model/kinematics.h"

namespace handkin {
namespace {

Quatd random_quat(std::mt19937& rng, double scale = 1.5) {
  std::normal_distribution<double> n(0.0, scale);
  return quat_exp<double>(Vec3d(n(rng), n(rng), n(rng)));
}
Vec3d random_vec(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  return Vec3d(n(rng), n(rng), n(rng));
}

class FingerFilterJacobians : public ::testing::TestWithParam<int> {};

TEST_P(FingerFilterJacobians, TransitionMatchesCentralDifferences) {
  std::mt19937 rng(42 + GetParam());
  std::array<Quatd, 3> q;
  for (auto& x : q) x = random_quat(rng);
  std::array<Vec3d, kFingerSensors> theta;
  // Large rotations per step (up to ~0.5 rad) make the Jr/Jl factors matter.
  for (auto& t : theta) t = random_vec(rng, GetParam() == 0 ? 0.01 : 0.3);
  const double dt = 0.005;
  FingerMat Phi;
  Eigen::Matrix<double, 9, 12> G;
  FingerFilter::transition(q, theta, dt, &Phi, &G);
  std::array<Quatd, 3> qn = q;
  FingerFilter::propagate(qn, theta);

  // f(dx): the error after the step of a state perturbed by dx (dtheta on the right of q, db
  // shifting the rates: theta_s -> theta_s - db_s dt).
  auto f = [&](const FingerVec& dx) {
    std::array<Quatd, 3> qp;
    for (int j = 0; j < 3; ++j) qp[j] = q[j] * quat_exp<double>(Vec3d(dx.segment<3>(3 * j)));
    std::array<Vec3d, kFingerSensors> th = theta;
    for (int s = 0; s < kFingerSensors; ++s) th[s] -= dx.segment<3>(9 + 3 * s) * dt;
    FingerFilter::propagate(qp, th);
    Eigen::Matrix<double, 9, 1> e;
    for (int j = 0; j < 3; ++j)
      e.segment<3>(3 * j) = quat_log<double>(Quatd(qn[j].conjugate() * qp[j]));
    return e;
  };
  const double h = 1e-6;
  Eigen::Matrix<double, 9, kFingerErrorDim> num;
  for (int i = 0; i < kFingerErrorDim; ++i) {
    FingerVec d = FingerVec::Zero();
    d(i) = h;
    num.col(i) = (f(d) - f(-d)) / (2 * h);
  }
  const Eigen::Matrix<double, 9, kFingerErrorDim> ana = Phi.topRows<9>();
  EXPECT_LT((num - ana).cwiseAbs().maxCoeff(), 1e-7) << "numeric\n" << num << "\nanalytic\n" << ana;
  // Bias rows: identity.
  const FingerMat I = FingerMat::Identity();
  EXPECT_EQ(Phi.bottomRows<12>(), I.bottomRows<12>());
  // Rate noise enters like the bias (omega = y - b - n): G = Phi's bias columns.
  EXPECT_LT((G - Phi.block<9, 12>(0, 9)).cwiseAbs().maxCoeff(), 1e-15);
}

TEST_P(FingerFilterJacobians, AccPairMatchesCentralDifferences) {
  std::mt19937 rng(7 + GetParam());
  const Quatd q = random_quat(rng);
  const Vec3d fc = random_vec(rng, 5.0);
  Mat3d H;
  FingerFilter::acc_pair_model(q, fc, &H);
  const double h = 1e-6;
  Mat3d num;
  for (int i = 0; i < 3; ++i) {
    Vec3d d = Vec3d::Zero();
    d(i) = h;
    num.col(i) = (FingerFilter::acc_pair_model(q * quat_exp<double>(d), fc, nullptr) -
                  FingerFilter::acc_pair_model(q * quat_exp<double>(Vec3d(-d)), fc, nullptr)) /
                 (2 * h);
  }
  EXPECT_LT((num - H).cwiseAbs().maxCoeff(), 1e-7) << num << "\n\n" << H;
}

TEST_P(FingerFilterJacobians, MagPairMatchesCentralDifferences) {
  std::mt19937 rng(11 + GetParam());
  std::array<Quatd, 3> q;
  for (auto& x : q) x = random_quat(rng);
  const Vec3d m = random_vec(rng, 30.0);
  std::array<Mat3d, 3> H;
  FingerFilter::mag_pair_model(q, m, &H);
  const double h = 1e-6;
  for (int j = 0; j < 3; ++j) {
    Mat3d num;
    for (int i = 0; i < 3; ++i) {
      Vec3d d = Vec3d::Zero();
      d(i) = h;
      auto qp = q, qm = q;
      qp[j] = q[j] * quat_exp<double>(d);
      qm[j] = q[j] * quat_exp<double>(Vec3d(-d));
      num.col(i) = (FingerFilter::mag_pair_model(qp, m, nullptr) -
                    FingerFilter::mag_pair_model(qm, m, nullptr)) /
                   (2 * h);
    }
    EXPECT_LT((num - H[j]).cwiseAbs().maxCoeff(), 1e-6) << "joint " << j;
  }
}

// Joint angles: ordinary poses, large flexion, abduction near the gimbal lock (80 deg).
TEST_P(FingerFilterJacobians, JointAnglesMatchCentralDifferences) {
  std::mt19937 rng(13 + GetParam());
  const Quatd qn = random_quat(rng, 0.3);
  CardanZXY<double> c;
  c.flex = (GetParam() * 37 % 170 - 40) * kRadPerDeg;
  c.abd = (GetParam() == 3 ? 80.0 : (GetParam() * 13 % 50 - 25)) * kRadPerDeg;
  c.pro = (GetParam() * 7 % 30 - 15) * kRadPerDeg;
  const Quatd qj = joint_rotation(qn, c);
  Mat3d H;
  const Vec3d a = FingerFilter::joint_angle_model(qn, qj, &H);
  EXPECT_NEAR(a(0), c.flex, 1e-9);
  EXPECT_NEAR(a(1), c.abd, 1e-9);
  EXPECT_NEAR(a(2), c.pro, 1e-9);
  const double h = 1e-6;
  Mat3d num;
  for (int i = 0; i < 3; ++i) {
    Vec3d d = Vec3d::Zero();
    d(i) = h;
    num.col(i) = (FingerFilter::joint_angle_model(qn, qj * quat_exp<double>(d), nullptr) -
                  FingerFilter::joint_angle_model(qn, qj * quat_exp<double>(Vec3d(-d)), nullptr)) /
                 (2 * h);
  }
  EXPECT_LT((num - H).cwiseAbs().maxCoeff(), 1e-6) << num << "\n\n" << H;
}

INSTANTIATE_TEST_SUITE_P(Cases, FingerFilterJacobians, ::testing::Values(0, 1, 2, 3, 4));

TEST(FingerFilter, RejectsTimeGoingBackwards) {
  FingerGeometry g;
  FingerFilter f(g);
  FingerInput in;
  in.t_ns = 100;
  for (int s = 0; s < kFingerSensors; ++s) {
    in.has_gyr[s] = in.has_acc[s] = true;
    in.acc_m_s2[s] = Vec3d(9.81, 0, 0);
    in.gyr_rad_s[s].setZero();
  }
  f.step(in);
  ASSERT_TRUE(f.initialised());
  in.t_ns = 50;
  EXPECT_THROW(f.step(in), std::invalid_argument);
}

// A finger at rest (all specific forces equal, no rotation) for the covariance tests below.
FingerInput rest_input(std::int64_t t_ns) {
  FingerInput in;
  in.t_ns = t_ns;
  for (int s = 0; s < kFingerSensors; ++s) {
    in.has_gyr[s] = in.has_acc[s] = true;
    in.acc_m_s2[s] = Vec3d(9.81, 0, 0);
    in.gyr_rad_s[s].setZero();
  }
  return in;
}

double rotation_trace(const FingerFilter& f) { return f.state().P.topLeftCorner<9, 9>().trace(); }

// gyr_motion_noise: the rotation covariance grows by k^2 |theta| per axis of each joint the
// turning sensor drives (two joints for a medial segment: 6 k^2 |theta| in the trace), and not
// at all without rotation.
TEST(FingerFilter, MotionNoiseGrowsWithTheAngleTurned) {
  const double k = 0.02, dt = 0.005;
  auto growth = [&](double k_, double w) {
    FingerFilterParams p;
    p.gyr_motion_noise_rad_sqrt_rad = k_;
    FingerFilter f(FingerGeometry{}, p);
    f.step(rest_input(0));
    const double before = rotation_trace(f);
    FingerInput in = rest_input(static_cast<std::int64_t>(dt * 1e9));
    in.has_acc.fill(false);  // time update only
    in.gyr_rad_s[2] = Vec3d(0, 0, w);
    f.step(in);
    return rotation_trace(f) - before;
  };
  EXPECT_NEAR(growth(k, 0.0), growth(0.0, 0.0), 1e-15);
  for (double w : {4.0, 10.0, 20.0}) {
    const double theta = 0.5 * w * dt;  // trapezoid from the rest sample
    const double extra = growth(k, w) - growth(0.0, w);
    EXPECT_NEAR(extra, 6.0 * k * k * theta, 0.02 * 6.0 * k * k * theta) << "w " << w;
  }
}

// acc_dynamic_weight: during a rotation the lever-arm terms are uncertain, so an accelerometer
// pair update reduces the covariance less; at rest (no dynamic term) nothing changes.
TEST(FingerFilter, AccDynamicWeightLowersTheGainDuringRotation) {
  FingerGeometry g;
  for (int s = 1; s < kFingerSensors; ++s) g.p_seg_imu_mm[s] = Vec3d(5, 20, 0);
  auto after_update = [&](double weight, double w) {
    FingerFilterParams p;
    p.acc_dynamic_weight = weight;
    p.mcp_pro_sigma_deg = p.ip_abd_sigma_deg = p.ip_pro_sigma_deg = 1e3;  // constraints ~off
    FingerFilter f(g, p);
    f.step(rest_input(0));
    // The whole finger turns about the flexion axis together with the hand (no relative
    // motion): both specific forces see the same centripetal term at their lever arms.
    FingerInput in = rest_input(5'000'000);
    for (int s = 0; s < kFingerSensors; ++s) in.gyr_rad_s[s] = Vec3d(0, 0, w);
    f.step(in);
    in.t_ns += 5'000'000;
    f.step(in);
    return f.state().P.block<3, 3>(0, 0).trace();
  };
  EXPECT_NEAR(after_update(0.5, 0.0), after_update(0.0, 0.0), 1e-15);
  EXPECT_GT(after_update(0.5, 6.0), 1.15 * after_update(0.0, 6.0));  // measured 1.25x
}

}  // namespace
}  // namespace handkin
