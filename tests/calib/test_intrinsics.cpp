// Sensor intrinsics (calib/intrinsics.h): the magnetometer ellipsoid fit recovers a known hard
// and soft iron, the Allan-variance fit recovers known noise densities and random walks, both on
// series drawn with the simulator's sensor model (SPEC §9 values of docs/simulator.md), and the
// whole intrinsics step recovers the simulator's true gyroscope noise from a `static` recording.
// The attitude-aided magnetometer fit (the hand's magnetometer, which never covers the sphere)
// recovers a known hard iron from turns of ±40° about two axes with gyroscope bias, scale errors
// and noise, refuses one-axis turns and a still hand, and its costs pass the GradientChecker.
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "handkin/calib/calibration.h"
#include "handkin/calib/data.h"
#include "handkin/calib/intrinsics.h"
#include "handkin/calib/steps.h"
#include "handkin/io/model_yaml.h"
#include "handkin/sim/simulator.h"

namespace handkin::calib {
namespace {

Quatd random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Quatd q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized();
}

/// Raw magnetometer samples of a chip with soft iron D and hard iron h in the earth field
/// (49 µT, 67° dip), turned through the given orientations: raw = quant(D R^T B + h + noise).
std::vector<Vec3d> mag_samples(const std::vector<Quatd>& q_G_imu, const Mat3d& D, const Vec3d& h,
                               double noise_ut, std::mt19937_64& rng) {
  const Vec3d B_G(0.0, 19.1, -45.1);
  std::normal_distribution<double> n(0.0, noise_ut);
  const double quantum = 0.092;
  std::vector<Vec3d> raw;
  for (const Quatd& q : q_G_imu) {
    Vec3d m = D * (q.conjugate() * B_G) + h + Vec3d(n(rng), n(rng), n(rng));
    for (int a = 0; a < 3; ++a) m[a] = quantum * std::round(m[a] / quantum);
    raw.push_back(m);
  }
  return raw;
}

/// A soft iron like the simulator's: I + symmetric, 3 % sd per entry.
Mat3d soft_iron_matrix(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 0.03);
  Mat3d E;
  E << n(rng), n(rng), n(rng), 0, n(rng), n(rng), 0, 0, n(rng);
  E.triangularView<Eigen::StrictlyLower>() = E.transpose().triangularView<Eigen::StrictlyLower>();
  return Mat3d::Identity() + E;
}

/// A simulated recording of `protocol` (SPEC §7) and what make_recording() makes of it.
struct Simulated {
  sim::SimRecording rec;
  CalibRecording cr;
};
Simulated simulated(const std::string& protocol, std::uint64_t seed, unsigned fingers) {
  sim::SimOptions so;
  so.protocol = protocol;
  so.seed = seed;
  so.fingers = fingers;
  Simulated out{sim::simulate(so), {}};
  out.cr = make_recording(out.rec.meta, out.rec.samples, protocol);
  return out;
}

/// The intrinsics step (add_intrinsics) into an empty model with a fit report and, when asked,
/// an uncertainty block.
HandModel intrinsics_of(const std::vector<CalibRecording>& recs, bool uncertainty = true) {
  HandModel m;
  m.fit = FitReport{};
  if (uncertainty) m.uncertainty = ModelUncertainty{};
  add_intrinsics(recs, FitOptions{}, m);
  return m;
}

/// The fit report of m has a verdict for `parameter`, and it is v.
void expect_verdict(const HandModel& m, const std::string& parameter, Verdict v) {
  ASSERT_TRUE(m.fit.has_value());
  bool found = false;
  for (const ParameterVerdict& pv : m.fit->verdicts)
    if (pv.parameter == parameter) {
      found = true;
      EXPECT_EQ(pv.verdict, v) << parameter << ": " << pv.reason;
    }
  EXPECT_TRUE(found) << "no verdict for " << parameter;
}

TEST(Magnetometer, RecoversKnownHardAndSoftIron) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    std::mt19937_64 rng(seed);
    const Mat3d D = soft_iron_matrix(rng);
    std::normal_distribution<double> hn(0.0, 8.0);
    const Vec3d h(hn(rng), hn(rng), hn(rng));
    std::vector<Quatd> q;
    for (int i = 0; i < 2000; ++i) q.push_back(random_rotation(rng));
    const auto raw = mag_samples(q, D, h, 0.2, rng);
    const auto mc = fit_magnetometer(raw);
    ASSERT_TRUE(mc.has_value()) << "seed " << seed;
    // Hard iron: 2000 samples of 0.2 µT noise fix the centre to a few hundredths of a µT.
    EXPECT_LT((mc->hard_iron_ut - h).norm(), 0.1)
        << "seed " << seed << ": found " << mc->hard_iron_ut.transpose() << ", true "
        << h.transpose();
    // Soft iron: the corrected field S (raw - h) must be the field in the IMU up to one
    // rotation-free scale. A symmetric S can only be D^-1 times a scale (D is symmetric here),
    // so compare the shapes.
    const Mat3d Dinv = D.inverse();
    const double scale = mc->soft_iron.norm() / Dinv.norm();
    EXPECT_LT((mc->soft_iron / scale - Dinv).norm(), 2e-3) << "seed " << seed;
    // The corrected norm is constant to the noise.
    EXPECT_LT(mc->residual_rms_ut, 0.3) << "seed " << seed;
    EXPECT_GT(mc->coverage, 0.25);  // 1/3 for uniform directions; soft iron skews them
  }
}

TEST(Magnetometer, RobustToADisturbance) {
  std::mt19937_64 rng(7);
  const Mat3d D = soft_iron_matrix(rng);
  const Vec3d h(5.0, -7.0, 3.0);
  std::vector<Quatd> q;
  for (int i = 0; i < 2000; ++i) q.push_back(random_rotation(rng));
  auto raw = mag_samples(q, D, h, 0.2, rng);
  // A ferromagnetic object near the sensor for 10 % of the samples: 15 µT along one direction.
  for (std::size_t i = 0; i < 200; ++i) raw[i] += Vec3d(15.0, 0.0, 0.0);
  const auto mc = fit_magnetometer(raw);
  ASSERT_TRUE(mc.has_value());
  EXPECT_LT((mc->hard_iron_ut - h).norm(), 0.5) << mc->hard_iron_ut.transpose();
}

