// The estimator on the project's simulator: noise-free sensors and ideal joints with the true
// model are tracked almost exactly; `handkin run`'s batch path (files) equals the library API.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "handkin/estimator/hand_estimator.h"
#include "handkin/io/imu_csv.h"
#include "handkin/io/recording.h"
#include "handkin/io/table_csv.h"
#include "handkin/sim/simulator.h"
#include "synthetic_motion.h"
#include "temp_dir.h"

namespace handkin {
namespace {

/// Fingertip RMS error (mm) per finger of the estimator run with `model` on `samples` against
/// the recording's reference; NaN for a finger whose estimate is ever invalid.
std::array<double, kNumFingers> tip_rms_mm(const sim::SimRecording& rec, const HandModel& model,
                                           const std::vector<ImuSample>& samples) {
  HandEstimator est(model, EstimatorParams{}, RecordingInfo{rec.meta.gyr_range_dps});
  const auto rows = test::run_all(est, samples);
  std::array<double, kNumFingers> rms{};
  rms.fill(std::numeric_limits<double>::quiet_NaN());
  if (rows.size() != rec.reference.t_ns.size()) {
    ADD_FAILURE() << rows.size() << " estimates for " << rec.reference.t_ns.size() << " rows";
    return rms;
  }
  for (Finger f : kAllFingers) {
    const std::string fn(finger_name(f));
    const auto cx = rec.reference.column(fn + "_tip_x_mm");
    if (!cx) continue;
    double sum = 0;
    bool valid = true;
    for (std::size_t i = 0; i < rows.size() && valid; ++i) {
      const auto& fe = rows[i].fingers[static_cast<int>(f)];
      valid = rows[i].t_ns == rec.reference.t_ns[i] && fe.valid;
      const Vec3d ref(rec.reference.data[*cx][i], rec.reference.data[*cx + 1][i],
                      rec.reference.data[*cx + 2][i]);
      sum += (fe.tip_mm - ref).squaredNorm();
    }
    if (valid) rms[static_cast<int>(f)] = std::sqrt(sum / static_cast<double>(rows.size()));
  }
  return rms;
}

class NoiseFreeSim : public ::testing::TestWithParam<const char*> {};

TEST_P(NoiseFreeSim, FingertipsTrackedBelowHalfAMillimetre) {
  sim::SimOptions o;
  o.protocol = GetParam();
  o.seed = 3;
  o.sensor_errors = false;
  o.ideal_joints = true;
  const sim::SimRecording rec = sim::simulate(o);
  // The defaults, abduction prior included (a deliberate pull toward the neutral; with its
  // Huber threshold the index's +-20 deg circles are 0.37 mm, 0.61 mm without the threshold).
  const auto rms = tip_rms_mm(rec, rec.truth, rec.samples);
  for (Finger f : kAllFingers) EXPECT_LT(rms[static_cast<int>(f)], 0.5) << finger_name(f);
}

INSTANTIATE_TEST_SUITE_P(Protocols, NoiseFreeSim, ::testing::Values("flexion", "circles", "pinch"));

// The hand IMU's magnetometer carries hard and soft iron (truth.yaml's intrinsics); the hand
// filter must get the corrected field, or the heading is off by tens of degrees.
TEST(HandOrientation, HeadingUsesTheModelsMagnetometerIntrinsics) {
  sim::SimOptions o;
  o.protocol = "static";
  o.seed = 2;
  o.duration_s = 20.0;
  o.fingers = 1u << static_cast<int>(Finger::kIndex);
  const sim::SimRecording rec = sim::simulate(o);
  ASSERT_TRUE(rec.truth.intrinsics.count(kHandSensor));
  ASSERT_TRUE(rec.truth.intrinsics.at(kHandSensor).mag_hard_iron_ut.has_value());
  HandEstimator est(rec.truth, EstimatorParams{}, RecordingInfo{rec.meta.gyr_range_dps});
  const auto rows = test::run_all(est, rec.samples);
  ASSERT_EQ(rows.size(), rec.reference.t_ns.size());
  const auto cw = rec.reference.column("hand_qw");
  ASSERT_TRUE(cw.has_value());
  double worst_deg = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!rows[i].hand_valid) continue;
    const Quatd ref(rec.reference.data[*cw][i], rec.reference.data[*cw + 1][i],
                    rec.reference.data[*cw + 2][i], rec.reference.data[*cw + 3][i]);
    worst_deg = std::max(worst_deg, angle_between(rows[i].q_G_H, ref) * kDegPerRad);
    ++n;
  }
  EXPECT_GT(n, static_cast<int>(rows.size()) / 2);
  EXPECT_LT(worst_deg, 3.0);
}

