// FingerFilter: every Jacobian (F, G, each H) against central differences in the tangent space
// (right perturbation, model/rotation.h), and the filter's covariance kept symmetric positive.
#include <gtest/gtest.h>

#include <random>
#include <string>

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
// at all without rotation. k is magfree_thumb_motion_noise for the thumb without a magnetometer
// pair, else calibrated_motion_noise for a gyroscope the model calibrates, else
// gyr_motion_noise; the other two are not used (bitwise).
TEST(FingerFilter, MotionNoiseGrowsWithTheAngleTurned) {
  const double k = 0.02, dt = 0.005;
  struct Ks {
    double gyr = 0.0, calibrated = 0.0, thumb_free = 0.0;
  };
  auto growth = [&](Ks ks, bool thumb, bool with_mag, bool calibrated, double w) {
    FingerFilterParams p;
    p.gyr_motion_noise_rad_sqrt_rad = ks.gyr;
    p.calibrated_motion_noise_rad_sqrt_rad = ks.calibrated;
    p.magfree_thumb_motion_noise_rad_sqrt_rad = ks.thumb_free;
    FingerGeometry g;
    g.thumb = thumb;
    g.gyr_calibrated[2] = calibrated;
    FingerFilter f(g, p);
    FingerInput in0 = rest_input(0);
    f.step(in0);
    if (with_mag) {
      // The same instant again with a magnetometer pair only (no time to integrate): the pair
      // is seen from here on.
      in0.has_gyr.fill(false);
      in0.has_acc.fill(false);
      in0.has_mag_hand = in0.has_mag_tip = true;
      in0.mag_hand_ut = in0.mag_tip_ut = Vec3d(20, 0, -40);
      f.step(in0);
      EXPECT_TRUE(f.state().mag_seen);
    }
    const double before = rotation_trace(f);
    FingerInput in = rest_input(static_cast<std::int64_t>(dt * 1e9));
    in.has_acc.fill(false);  // time update only
    in.gyr_rad_s[2] = Vec3d(0, 0, w);
    f.step(in);
    return rotation_trace(f) - before;
  };
  for (bool thumb : {false, true}) {
    for (bool with_mag : {true, false}) {
      for (bool calibrated : {false, true}) {
        const bool free_thumb = thumb && !with_mag;
        // k in the slot that is used, and k in each of the two that are not.
        Ks used, unused1, unused2;
        if (free_thumb) {
          used.thumb_free = k;
          unused1.gyr = unused2.calibrated = k;
        } else if (calibrated) {
          used.calibrated = k;
          unused1.gyr = unused2.thumb_free = k;
        } else {
          used.gyr = k;
          unused1.calibrated = unused2.thumb_free = k;
        }
        const std::string what = std::string(thumb ? "thumb" : "finger") +
                                 (with_mag ? "" : " magfree") + (calibrated ? " calibrated" : "");
        EXPECT_NEAR(growth(used, thumb, with_mag, calibrated, 0.0),
                    growth(Ks{}, thumb, with_mag, calibrated, 0.0), 1e-15)
            << what;
        for (double w : {4.0, 10.0, 20.0}) {
          const double theta = 0.5 * w * dt;  // trapezoid from the rest sample
          const double none = growth(Ks{}, thumb, with_mag, calibrated, w);
          EXPECT_NEAR(growth(used, thumb, with_mag, calibrated, w) - none, 6.0 * k * k * theta,
                      0.02 * 6.0 * k * k * theta)
              << "w " << w << " " << what;
          EXPECT_EQ(growth(unused1, thumb, with_mag, calibrated, w), none)
              << "w " << w << " " << what;
          EXPECT_EQ(growth(unused2, thumb, with_mag, calibrated, w), none)
              << "w " << w << " " << what;
        }
      }
    }
  }
}