TEST(Magnetometer, RefusesTooFewDirections) {
  // Turning about one axis only: the directions lie on a cone, the ellipsoid is not determined.
  std::mt19937_64 rng(3);
  std::vector<Quatd> q;
  for (int i = 0; i < 2000; ++i) q.push_back(Quatd(Eigen::AngleAxisd(0.003 * i, Vec3d::UnitZ())));
  const auto raw = mag_samples(q, Mat3d::Identity(), Vec3d(3, 4, 5), 0.2, rng);
  EXPECT_FALSE(fit_magnetometer(raw).has_value());
}

// ---- Attitude-aided magnetometer fit ------------------------------------------------------------

/// A hand-only recording on a 100 Hz grid: rest 3 s, turns for 24 s, rest 3 s. The orientation is
/// R_G_imu(t) = Rz(0.7) Rx(A a(t)) Ry(B b(t)) with a, b sums of sinusoids under a smooth window;
/// the grid gyroscope carries a residual bias, a scale/misalignment error and white noise, the
/// accelerometer gravity plus noise, the magnetometer D R^T B + h + noise, quantised.
struct TurnSpec {
  double amp_x_deg = 40.0, amp_y_deg = 40.0;
  Vec3d residual_bias_rad_s = Vec3d(3e-4, -2e-4, 2.5e-4);
  Mat3d gyr_error = Mat3d::Zero();  ///< E: rate = (I + E) ω + b
  Vec3d acc_bias_m_s2 = Vec3d(0.08, -0.12, 0.05);
  /// Amplitude of the hand's own acceleration per axis (sinusoids of 2.7-3.7 s period), m/s²:
  /// 0.1 is a hand turning about the wrist with some sway.
  double acc_sway_m_s2 = 0.1;
  /// The IMU's offset from the centre of the turns (IMU axes, m): its centripetal and tangential
  /// acceleration, d²/dt² (R_G_imu r), follows the turns (0: turns about the IMU itself).
  Vec3d lever_arm_m = Vec3d::Zero();
  double gyr_noise_rad_s = 5.2e-3;  ///< per grid sample (5.2e-4 rad/s/√Hz at 100 Hz)
  double mag_noise_ut = 0.2;
};

Quatd turn_orientation(const TurnSpec& sp, double t) {
  const double t0 = 3.0, t1 = 27.0, ramp = 1.5;
  auto smooth = [](double u) {
    u = std::clamp(u, 0.0, 1.0);
    return u * u * u * (10 - 15 * u + 6 * u * u);
  };
  const double w = smooth((t - t0) / ramp) * smooth((t1 - t) / ramp);
  const double a = w * (0.7 * std::sin(2 * M_PI * t / 5.3) + 0.3 * std::sin(2 * M_PI * t / 2.1));
  const double b =
      w * (0.7 * std::sin(2 * M_PI * t / 4.1 + 1.0) + 0.3 * std::sin(2 * M_PI * t / 1.7));
  const double k = M_PI / 180.0;
  return Quatd(Eigen::AngleAxisd(0.7, Vec3d::UnitZ())) *
         Quatd(Eigen::AngleAxisd(sp.amp_x_deg * k * a, Vec3d::UnitX())) *
         Quatd(Eigen::AngleAxisd(sp.amp_y_deg * k * b, Vec3d::UnitY()));
}

CalibRecording turning_hand(const TurnSpec& sp, const Mat3d& D, const Vec3d& h,
                            std::mt19937_64& rng) {
  const double dt = 0.01, T = 30.0;
  const std::size_t n = static_cast<std::size_t>(T / dt);
  CalibRecording rec;
  rec.name = "synthetic";
  rec.dt_s = dt;
  rec.size = n;
  SensorSeries& ser = rec.sensors[kHandSensor];
  std::normal_distribution<double> g(0.0, 1.0);
  const Vec3d B_G(0.0, 19.1, -45.1);
  const double eps = 1e-4;
  auto rate = [&](double t) {
    const Quatd a = turn_orientation(sp, t - eps), b = turn_orientation(sp, t + eps);
    return Vec3d(quat_log<double>(a.conjugate() * b) / (2 * eps));
  };
  for (std::size_t i = 0; i < n; ++i) {
    const double t = i * dt;
    const Quatd q = turn_orientation(sp, t);
    const Vec3d w = rate(t);
    const Vec3d dw = (rate(t + 1e-3) - rate(t - 1e-3)) / 2e-3;
    ser.gyr_rad_s.push_back((Mat3d::Identity() + sp.gyr_error) * w + sp.residual_bias_rad_s +
                            sp.gyr_noise_rad_s * Vec3d(g(rng), g(rng), g(rng)));
    ser.dgyr_rad_s2.push_back((Mat3d::Identity() + sp.gyr_error) * dw);
    // Gravity, the hand's own acceleration, a bias and noise.
    Vec3d lin =
        sp.acc_sway_m_s2 * Vec3d(std::sin(2.3 * t), std::cos(1.7 * t), std::sin(3.1 * t + 1));
    if (!sp.lever_arm_m.isZero()) {
      const double e2 = 1e-3;
      lin += (turn_orientation(sp, t + e2) * sp.lever_arm_m - 2.0 * (q * sp.lever_arm_m) +
              turn_orientation(sp, t - e2) * sp.lever_arm_m) /
             (e2 * e2);
    }
    ser.acc_m_s2.push_back(q.conjugate() * (Vec3d(0, 0, 9.81) + lin) + sp.acc_bias_m_s2 +
                           0.02 * Vec3d(g(rng), g(rng), g(rng)));
    Vec3d m = D * (q.conjugate() * B_G) + h + sp.mag_noise_ut * Vec3d(g(rng), g(rng), g(rng));
    for (int a = 0; a < 3; ++a) m[a] = 0.092 * std::round(m[a] / 0.092);
    ser.mag_ut.push_back(m);
    rec.raw[kHandSensor].mag.t_s.push_back(t);
    rec.raw[kHandSensor].mag.v.push_back(m);
  }
  return rec;
}

