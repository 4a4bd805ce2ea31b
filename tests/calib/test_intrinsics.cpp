// Sensor intrinsics (calib/intrinsics.h): the magnetometer ellipsoid fit recovers a known hard
// and soft iron, the Allan-variance fit recovers known noise densities and random walks, both on
// series drawn with the simulator's sensor model (SPEC §9 values of docs/simulator.md), and the
// whole intrinsics step recovers the simulator's true gyroscope noise from a `static` recording.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "handkin/calib/calibration.h"
#include "handkin/calib/data.h"
#include "handkin/calib/intrinsics.h"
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
  sim::SimOptions so;
  so.protocol = "static";
  so.seed = 4;
  so.fingers = 0x1;
  const sim::SimRecording rec = sim::simulate(so);
  const CalibRecording cr = make_recording(rec.meta, rec.samples, "static");
  HandModel m;
  m.fit = FitReport{};
  add_intrinsics({cr}, FitOptions{}, m);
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

}  // namespace
}  // namespace handkin::calib
