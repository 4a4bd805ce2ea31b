// The estimator on the project's simulator: noise-free sensors and ideal joints with the true
// model are tracked almost exactly; `handkin run`'s batch path (files) equals the library API.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "handkin/estimator/hand_estimator.h"
#include "handkin/io/imu_csv.h"
#include "handkin/io/recording.h"
#include "handkin/io/table_csv.h"
#include "handkin/sim/simulator.h"

namespace handkin {
namespace {

std::vector<HandEstimate> run_all(HandEstimator& est, const std::vector<ImuSample>& samples) {
  std::vector<HandEstimate> rows;
  HandEstimate e;
  for (const auto& s : samples) {
    est.push(s);
    while (est.pop(&e)) rows.push_back(e);
  }
  est.finish();
  while (est.pop(&e)) rows.push_back(e);
  return rows;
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
  HandEstimator est(rec.truth, EstimatorParams{}, RecordingInfo{rec.meta.gyr_range_dps});
  const auto rows = run_all(est, rec.samples);
  ASSERT_EQ(rows.size(), rec.reference.t_ns.size());
  for (Finger f : kAllFingers) {
    const std::string fn(finger_name(f));
    const auto cx = rec.reference.column(fn + "_tip_x_mm");
    ASSERT_TRUE(cx.has_value());
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      ASSERT_EQ(rows[i].t_ns, rec.reference.t_ns[i]);
      const auto& fe = rows[i].fingers[static_cast<int>(f)];
      ASSERT_TRUE(fe.valid) << fn << " row " << i;
      const Vec3d ref(rec.reference.data[*cx][i], rec.reference.data[*cx + 1][i],
                      rec.reference.data[*cx + 2][i]);
      sum += (fe.tip_mm - ref).squaredNorm();
      ++n;
    }
    EXPECT_LT(std::sqrt(sum / n), 0.5) << fn;
  }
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
  const auto rows = run_all(est, rec.samples);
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

TEST(RunRecording, FileOutputEqualsTheLibraryApi) {
  sim::SimOptions o;
  o.protocol = "flexion";
  o.seed = 5;
  o.duration_s = 2.0;
  const sim::SimRecording rec = sim::simulate(o);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("handkin_test_estimator_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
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
  const auto rows = run_all(est, rec.samples);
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