TEST(MagnetometerAttitude, RecoversHardIronFromTurnsAboutTwoAxes) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    std::mt19937_64 rng(100 + seed);
    const Mat3d D = soft_iron_matrix(rng);
    std::normal_distribution<double> hn(0.0, 8.0), en(0.0, 0.01);
    const Vec3d h(hn(rng), hn(rng), hn(rng));
    TurnSpec sp;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) sp.gyr_error(i, j) = en(rng);
    const CalibRecording rec = turning_hand(sp, D, h, rng);
    // The ellipsoid fit refuses these directions (±40° about two axes is a patch, not a sphere).
    const auto am = fit_magnetometer_attitude({rec}, kHandSensor, DataOptions{});
    ASSERT_TRUE(am.has_value()) << "seed " << seed;
    EXPECT_EQ(am->pieces, 2u);
    // The corrected field S (raw - h) = D^-1 (D B + h_true - h) up to the scale of S, so the
    // hard-iron error is what matters for the heading: well under 1 µT.
    EXPECT_LT((am->hard_iron_ut - h).norm(), 1.0)
        << "seed " << seed << ": found " << am->hard_iron_ut.transpose() << ", true "
        << h.transpose() << ", acc sd " << am->acc_sigma_m_s2 << ", bias "
        << am->acc_bias_m_s2.transpose();
    EXPECT_NE(am->hard_iron_verdict, Verdict::kNotExcited) << am->hard_iron_reason;
    // The reported sd is honest: the error within 3 sd per axis.
    for (int a = 0; a < 3; ++a)
      EXPECT_LT(std::abs(am->hard_iron_ut[a] - h[a]), 3.0 * am->hard_iron_sd_ut[a])
          << "seed " << seed << " axis " << a << " sd " << am->hard_iron_sd_ut[a];
    // The field's dip: vertical / horizontal = tan 67° (the scale of S comes from its prior).
    EXPECT_NEAR(std::atan2(-am->field_vertical_ut, am->field_horizontal_ut) * 180 / M_PI, 67.0,
                1.0);
  }
}

TEST(MagnetometerAttitude, HardIronWithinAThirdOfAMicroteslaWithoutGyroscopeScaleErrors) {
  // Only a residual gyroscope bias (the rest estimate's error) and noise: the turns fix h to
  // within 0.3 µT. (With the 1 % scale errors above, which the magnetometer sees only through the
  // turns' size, it is 0.2-0.9 µT.)
  for (std::uint64_t seed : {1u, 2u}) {
    std::mt19937_64 rng(200 + seed);
    const Mat3d D = soft_iron_matrix(rng);
    std::normal_distribution<double> hn(0.0, 8.0);
    const Vec3d h(hn(rng), hn(rng), hn(rng));
    TurnSpec sp;
    sp.acc_sway_m_s2 = 0.0;
    const CalibRecording rec = turning_hand(sp, D, h, rng);
    const auto am = fit_magnetometer_attitude({rec}, kHandSensor, DataOptions{});
    ASSERT_TRUE(am.has_value());
    EXPECT_LT((am->hard_iron_ut - h).norm(), 0.3)
        << "seed " << seed << ": found " << am->hard_iron_ut.transpose() << ", true "
        << h.transpose();
  }
}

TEST(MagnetometerAttitude, HardIronSdCoversTheHandsOwnAcceleration) {
  // The IMU 15 cm from the centre of the turns: its centripetal and tangential acceleration
  // follows the turns, so part of it is common to the accelerometer windows and correlated with
  // the gyroscope's errors (1 % scale/misalignment); the fit absorbs it, and the model's
  // covariance (white window errors of the windows' spread) under-covers (measured worst
  // |err|/sd 3.7). The own-acceleration term, from | |a| - g | in the windows, covers it
  // (measured worst 1.4). On clean data (no own acceleration) the term vanishes: sd within 7 %
  // of the model's (measured).
  double worst_model = 0.0, worst = 0.0;
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    std::mt19937_64 rng(400 + seed);
    const Mat3d D = soft_iron_matrix(rng);
    std::normal_distribution<double> hn(0.0, 8.0), en(0.0, 0.01);
    const Vec3d h(hn(rng), hn(rng), hn(rng));
    TurnSpec sp;
    sp.acc_sway_m_s2 = 0.0;
    sp.lever_arm_m = Vec3d(0.15, 0.02, 0.03);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) sp.gyr_error(i, j) = en(rng);
    const CalibRecording rec = turning_hand(sp, D, h, rng);
    const auto am = fit_magnetometer_attitude({rec}, kHandSensor, DataOptions{});
    ASSERT_TRUE(am.has_value());
    // √(mean q_w): the lever arm's acceleration along gravity, less the 0.02 m/s² noise.
    EXPECT_GT(am->own_acc_rms_m_s2, 0.1) << "seed " << seed;
    EXPECT_LT(am->own_acc_rms_m_s2, 0.4) << "seed " << seed;
    for (int a = 0; a < 3; ++a) {
      const double err = std::abs(am->hard_iron_ut[a] - h[a]);
      worst_model = std::max(worst_model, err / am->hard_iron_model_sd_ut[a]);
      worst = std::max(worst, err / am->hard_iron_sd_ut[a]);
      EXPECT_GE(am->hard_iron_sd_ut[a], am->hard_iron_model_sd_ut[a]);
    }
  }
  EXPECT_GT(worst_model, 3.0) << "the model's sd alone covers: the test shows nothing";
  EXPECT_LT(worst, 3.0);
  for (std::uint64_t seed : {1u, 2u}) {
    std::mt19937_64 rng(500 + seed);
    const Mat3d D = soft_iron_matrix(rng);
    TurnSpec sp;
    sp.acc_sway_m_s2 = 0.0;
    const CalibRecording rec = turning_hand(sp, D, Vec3d(4, -7, 3), rng);
    const auto am = fit_magnetometer_attitude({rec}, kHandSensor, DataOptions{});
    ASSERT_TRUE(am.has_value());
    EXPECT_LT(am->own_acc_rms_m_s2, 0.01) << "seed " << seed;
    for (int a = 0; a < 3; ++a)
      EXPECT_LT(am->hard_iron_sd_ut[a], 1.1 * am->hard_iron_model_sd_ut[a])
          << "seed " << seed << " axis " << a << ": sd " << am->hard_iron_sd_ut[a] << ", model's "
          << am->hard_iron_model_sd_ut[a];
  }
}

TEST(MagnetometerAttitude, SoftIronShapeTowardTruthOrPrior) {
  // The soft iron's shape is learnt from the turns or left to the prior toward I: never worse
  // than I by more than the noise.
  std::mt19937_64 rng(21);
  const Mat3d D = soft_iron_matrix(rng);
  const Vec3d h(6.0, -9.0, 4.0);
  TurnSpec sp;
  const CalibRecording rec = turning_hand(sp, D, h, rng);
  const auto am = fit_magnetometer_attitude({rec}, kHandSensor, DataOptions{});
  ASSERT_TRUE(am.has_value());
  const Mat3d Dinv = D.inverse();
  const double scale = std::cbrt(am->soft_iron.determinant() / Dinv.determinant());
  const double err_fit = (am->soft_iron / scale - Dinv).norm();
  const double err_identity =
      (Mat3d::Identity() / std::cbrt(1.0 / Dinv.determinant()) - Dinv).norm();
  EXPECT_LT(err_fit, err_identity + 0.01) << "fit " << err_fit << " identity " << err_identity;
  EXPECT_LT((am->hard_iron_ut - h).norm(), 1.0) << am->hard_iron_ut.transpose();
  // The data leave S's scale free (S and the field scale together): it must not collapse (an
  // untied fit gave 0.14 here). The written scale follows the ellipsoid's convention (corrected
  // magnitude = mean |m - h|), which differs from D⁻¹'s by D's own scale (3 % per entry here:
  // measured 1.077).
  EXPECT_NEAR(scale, 1.0, 0.1) << "soft-iron scale";
}

