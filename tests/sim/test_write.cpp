// write_recording(): the folder reads back through io's strict readers, unchanged;
// simulate_to_folder() writes the same bytes without holding the recording in memory.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "handkin/io/errors.h"
#include "handkin/io/imu_csv.h"
#include "handkin/io/model_yaml.h"
#include "handkin/io/recording.h"
#include "handkin/io/table_csv.h"
#include "handkin/sim/simulator.h"

namespace handkin::sim {
namespace {

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::path(HANDKIN_BINARY_DIR) / "test_sim_tmp" / name;
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(SimWrite, FolderReadsBackThroughIo) {
  SimOptions o;
  o.protocol = "pinch";
  o.duration_s = 4.0;
  o.fingers = 0x3;
  o.side = Side::kRight;
  o.magnetic_disturbance = true;
  const SimRecording rec = simulate(o);
  const auto dir = temp_dir("pinch");
  write_recording(rec, dir);

  const io::RecordingFiles files = io::find_recording(dir);
  ASSERT_TRUE(files.reference.has_value());
  ASSERT_TRUE(files.truth.has_value());
  EXPECT_EQ(files.imu.filename(), "imu.csv.gz");

  const io::RecordingMeta meta = io::read_recording_meta(files.recording_yaml);
  EXPECT_EQ(meta.protocol, "pinch");
  EXPECT_EQ(meta.side, Side::kRight);
  EXPECT_EQ(meta.gyr_range_dps, 2000.0);
  EXPECT_EQ(meta.acc_range_g, 16.0);
  ASSERT_EQ(meta.phases.size(), rec.meta.phases.size());
  for (std::size_t i = 0; i < meta.phases.size(); ++i) {
    EXPECT_EQ(meta.phases[i].label, rec.meta.phases[i].label);
    EXPECT_NEAR(meta.phases[i].start_s, rec.meta.phases[i].start_s, 1e-9);
  }

  io::ImuCsvReader reader(files.imu);
  ImuSample s;
  std::size_t n = 0;
  while (reader.next(s)) {
    ASSERT_LT(n, rec.samples.size());
    const ImuSample& e = rec.samples[n++];
    ASSERT_EQ(s.t_ns, e.t_ns);
    ASSERT_EQ(s.sensor, e.sensor);
    ASSERT_EQ(s.has_acc, e.has_acc);
    ASSERT_EQ(s.has_mag, e.has_mag);
    ASSERT_EQ(s.gyr_rad_s, e.gyr_rad_s);  // round-trip digits
    if (e.has_acc) {
      ASSERT_EQ(s.acc_m_s2, e.acc_m_s2);
    }
    if (e.has_mag) {
      ASSERT_EQ(s.mag_ut, e.mag_ut);
    }
  }
  EXPECT_EQ(n, rec.samples.size());

  const io::Table ref = io::read_table(*files.reference);
  EXPECT_EQ(ref.columns, rec.reference.columns);
  for (const std::string& c : ref.columns) EXPECT_TRUE(io::is_reference_column(c)) << c;
  EXPECT_EQ(ref.t_ns, rec.reference.t_ns);
  ASSERT_EQ(ref.data.size(), rec.reference.data.size());
  for (std::size_t c = 0; c < ref.data.size(); ++c) EXPECT_EQ(ref.data[c], rec.reference.data[c]);

  const HandModel truth = io::read_model(*files.truth);
  EXPECT_TRUE(truth.has_finger(Finger::kThumb));
  EXPECT_FALSE(truth.has_finger(Finger::kMiddle));
  EXPECT_LT((truth.finger(Finger::kIndex).root_centre_mm -
             rec.truth.finger(Finger::kIndex).root_centre_mm)
                .norm(),
            1e-9);
  EXPECT_LT(angle_between(truth.hand_q_seg_imu, rec.truth.hand_q_seg_imu), 1e-9);
  ASSERT_TRUE(truth.imu_noise.has_value());
  ASSERT_TRUE(truth.intrinsics.count(sensor_id(Finger::kIndex, 2)));
  EXPECT_TRUE(truth.intrinsics.at(sensor_id(Finger::kIndex, 2)).mag_soft_iron.has_value());
}

TEST(SimWrite, RefusesAFolderWithAnUncompressedRecording) {
  const auto dir = temp_dir("stale");
  std::filesystem::create_directories(dir);
  { std::ofstream(dir / "imu.csv") << "timestamp_ns\n"; }
  SimOptions o;
  o.protocol = "static";
  o.duration_s = 0.5;
  o.fingers = 0x2;
  EXPECT_THROW(write_recording(simulate(o), dir), io::InputError);
}

std::string file_bytes(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(SimWrite, StreamingWritesTheSameBytesAsInMemory) {
  SimOptions o;
  o.protocol = "calibration";
  o.duration_s = 3.0;
  o.seed = 7;
  const SimRecording rec = simulate(o);
  const auto a = temp_dir("memory"), b = temp_dir("streamed");
  write_recording(rec, a);
  const SimSummary sum = simulate_to_folder(o, b);
  EXPECT_EQ(sum.instants, static_cast<std::int64_t>(rec.reference.t_ns.size()));
  EXPECT_EQ(sum.sensor_rows, static_cast<std::int64_t>(rec.samples.size()));
  EXPECT_EQ(sum.phases, rec.meta.phases.size());
  EXPECT_EQ(sum.instants, 601);
  EXPECT_EQ(sum.sensor_rows, 601 * 16);
  for (const char* f : {"imu.csv.gz", "reference.csv.gz", "truth.yaml", "recording.yaml"}) {
    const std::string x = file_bytes(a / f), y = file_bytes(b / f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_TRUE(x == y) << f << " differs: " << x.size() << " against " << y.size() << " bytes";
  }
}

TEST(SimWrite, StreamingRefusesBadOptionsBeforeMakingTheFolder) {
  const auto dir = temp_dir("bad_duration");
  SimOptions o;
  o.protocol = "free";
  for (double d : {kMaxDurationS * 1.01, 1e300, -1.0}) {
    o.duration_s = d;
    EXPECT_THROW(simulate_to_folder(o, dir), io::InputError) << d;
    EXPECT_FALSE(std::filesystem::exists(dir)) << d;
  }
  const auto stale = temp_dir("stale_streamed");
  std::filesystem::create_directories(stale);
  { std::ofstream(stale / "reference.csv") << "timestamp_ns\n"; }
  o.protocol = "static";
  o.duration_s = 0.5;
  EXPECT_THROW(simulate_to_folder(o, stale), io::InputError);
  EXPECT_FALSE(std::filesystem::exists(stale / "imu.csv.gz"));
}

}  // namespace
}  // namespace handkin::sim