// The model's scale/misalignment matrices undo each chip's response matrix: ideal sensors
// distorted by raw = C * true (5 % scale, 2-3 deg misalignment, a different C per chip) are
// tracked as well as the ideal ones once the model carries T = C^-1, and clearly worse without.
TEST(Intrinsics, ScaleMisalignmentMatricesUndoTheChipsResponse) {
  sim::SimOptions o;
  o.protocol = "flexion";
  o.seed = 3;
  o.duration_s = 12.0;
  o.sensor_errors = false;
  o.ideal_joints = true;
  const sim::SimRecording rec = sim::simulate(o);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto response = [&] {
    Mat3d C;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) C(i, j) = (i == j ? 1.0 + 0.05 * u(rng) : 0.05 * u(rng));
    return C;
  };
  std::array<Mat3d, kNumSensors> C_gyr, C_acc;
  for (SensorId s = 0; s < kNumSensors; ++s) {
    C_gyr[s] = response();
    C_acc[s] = response();
  }
  std::vector<ImuSample> raw = rec.samples;
  for (ImuSample& s : raw) {
    if (s.has_gyr) s.gyr_rad_s = C_gyr[s.sensor] * s.gyr_rad_s;
    if (s.has_acc) s.acc_m_s2 = C_acc[s.sensor] * s.acc_m_s2;
  }
  HandModel corrected = rec.truth;
  HandModel uncorrected = rec.truth;
  for (auto& [s, in] : corrected.intrinsics) {
    in.gyr_scale_misalignment = C_gyr[s].inverse();
    in.acc_scale_misalignment = C_acc[s].inverse();
  }
  for (auto& [s, in] : uncorrected.intrinsics) {
    in.gyr_scale_misalignment.reset();
    in.acc_scale_misalignment.reset();
  }
  const auto ideal = tip_rms_mm(rec, rec.truth, rec.samples);
  const auto with = tip_rms_mm(rec, corrected, raw);
  const auto without = tip_rms_mm(rec, uncorrected, raw);
  const int index = static_cast<int>(Finger::kIndex);
  EXPECT_LT(with[index], 0.5);
  EXPECT_NEAR(with[index], ideal[index], 0.02);
  EXPECT_GT(without[index], 2.0 * with[index] + 0.5)
      << "the distortion is too small for the test to tell";
}

TEST(RunRecording, FileOutputEqualsTheLibraryApi) {
  sim::SimOptions o;
  o.protocol = "flexion";
  o.seed = 5;
  o.duration_s = 2.0;
  const sim::SimRecording rec = sim::simulate(o);
  const test::ScopedTempDir dir("handkin_test_estimator");
  std::filesystem::create_directories(dir / "rec");
  io::write_recording_meta(rec.meta, dir / "rec" / "recording.yaml");
  {
    io::ImuCsvWriter w(dir / "rec" / "imu.csv.gz");
    for (const auto& s : rec.samples) w.write(s);
    w.commit();
  }
  const auto out = dir / "est.csv";
  run_recording(rec.truth, EstimatorParams{}, dir / "rec", out);
  const io::Table t = io::read_table(out);

  HandEstimator est(rec.truth, EstimatorParams{}, RecordingInfo{rec.meta.gyr_range_dps});
  const auto rows = test::run_all(est, rec.samples);
  ASSERT_EQ(t.columns, est.columns());
  ASSERT_EQ(t.t_ns.size(), rows.size());
  std::vector<double> v(est.columns().size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    est.values(rows[i], v.data());
    ASSERT_EQ(t.t_ns[i], rows[i].t_ns);
    for (std::size_t c = 0; c < v.size(); ++c) {
      ASSERT_EQ(std::isnan(v[c]), std::isnan(t.data[c][i])) << t.columns[c] << " row " << i;
      // Written with round-trip precision: the same doubles after reading (the simulated
      // samples went through imu.csv.gz too, also round-trip).
      if (!std::isnan(v[c])) {
        ASSERT_EQ(v[c], t.data[c][i]) << t.columns[c] << " row " << i;
      }
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace handkin