TEST(MagnetometerAttitude, RefusesTurnsAboutOneAxis) {
  std::mt19937_64 rng(5);
  const Mat3d D = soft_iron_matrix(rng);
  TurnSpec sp;
  sp.amp_y_deg = 0.0;
  const CalibRecording rec = turning_hand(sp, D, Vec3d(5, -3, 8), rng);
  const auto am = fit_magnetometer_attitude({rec}, kHandSensor, DataOptions{});
  ASSERT_TRUE(am.has_value());
  EXPECT_EQ(am->hard_iron_verdict, Verdict::kNotExcited) << am->hard_iron_reason;
  // The unobservable direction is the rotation axis (x).
  EXPECT_GT(std::abs(am->hard_iron_worst_direction.x()), 0.9)
      << am->hard_iron_worst_direction.transpose();
  EXPECT_NE(am->hard_iron_reason.find("did not turn about enough axes"), std::string::npos);
}

TEST(MagnetometerAttitude, RefusesAStillHand) {
  std::mt19937_64 rng(6);
  TurnSpec sp;
  sp.amp_x_deg = sp.amp_y_deg = 0.0;
  const CalibRecording rec = turning_hand(sp, Mat3d::Identity(), Vec3d(5, -3, 8), rng);
  const auto am = fit_magnetometer_attitude({rec}, kHandSensor, DataOptions{});
  // A still hand is one long rest: one piece, no turn.
  if (am) {
    EXPECT_EQ(am->hard_iron_verdict, Verdict::kNotExcited) << am->hard_iron_reason;
    EXPECT_EQ(am->soft_iron_verdict, Verdict::kNotExcited) << am->soft_iron_reason;
  }
  // And add_intrinsics writes no hard iron for it, with the reason.
  HandModel m = intrinsics_of({rec}, false);
  EXPECT_FALSE(m.intrinsics[kHandSensor].mag_hard_iron_ut.has_value());
  expect_verdict(m, "intrinsics.hand.mag_soft_iron", Verdict::kNotExcited);
}

TEST(MagnetometerAttitude, StrapdownJacobianMatchesAPerturbedBias) {
  // K(t) predicts how the strapdown orientation changes with a gyroscope bias change: compare
  // with the strapdown of the recording with the bias actually changed.
  std::mt19937_64 rng(8);
  TurnSpec sp;
  sp.gyr_noise_rad_s = 0.0;
  sp.residual_bias_rad_s.setZero();
  CalibRecording rec = turning_hand(sp, Mat3d::Identity(), Vec3d::Zero(), rng);
  std::vector<MagPiece> pieces;
  std::vector<MagAttitudeSample> samples;
  collect_mag_pieces(rec, kHandSensor, DataOptions{}, 1, pieces, samples);
  ASSERT_EQ(pieces.size(), 2u);
  Eigen::Matrix<double, 12, 1> theta;
  theta << 2e-3, -1e-3, 1.5e-3, 0.01, -0.005, 0.004, 0.002, -0.01, 0.006, -0.003, 0.001, 0.008;
  Mat3d E;
  E << theta[3], theta[4], theta[5], theta[6], theta[7], theta[8], theta[9], theta[10], theta[11];
  for (std::size_t i = 0; i < rec.size; ++i)
    rec.sensors[kHandSensor].gyr_rad_s[i] =
        (Mat3d::Identity() + E) * rec.sensors[kHandSensor].gyr_rad_s[i] + theta.head<3>();
  std::vector<MagPiece> pieces2;
  std::vector<MagAttitudeSample> samples2;
  collect_mag_pieces(rec, kHandSensor, DataOptions{}, 1, pieces2, samples2);
  ASSERT_EQ(samples2.size(), samples.size());
  double worst = 0.0, worst_change = 0.0;
  for (std::size_t i = 0; i < samples.size(); i += 7) {
    // Δ' = Δ Exp(K θ) to first order (θ is the error added): compare rotation vectors.
    const Mat3d pred =
        samples[i].R_anchor_imu *
        Eigen::AngleAxisd(Quatd(quat_exp<double>(samples[i].K * theta))).toRotationMatrix();
    const Mat3d d = pred.transpose() * samples2[i].R_anchor_imu;
    worst = std::max(worst, Eigen::AngleAxisd(d).angle());
    worst_change = std::max(
        worst_change,
        Eigen::AngleAxisd(samples[i].R_anchor_imu.transpose() * samples2[i].R_anchor_imu).angle());
  }
  EXPECT_GT(worst_change, 0.02);          // the errors turn the strapdown by > 1°
  EXPECT_LT(worst, 0.03 * worst_change);  // K predicts it to first order
}