// FingerGeometry::from_model marks a sensor's gyroscope calibrated when the model's intrinsics
// carry its gyr_scale_misalignment (s = 0: the hand IMU), and only then.
TEST(FingerFilter, GeometryKnowsWhichGyroscopesTheModelCalibrates) {
  HandModel m;
  m.fingers[static_cast<int>(Finger::kMiddle)] = FingerModel{};
  m.intrinsics[kHandSensor].gyr_scale_misalignment = Mat3d::Identity();
  m.intrinsics[sensor_id(Finger::kMiddle, 1)].gyr_scale_misalignment = Mat3d::Identity();
  m.intrinsics[sensor_id(Finger::kMiddle, 2)].gyr_bias_rad_s = Vec3d::Zero();  // no matrix
  m.intrinsics[sensor_id(Finger::kIndex, 0)].gyr_scale_misalignment = Mat3d::Identity();
  const FingerGeometry g = FingerGeometry::from_model(m, Finger::kMiddle);
  EXPECT_FALSE(g.thumb);
  EXPECT_TRUE(g.gyr_calibrated[0]);
  EXPECT_FALSE(g.gyr_calibrated[1]);
  EXPECT_TRUE(g.gyr_calibrated[2]);
  EXPECT_FALSE(g.gyr_calibrated[3]);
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

// Zero-rate update: at rest (the hand filter says so and every gyroscope of the finger is still
// for rest_min_s) each gyroscope reads its bias, which the filter then estimates; not before
// rest_min_s, not without the hand's rest flag, not while a segment turns.
TEST(FingerFilter, ZeroRateUpdateEstimatesTheBiasesAtRest) {
  const std::array<Vec3d, kFingerSensors> bias = {
      Vec3d(0.02, -0.01, 0.005), Vec3d(-0.015, 0.03, 0.0), Vec3d(0.0, 0.01, -0.025),
      Vec3d(0.01, 0.01, 0.01)};
  auto run = [&](bool hand_at_rest, double turning_rad_s, double seconds) {
    FingerFilter f(FingerGeometry{});
    for (int i = 0; i * 0.005 <= seconds + 1e-9; ++i) {
      FingerInput in = rest_input(static_cast<std::int64_t>(i) * 5'000'000);
      for (int s = 0; s < kFingerSensors; ++s) in.gyr_rad_s[s] = bias[s];
      in.gyr_rad_s[2].z() += (i / 20) % 2 ? turning_rad_s : -turning_rad_s;  // 0.1 s each way
      in.hand_at_rest = hand_at_rest;
      f.step(in);
    }
    return f;
  };
  const FingerFilterParams defaults;
  EXPECT_EQ(run(true, 0.0, 0.9 * defaults.rest_min_s).diagnostics().rest_updates, 0);
  const FingerFilter rest = run(true, 0.0, 2.0);
  EXPECT_GT(rest.diagnostics().rest_updates, 300);
  for (int s = 0; s < kFingerSensors; ++s) {
    EXPECT_LT((rest.state().bias_rad_s[s] - bias[s]).norm(), 1e-3) << "sensor " << s;
    // The variance of each bias is down from the initial (0.02 rad/s)^2 by the updates.
    const double var = rest.state().P.block<3, 3>(9 + 3 * s, 9 + 3 * s).trace();
    EXPECT_LT(var, 3 * 1e-6) << s;
  }
  EXPECT_EQ(run(false, 0.0, 2.0).diagnostics().rest_updates, 0);
  EXPECT_EQ(run(true, 0.2, 2.0).diagnostics().rest_updates, 0);  // turning back and forth
}

// The abduction prior without magnetometers: the whole finger turns with the hand about
// gravity (the hand's dorsal axis vertical), so no accelerometer pair sees an MCP abduction
// error; the prior pulls it back to the neutral, and nothing else does. With a magnetometer pair
// present magfree_abd_sigma_deg is not used: the run is the same without it, bitwise.
TEST(FingerFilter, MagnetometerFreeAbductionPriorPullsTheMcpTowardTheNeutral) {
  auto run = [](double sigma_deg, bool use_mag, bool mag_data) {
    FingerFilterParams p;
    p.mcp_abd_sigma_deg = 0.0;
    p.magfree_abd_sigma_deg = sigma_deg;
    p.use_magnetometer = use_mag;
    FingerFilter f(FingerGeometry{}, p);
    f.step(rest_input(0));
    FingerFilterState st = f.state();
    st.q[0] = quat_exp<double>(Vec3d(5.0 * kRadPerDeg, 0, 0));  // 5 deg of MCP abduction error
    f.set_state(st);
    for (int i = 1; i <= 1000; ++i) {  // 5 s, all four bodies turning at 0.5 rad/s about x
      FingerInput in = rest_input(static_cast<std::int64_t>(i) * 5'000'000);
      for (int s = 0; s < kFingerSensors; ++s) in.gyr_rad_s[s] = Vec3d(0.5, 0, 0);
      in.has_mag_hand = in.has_mag_tip = mag_data;
      in.mag_hand_ut = in.mag_tip_ut = Vec3d(40, 0, 20);  // along the turning axis: no heading
      f.step(in);
    }
    return f;
  };
  auto mcp_abd_deg = [](const FingerFilter& f) {
    return FingerFilter::joint_angle_model(f.geometry().q_neutral[0], f.q_parent_child()[0],
                                           nullptr)(1) *
           kDegPerRad;
  };
  const double without = mcp_abd_deg(run(0.0, false, false));
  const double with = mcp_abd_deg(run(10.0, false, false));
  EXPECT_GT(std::abs(without), 4.5);  // unobservable: the error stays
  EXPECT_LT(std::abs(with), 1.0);     // measured 0.1 deg
  // A finger without a magnetometer pair in the data gets the prior too.
  EXPECT_LT(std::abs(mcp_abd_deg(run(10.0, true, false))), 1.0);
  // With magnetometer pairs (mcp_abd_sigma_deg = 0 here) there is no prior.
  const FingerFilter a = run(10.0, true, true), b = run(0.0, true, true);
  EXPECT_EQ(a.state().P, b.state().P);
  EXPECT_EQ(a.q_parent_child()[0].coeffs(), b.q_parent_child()[0].coeffs());
}

// constraint_sigma_per_flex: the PIP is flexed 60 deg with a 3 deg pronation error and nothing
// but the constraints acts (no accelerometer, no rotation). One constraint update pulls the
// pronation toward 0 by about P / (P + var): with the default 1 rad/rad the pronation
// constraint's sigma grows from 10 to about 61 deg at 60 deg of flexion, so the pull is many times
// weaker; at the neutral (no flexion) the parameter changes nothing, bitwise.
TEST(FingerFilter, ConstraintSigmaGrowsWithTheFlexion) {
  // The pull toward 0 of a 3 deg error of angle k (1: abduction, 2: pronation) at the PIP.
  auto pull = [](double per_flex, double flex_deg, int k = 2) {
    FingerFilterParams p;
    p.constraint_sigma_per_flex = per_flex;
    p.constraints_every_instant = true;  // constraints without accelerometers
    FingerFilter f(FingerGeometry{}, p);
    f.step(rest_input(0));
    FingerFilterState st = f.state();
    CardanZXY<double> c;
    c.flex = flex_deg * kRadPerDeg;
    (k == 1 ? c.abd : c.pro) = 3.0 * kRadPerDeg;
    st.q[1] = Quatd(from_cardan_zxy(c));
    f.set_state(st);
    FingerInput in = rest_input(5'000'000);
    in.has_acc.fill(false);
    f.step(in);
    const Quatd& q = f.q_parent_child()[1];
    return 3.0 -
           FingerFilter::joint_angle_model(f.geometry().q_neutral[1], q, nullptr)(k) * kDegPerRad;
  };
  const double without = pull(0.0, 60.0), with = pull(1.0, 60.0);
  EXPECT_GT(without, 0.3);         // about P / (P + var) = 25 / 125 of 3 deg: 0.6 deg
  EXPECT_LT(with, 0.2 * without);  // about 25 / (25 + 100 + 3600): 0.02 deg
  EXPECT_GT(with, 0.0);
  EXPECT_EQ(pull(1.0, 0.0), pull(0.0, 0.0));
  // Only the pronation rows: an abduction error is pulled the same with and without.
  EXPECT_GT(pull(0.0, 60.0, 1), 0.3);
  EXPECT_NEAR(pull(1.0, 60.0, 1), pull(0.0, 60.0, 1), 0.02);
}

// A covariance gone bad (here: negative) makes S not positive definite: the update is skipped
// and counted, the state stays finite instead of taking a gain from a meaningless inverse.
TEST(FingerFilter, SkipsAnUpdateWhoseInnovationCovarianceIsNotPositive) {
  FingerFilter f(FingerGeometry{});
  f.step(rest_input(0));
  FingerFilterState st = f.state();
  st.P = -FingerMat::Identity();
  f.set_state(st);
  FingerInput in = rest_input(10'000'000);
  in.acc_m_s2[1] = Vec3d(9.0, 3.0, 0.0);  // an innovation the update would act on
  f.step(in);
  EXPECT_GT(f.diagnostics().updates_skipped, 0);
  for (const Quatd& q : f.q_parent_child()) EXPECT_TRUE(q.coeffs().allFinite());
  for (int s = 0; s < kFingerSensors; ++s) EXPECT_TRUE(f.state().bias_rad_s[s].allFinite());

  FingerFilter g(FingerGeometry{});  // and a healthy filter skips nothing
  g.step(rest_input(0));
  g.step(in);
  EXPECT_EQ(g.diagnostics().updates_skipped, 0);
  EXPECT_GT(g.diagnostics().acc_accepted, 0);
}

// The prior's Huber threshold: a finger held at 30 deg of MCP abduction (a rotation about the
// vertical, which the accelerometer pairs do not see) is pulled toward the neutral less than with
// the plain prior, and a 5 deg one (inside the threshold) exactly as much.
TEST(FingerFilter, AbductionPriorHuberThresholdPullsFarAbductionLess) {
  // One constraint update from a held abduction with the rotation covariance at (2 deg)^2:
  // the pull is a0 P / (P + var), var = sigma^2 (plain) or sigma^2 |a0| / k (Huber).
  auto pull = [](double start_deg, double huber_deg) {
    FingerFilterParams p;
    p.use_magnetometer = false;
    p.magfree_abd_sigma_deg = 10.0;
    p.mcp_abd_huber_deg = huber_deg;
    FingerFilter f(FingerGeometry{}, p);
    f.step(rest_input(0));
    FingerFilterState st = f.state();
    st.q[0] = quat_exp<double>(Vec3d(start_deg * kRadPerDeg, 0, 0));
    st.P.topLeftCorner<9, 9>() =
        std::pow(2.0 * kRadPerDeg, 2) * Eigen::Matrix<double, 9, 9>::Identity();
    f.set_state(st);
    f.step(rest_input(5'000'000));
    return start_deg - FingerFilter::joint_angle_model(f.geometry().q_neutral[0],
                                                       f.q_parent_child()[0], nullptr)(1) *
                           kDegPerRad;
  };
  const double plain = pull(30.0, 0.0), huber = pull(30.0, 10.0);
  EXPECT_NEAR(plain, 30.0 * 4.0 / 104.0, 0.15);       // 1.15 deg
  EXPECT_NEAR(huber, 30.0 * 4.0 / 304.0, 0.15);       // 0.39 deg: var x 3 at 30 deg, k = 10 deg
  EXPECT_GT(huber, 0.0);                              // still toward the neutral
  EXPECT_DOUBLE_EQ(pull(5.0, 10.0), pull(5.0, 0.0));  // inside the threshold: the same prior
}

// acc_direction_sigma: each pair's noise grows by 2 (sigma |f|)^2 per axis (a fixed direction
// error of each accelerometer), so an update at rest reduces the tilt covariance less.
TEST(FingerFilter, AccDirectionSigmaLowersTheGainOfThePairs) {
  auto after_update = [](double sigma) {
    FingerFilterParams p;
    p.acc_direction_sigma_rad = sigma;
    p.mcp_pro_sigma_deg = p.ip_abd_sigma_deg = p.ip_pro_sigma_deg = 1e3;  // constraints ~off
    p.mcp_abd_sigma_deg = p.magfree_abd_sigma_deg = 0.0;
    FingerFilter f(FingerGeometry{}, p);
    f.step(rest_input(0));
    f.step(rest_input(5'000'000));
    // The tilt axes the pair sees (gravity is along x here): y and z of the MCP's rotation.
    return f.state().P(1, 1) + f.state().P(2, 2);
  };
  const double white = after_update(0.0), with = after_update(0.0175);
  // R goes from 2 e_a^2 to 2 e_a^2 + 2 (0.0175 |g|)^2 per axis; with a prior far wider than R
  // the tilt variance after the update scales with R: x 19.4 (measured 18.0; the neighbouring
  // joints' pairs share a little of it).
  const double e_a = FingerFilterParams{}.acc_noise_m_s2, kt = 0.0175 * 9.81;
  const double expected = 1.0 + (kt * kt) / (e_a * e_a);
  EXPECT_GT(with / white, 0.8 * expected);
  EXPECT_LT(with / white, 1.2 * expected);
  EXPECT_EQ(after_update(0.0), white);
}

}  // namespace
}  // namespace handkin