TEST(MagnetometerAttitude, CostsPassTheGradientChecker) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  auto rv = [&](double s) { return Vec3d(s * n(rng), s * n(rng), s * n(rng)); };
  MagAttitudeSample smp;
  smp.R_anchor_imu = Quatd(quat_exp<double>(rv(0.5))).toRotationMatrix();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 12; ++j) smp.K(i, j) = 3.0 * n(rng);
  smp.raw_ut = rv(30.0);
  const Vec3d u = rv(1.0).normalized();
  const Vec3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
  double s[6] = {1.02, 0.01, -0.02, 0.97, 0.015, 1.03};
  double h[3] = {4.0, -6.0, 2.0};
  double f[2] = {19.0, -45.0};
  double psi[1] = {0.4};
  double db[3] = {1e-3, -2e-3, 5e-4};
  double e[9] = {0.01, -0.004, 0.002, 0.003, -0.01, 0.006, 0.0, 0.008, 0.005};
  {
    std::unique_ptr<ceres::CostFunction> cost(MagAttitudeCost::Create(smp, u, e1, e2, 0.5));
    std::vector<const ceres::Manifold*> manifolds(6, nullptr);
    ceres::NumericDiffOptions nd;
    ceres::GradientChecker checker(cost.get(), &manifolds, nd);
    ceres::GradientChecker::ProbeResults results;
    const double* params[] = {s, h, f, psi, db, e};
    EXPECT_TRUE(checker.Probe(params, 1e-7, &results)) << results.error_log;
    EXPECT_LT(results.maximum_relative_error, 1e-7);
  }
  {
    double ba[3] = {0.1, -0.05, 0.2};
    std::unique_ptr<ceres::CostFunction> cost(AccAttitudeCost::Create(
        {smp.R_anchor_imu, Mat3d::Identity()}, {smp.K, StrapdownJacobian::Constant(0.5)},
        {rv(9.81), rv(9.81)}, rv(9.81), 0.3));
    std::vector<const ceres::Manifold*> manifolds(3, nullptr);
    ceres::NumericDiffOptions nd;
    ceres::GradientChecker checker(cost.get(), &manifolds, nd);
    ceres::GradientChecker::ProbeResults results;
    const double* params[] = {db, e, ba};
    EXPECT_TRUE(checker.Probe(params, 1e-7, &results)) << results.error_log;
    EXPECT_LT(results.maximum_relative_error, 1e-7);
  }
  {
    Eigen::Matrix<double, 6, 1> s0, sd;
    s0 << 1, 0, 0, 1, 0, 1;
    sd.setConstant(0.05);
    std::unique_ptr<ceres::CostFunction> cost(BlockPrior<6>::Create(s0, sd));
    std::vector<const ceres::Manifold*> manifolds(1, nullptr);
    ceres::NumericDiffOptions nd;
    ceres::GradientChecker checker(cost.get(), &manifolds, nd);
    ceres::GradientChecker::ProbeResults results;
    const double* params[] = {s};
    EXPECT_TRUE(checker.Probe(params, 1e-7, &results)) << results.error_log;
  }
  // The residual vanishes at a consistent sample: raw = S^-1 Exp(Kθ) Δ^T m0 + h.
  Mat3d S;
  S << s[0], s[1], s[2], s[1], s[3], s[4], s[2], s[4], s[5];
  Eigen::Matrix<double, 12, 1> th;
  th << db[0], db[1], db[2], e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8];
  const Vec3d m0 = f[0] * (std::cos(psi[0]) * e1 + std::sin(psi[0]) * e2) + f[1] * u;
  const Mat3d Rk = Quatd(quat_exp<double>(Vec3d(-(smp.K * th)))).toRotationMatrix();
  smp.raw_ut = S.inverse() * (Rk.transpose() * (smp.R_anchor_imu.transpose() * m0)) +
               Vec3d(h[0], h[1], h[2]);
  MagAttitudeCost c(smp, u, e1, e2, 0.5);
  Vec3d r;
  c(s, h, f, psi, db, e, r.data());
  EXPECT_LT(r.norm(), 1e-9);
}

TEST(MagnetometerAttitude, SimulatedCalibrationRecoversTheHandsHardIron) {
  // The simulator's `calibration` protocol (hand turning roll ±50°, pitch ±25°, yaw ±30°), the
  // hand and the index only: the hand's hard iron against truth.yaml.
  const auto [rec, cr] = simulated("calibration", 2, 0x2);
  const auto am = fit_magnetometer_attitude({cr}, kHandSensor, DataOptions{});
  ASSERT_TRUE(am.has_value());
  const ImuIntrinsics& t = rec.truth.intrinsics.at(kHandSensor);
  ASSERT_TRUE(t.mag_hard_iron_ut.has_value());
  EXPECT_LT((am->hard_iron_ut - *t.mag_hard_iron_ut).norm(), 1.0)
      << "found " << am->hard_iron_ut.transpose() << ", true " << t.mag_hard_iron_ut->transpose();
  EXPECT_NE(am->hard_iron_verdict, Verdict::kNotExcited) << am->hard_iron_reason;
  // Corrected field magnitude as the fingertips' ellipsoid fits give it (mean |m - h|), i.e.
  // within the soft iron's few per cent of the true correction's.
  ASSERT_TRUE(t.mag_soft_iron.has_value());
  EXPECT_NEAR(am->soft_iron.trace() / t.mag_soft_iron->trace(), 1.0, 0.05)
      << "fitted S " << am->soft_iron << "\ntrue S " << *t.mag_soft_iron;
}

/// White noise of density N plus a random-walk bias of density K, sampled every dt
/// (discrete: noise sd N/√dt, bias increments sd K√dt).
std::vector<double> noisy_series(double N, double K, double dt, std::size_t n,
                                 std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(n);
  double b = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    b += K * std::sqrt(dt) * g(rng);
    x[i] = b + N / std::sqrt(dt) * g(rng);
  }
  return x;
}

TEST(Allan, DeviationOfWhiteNoiseIsNOverRootTau) {
  std::mt19937_64 rng(11);
  const double N = 5.2e-4, dt = 0.005;
  const auto x = noisy_series(N, 0.0, dt, 200000, rng);
  const auto ad = allan_deviation(x, dt, {1, 10, 100, 1000});
  ASSERT_EQ(ad.size(), 4u);
  for (const auto& [tau, sigma] : ad) {
    // Overlapping estimator: relative sd of σ about 1/√(2 (n/m)) ≈ 5 % at m = 1000.
    EXPECT_NEAR(sigma / (N / std::sqrt(tau)), 1.0, 0.1) << "tau " << tau;
  }
}

TEST(Allan, RecoversGyroscopeNoiseDensityAndRandomWalk) {
  // The simulator's gyroscope (5.2e-4 rad/s/√Hz, 4e-5 rad/s²/√Hz) at 200 Hz for 1 h: the
  // random walk dominates beyond τ = √3 N/K ≈ 23 s, well inside the clusters fitted.
  const double N = 5.2e-4, K = 4e-5, dt = 0.005;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    std::mt19937_64 rng(seed);
    const auto x = noisy_series(N, K, dt, 720000, rng);
    const AllanFit f = fit_allan(x, dt);
    EXPECT_NEAR(f.noise_density / N, 1.0, 0.05) << "seed " << seed;
    EXPECT_NEAR(f.random_walk / K, 1.0, 0.5) << "seed " << seed;
  }
}

TEST(Allan, RecoversAccelerometerNoiseDensity) {
  // The simulator's accelerometer (2.2e-3 m/s²/√Hz, 4e-4 m/s³/√Hz) at 100 Hz for 10 min.
  const double N = 2.2e-3, K = 4e-4, dt = 0.01;
  std::mt19937_64 rng(5);
  const auto x = noisy_series(N, K, dt, 60000, rng);
  const AllanFit f = fit_allan(x, dt);
  EXPECT_NEAR(f.noise_density / N, 1.0, 0.05);
  EXPECT_GT(f.random_walk, 0.3 * K);
  EXPECT_LT(f.random_walk, 3.0 * K);
}

TEST(Intrinsics, StaticRecordingGivesTheSimulatorsGyroscopeNoise) {
  // 300 s flat on the table (SPEC §7 `static`), the hand and the thumb: the whole intrinsics step
  // (recording.yaml + samples → imu_noise) against the simulator's true densities.
  const auto [rec, cr] = simulated("static", 4, 0x1);
  HandModel m = intrinsics_of({cr}, false);
  ASSERT_TRUE(m.imu_noise.has_value());
  ASSERT_TRUE(rec.truth.imu_noise.has_value());
  const ImuNoise& t = *rec.truth.imu_noise;
  // The gyroscope's quantisation (70 m°/s) adds 3.5e-4 rad/s sd to 7.4e-3 rad/s of noise: < 0.3 %.
  EXPECT_NEAR(m.imu_noise->gyroscope_noise_density / t.gyroscope_noise_density, 1.0, 0.05);
  // Over 300 s the random walk shows only in the longest clusters: its order of magnitude.
  EXPECT_GT(m.imu_noise->gyroscope_random_walk, 0.2 * t.gyroscope_random_walk);
  EXPECT_LT(m.imu_noise->gyroscope_random_walk, 5.0 * t.gyroscope_random_walk);
  // Every IMU got its gyroscope bias (the mean at rest), within the noise of 300 s.
  for (SensorId s : {kHandSensor, SensorId(1), SensorId(2), SensorId(3)}) {
    ASSERT_TRUE(m.intrinsics[s].gyr_bias_rad_s.has_value()) << sensor_name(s);
    ASSERT_TRUE(rec.truth.intrinsics.count(s) == 1 &&
                rec.truth.intrinsics.at(s).gyr_bias_rad_s.has_value())
        << sensor_name(s);
    EXPECT_LT((*m.intrinsics[s].gyr_bias_rad_s - *rec.truth.intrinsics.at(s).gyr_bias_rad_s).norm(),
              2e-3)
        << sensor_name(s);
  }
}

// ---- Standard deviations of the intrinsics
// -------------------------------------------------------

/// A hand-IMU recording at the simulator's rates (gyroscope 200 Hz, accelerometer 100 Hz) whose
/// gyroscope reads b(t) + white noise (density N) at rest, b(t) = b0 + a random walk of density
/// K, plus a turn of ~1 rad/s outside the rests; `rests` are labelled `flat` in recording.yaml.
/// `true_bias` receives b(t) at every gyroscope sample; `jump` is added to the bias after `jump_at`
/// seconds (an error the model lacks).
CalibRecording bias_recording(double N, double K, const Vec3d& b0, double T,
                              const std::vector<std::pair<double, double>>& rests,
                              std::mt19937_64& rng, std::vector<Vec3d>* true_bias = nullptr,
                              const Vec3d& jump = Vec3d::Zero(), double jump_at = 1e300) {
  io::RecordingMeta meta;
  meta.protocol = "calibration";
  for (const auto& [a, b] : rests) meta.phases.push_back({"flat", a, b});
  std::normal_distribution<double> g(0.0, 1.0);
  const double dt = 0.005;
  const std::size_t n = static_cast<std::size_t>(T / dt) + 1;
  std::vector<ImuSample> samples;
  Vec3d b = b0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = i * dt;
    bool rest = false;
    for (const auto& [a, e] : rests) rest = rest || (t >= a && t < e);
    const Vec3d w = rest ? Vec3d::Zero() : Vec3d(1.0 + 0.5 * std::sin(t), 0.5 * std::cos(t), 0.2);
    const Vec3d bias = b + (t >= jump_at ? jump : Vec3d::Zero());
    if (true_bias) true_bias->push_back(bias);
    ImuSample smp;
    smp.t_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    smp.sensor = kHandSensor;
    smp.has_gyr = true;
    smp.gyr_rad_s = w + bias + N / std::sqrt(dt) * Vec3d(g(rng), g(rng), g(rng));
    if (i % 2 == 0) {
      smp.has_acc = true;
      smp.acc_m_s2 = Vec3d(0, 0, 9.81) + 0.02 * Vec3d(g(rng), g(rng), g(rng));
    }
    samples.push_back(smp);
    b += K * std::sqrt(dt) * Vec3d(g(rng), g(rng), g(rng));
  }
  return make_recording(meta, samples, "synthetic");
}

/// Monte Carlo: the RMS over trials, axes and the instants of the recording of (b̂ - b(t)),
/// against the mean reported sd, for rests [0, 6) and [54, 57) of a 57 s recording (the
/// simulator's `calibration` protocol).
void expect_gyr_bias_sd_matches_monte_carlo(double N, double K, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const std::vector<std::pair<double, double>> rests = {{0.0, 6.0}, {54.0, 57.0}};
  double ss = 0.0, sd2 = 0.0, white2 = 0.0, walk2 = 0.0;
  std::size_t count = 0;
  const int trials = 150;
  for (int k = 0; k < trials; ++k) {
    std::vector<Vec3d> truth;
    const CalibRecording rec =
        bias_recording(N, K, Vec3d(0.01, -0.02, 0.005), 57.0, rests, rng, &truth);
    const auto e = gyr_bias_estimate(rec, kHandSensor, K);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->rests, 2);
    // The estimate is the bias make_recording removed.
    ASSERT_TRUE(rec.gyr_bias_rad_s[kHandSensor].has_value());
    EXPECT_LT((e->bias_rad_s - *rec.gyr_bias_rad_s[kHandSensor]).norm(), 1e-12);
    for (const Vec3d& b : truth) {
      ss += (e->bias_rad_s - b).squaredNorm();
      count += 3;
    }
    sd2 += e->sd_rad_s.squaredNorm() / 3.0;
    white2 += e->white_sd_rad_s.squaredNorm() / 3.0;
    walk2 += e->walk_sd_rad_s.squaredNorm() / 3.0;
  }
  const double mc = std::sqrt(ss / count), reported = std::sqrt(sd2 / trials);
  // 150 trials x 3 axes: the RMS is known to ~5 %; the reported sd's inflation by the two rests'
  // spread (max(1, chi2_3/3)) adds ~10 % on average.
  EXPECT_NEAR(reported / mc, 1.05, 0.12)
      << "N " << N << " K " << K << ": Monte Carlo " << mc << ", reported " << reported
      << " (white " << std::sqrt(white2 / trials) << ", walk " << std::sqrt(walk2 / trials) << ")";
}

TEST(GyroscopeBiasSd, MatchesMonteCarloWhiteNoiseOnly) {
  // 9 s of rest at 100 Hz of 5.2e-4 rad/s/√Hz: analytic sd 5.2e-4 √(2/9) (the grid keeps every
  // other sample) = 2.45e-4 rad/s.
  expect_gyr_bias_sd_matches_monte_carlo(5.2e-4, 0.0, 21);
}

TEST(GyroscopeBiasSd, MatchesMonteCarloWithBiasRandomWalk) {
  // The simulator's random walk, and a 5x larger one where it dominates.
  expect_gyr_bias_sd_matches_monte_carlo(5.2e-4, 4e-5, 22);
  expect_gyr_bias_sd_matches_monte_carlo(5.2e-4, 2e-4, 23);
}

TEST(GyroscopeBiasSd, AnalyticValueForOneRest) {
  // One rest of L = 6 s at the start of T = 30 s, grid 100 Hz: white σ²/n with σ = N/√(0.005),
  // n = 600; random walk K² (T/2 - 2L/3 + L²/3T) (header).
  std::mt19937_64 rng(24);
  const double N = 5.2e-4, K = 1e-4, T = 30.0, L = 6.0;
  const CalibRecording rec = bias_recording(N, K, Vec3d::Zero(), T, {{0.0, L}}, rng);
  const auto e = gyr_bias_estimate(rec, kHandSensor, K);
  ASSERT_TRUE(e.has_value());
  const double white = N / std::sqrt(0.005) / std::sqrt(600.0);
  const double walk = K * std::sqrt(T / 2 - 2 * L / 3 + L * L / (3 * T));
  for (int a = 0; a < 3; ++a) {
    // The white part from the samples' spread (600 samples: ±3 % sd; τ ≥ 1 by batch means).
    EXPECT_NEAR(e->white_sd_rad_s[a] / white, 1.0, 0.15) << "axis " << a;
    EXPECT_NEAR(e->walk_sd_rad_s[a] / walk, 1.0, 0.01) << "axis " << a;
  }
  EXPECT_EQ(e->rests, 1);
  EXPECT_DOUBLE_EQ(e->inflation, 1.0);
}

TEST(GyroscopeBiasSd, SpreadBetweenRestsInflatesIt) {
  // A bias step of 2 mrad/s between the rests (seven times the model's sd): the rests disagree,
  // the spread ratio shows it (expected ~11) and the sd grows to cover the step.
  std::mt19937_64 rng(25);
  const Vec3d jump(2e-3, -2e-3, 2e-3);
  const CalibRecording rec = bias_recording(5.2e-4, 4e-5, Vec3d::Zero(), 57.0,
                                            {{0.0, 6.0}, {54.0, 57.0}}, rng, nullptr, jump, 30.0);
  const auto e = gyr_bias_estimate(rec, kHandSensor, 4e-5);
  ASSERT_TRUE(e.has_value());
  EXPECT_GT(e->spread_ratio, 5.0);
  EXPECT_GT(e->inflation, 5.0);
  // The estimate sits a third of the way up the step (weights 2/3, 1/3): its error is a third of
  // the step before it and two thirds after, both within 3 sd now.
  for (int a = 0; a < 3; ++a) EXPECT_GT(3.0 * e->sd_rad_s[a], 2.0 / 3.0 * std::abs(jump[a]));
  // Two recordings with different turn-on biases: their spread inflates the combined sd.
  std::mt19937_64 rng2(26);
  const CalibRecording a =
      bias_recording(5.2e-4, 4e-5, Vec3d(0.01, 0, 0), 30.0, {{0.0, 6.0}}, rng2);
  const CalibRecording b =
      bias_recording(5.2e-4, 4e-5, Vec3d(0.02, 0, 0), 30.0, {{0.0, 6.0}}, rng2);
  const auto both = gyr_bias_estimate({a, b}, kHandSensor, 4e-5);
  ASSERT_TRUE(both.has_value());
  EXPECT_EQ(both->recordings, 2);
  EXPECT_NEAR(both->bias_rad_s.x(), 0.015, 1e-3);
  EXPECT_GT(both->sd_rad_s.x(), 2e-3);
}

TEST(GyroscopeBiasSd, NoRestGivesNoBiasNoSdAndNotExcited) {
  // The hand turns all the time: no rest, no bias, no sd, the verdict says why.
  std::mt19937_64 rng(27);
  const CalibRecording rec = bias_recording(5.2e-4, 4e-5, Vec3d(0.01, 0, 0), 20.0, {}, rng);
  EXPECT_FALSE(rec.gyr_bias_rad_s[kHandSensor].has_value());
  EXPECT_FALSE(gyr_bias_estimate(rec, kHandSensor, 4e-5).has_value());
  HandModel m = intrinsics_of({rec});
  EXPECT_FALSE(m.intrinsics[kHandSensor].gyr_bias_rad_s.has_value());
  const auto u = m.uncertainty->intrinsics.find(kHandSensor);
  EXPECT_TRUE(u == m.uncertainty->intrinsics.end() || !u->second.gyr_bias_rad_s.has_value());
  expect_verdict(m, "intrinsics.hand.gyr_bias_rad_s", Verdict::kNotExcited);
}

TEST(EllipsoidSd, MatchesMonteCarloAndIsUnbiased) {
  // Full sphere and a cap (tilts up to 70°, any heading: coverage 0.26): over 40 fits of 1500
  // samples, the RMS error of h (pooled over the axes: 120 errors, the RMS known to ~7 %) against
  // the RMS reported sd, within 20 %; and the mean error per axis within 0.45 sd (the mean of 40
  // is known to 0.16 sd): without the bootstrap's bias correction the cap's was +1.9 sd along z.
  for (double max_tilt_deg : {180.0, 70.0}) {
    std::mt19937_64 rng(31);
    const Mat3d D = soft_iron_matrix(rng);
    const Vec3d h(4.0, -6.0, 2.5);
    Vec3d ss = Vec3d::Zero(), sd2 = Vec3d::Zero(), sum = Vec3d::Zero();
    const int trials = 40;
    for (int k = 0; k < trials; ++k) {
      std::vector<Quatd> q;
      while (q.size() < 1500) {
        const Quatd r = random_rotation(rng);
        const double tilt = std::acos(std::clamp((r * Vec3d::UnitZ()).z(), -1.0, 1.0));
        if (tilt <= max_tilt_deg * M_PI / 180.0) q.push_back(r);
      }
      const auto raw = mag_samples(q, D, h, 0.2, rng);
      const auto mc = fit_magnetometer(raw);
      ASSERT_TRUE(mc.has_value()) << "tilt " << max_tilt_deg;
      ss += (mc->hard_iron_ut - h).cwiseAbs2();
      sum += mc->hard_iron_ut - h;
      sd2 += mc->hard_iron_sd_ut.cwiseAbs2();
      EXPECT_LT(mc->soft_iron_sd.maxCoeff(), 0.01);
    }
    const double mcs = std::sqrt(ss.sum() / (3 * trials)),
                 rep = std::sqrt(sd2.sum() / (3 * trials));
    EXPECT_NEAR(rep / mcs, 1.0, 0.2)
        << "tilt " << max_tilt_deg << ": Monte Carlo " << mcs << ", reported " << rep;
    for (int a = 0; a < 3; ++a)
      EXPECT_LT(std::abs(sum[a] / trials), 0.45 * std::sqrt(sd2[a] / trials))
          << "tilt " << max_tilt_deg << " axis " << a << ": mean error " << sum[a] / trials;
  }
}

TEST(IntrinsicsSd, WrittenToTheUncertaintyBlockAndRoundTrip) {
  // A simulated `calibration` (hand + index): the gyroscope biases and the magnetometers' hard
  // irons carry an sd in the uncertainty block, within 3 sd of truth.yaml, and the model YAML
  // round trip keeps them.
  const auto [rec, cr] = simulated("calibration", 3, 0x2);
  HandModel m = intrinsics_of({cr});
  int hard_irons = 0;
  for (const auto& [s, in] : m.intrinsics) {
    const auto& u = m.uncertainty->intrinsics.at(s);
    const ImuIntrinsics& t = rec.truth.intrinsics.at(s);
    ASSERT_TRUE(in.gyr_bias_rad_s && u.gyr_bias_rad_s) << sensor_name(s);
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT((*u.gyr_bias_rad_s)[a], 1e-5) << sensor_name(s);
      EXPECT_LT(std::abs((*in.gyr_bias_rad_s)[a] - (*t.gyr_bias_rad_s)[a]),
                3.0 * (*u.gyr_bias_rad_s)[a])
          << sensor_name(s) << " axis " << a;
    }
    if (in.mag_hard_iron_ut) {
      ++hard_irons;
      ASSERT_TRUE(u.mag_hard_iron_ut.has_value()) << sensor_name(s);
      for (int a = 0; a < 3; ++a)
        EXPECT_LT(std::abs((*in.mag_hard_iron_ut)[a] - (*t.mag_hard_iron_ut)[a]),
                  3.0 * (*u.mag_hard_iron_ut)[a])
            << sensor_name(s) << " axis " << a;
    }
  }
  EXPECT_EQ(hard_irons, 2);  // the hand (attitude-aided) and the index tip (ellipsoid)
  const HandModel r = io::parse_model(io::model_to_yaml(m), "model.yaml");
  ASSERT_TRUE(r.uncertainty.has_value());
  for (const auto& [s, u] : m.uncertainty->intrinsics) {
    const auto& ru = r.uncertainty->intrinsics.at(s);
    ASSERT_TRUE(ru.gyr_bias_rad_s && u.gyr_bias_rad_s);
    EXPECT_LT((*ru.gyr_bias_rad_s - *u.gyr_bias_rad_s).norm(), 1e-6 * u.gyr_bias_rad_s->norm());
    EXPECT_EQ(ru.mag_hard_iron_ut.has_value(), u.mag_hard_iron_ut.has_value());
    if (u.mag_hard_iron_ut) {
      EXPECT_LT((*ru.mag_hard_iron_ut - *u.mag_hard_iron_ut).norm(),
                1e-6 * u.mag_hard_iron_ut->norm());
    }
  }
}

TEST(IntrinsicsSd, StillSensorGetsNoHardIronSd) {
  // A still hand: no hard iron and so no sd in the uncertainty block (not a made-up number),
  // the verdict not_excited.
  std::mt19937_64 rng(6);
  TurnSpec sp;
  sp.amp_x_deg = sp.amp_y_deg = 0.0;
  CalibRecording rec = turning_hand(sp, Mat3d::Identity(), Vec3d(5, -3, 8), rng);
  HandModel m = intrinsics_of({rec});
  EXPECT_FALSE(m.intrinsics[kHandSensor].mag_hard_iron_ut.has_value());
  const auto u = m.uncertainty->intrinsics.find(kHandSensor);
  EXPECT_TRUE(u == m.uncertainty->intrinsics.end() || !u->second.mag_hard_iron_ut.has_value());
  for (const ParameterVerdict& v : m.fit->verdicts) {
    if (v.parameter.rfind("intrinsics.hand.mag_", 0) == 0) {
      EXPECT_EQ(v.verdict, Verdict::kNotExcited) << v.parameter << ": " << v.reason;
    }
  }
  // The still magnetometer's noise ball is refused by the ellipsoid fit (no sd from it either).
  EXPECT_FALSE(fit_magnetometer(rec.raw[kHandSensor].mag.v).has_value());
}

TEST(AttitudeMagnetometer, AStaticRecordingOfAnotherGloveNeitherAbortsNorCounts) {
  // A calibration of one glove (seed 3, index only) with a short static recording of another
  // (seed 1, its hand magnetometer's hard iron elsewhere): every static sample is an outlier of
  // the hand's attitude-aided fit, so its piece has no residual left. The information was
  // evaluated over that piece's blocks too, which Ceres does not know: it aborted the program.
  Simulated cal = simulated("calibration", 3, 0b00010);
  sim::SimOptions so;
  so.protocol = "static";
  so.seed = 1;
  so.duration_s = 3.0;
  const sim::SimRecording st = sim::simulate(so);
  FitOptions fo;
  fo.uncertainty = false;
  const HandModel m = fit({cal.cr, make_recording(st.meta, st.samples, "static")}, fo);
  ASSERT_TRUE(m.intrinsics.count(kHandSensor));
  ASSERT_TRUE(m.intrinsics.at(kHandSensor).mag_hard_iron_ut.has_value());
  const Vec3d err = *m.intrinsics.at(kHandSensor).mag_hard_iron_ut -
                    *cal.rec.truth.intrinsics.at(kHandSensor).mag_hard_iron_ut;
  EXPECT_LT(err.norm(), 2.0) << err.transpose();  // the calibration's own glove, as alone
}

}  // namespace
}  // namespace handkin::calib
