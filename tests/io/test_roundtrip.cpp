// Round trips of every writer through its reader: bit-exact numbers, plain and gzip, files and
// streams, atomic writes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "handkin/io/atomic_file.h"
#include "handkin/io/imu_csv.h"
#include "handkin/io/model_yaml.h"
#include "handkin/io/recording.h"
#include "handkin/io/table_csv.h"
#include "io_test_util.h"

namespace handkin::io {
namespace {

using test::TempDir;

std::vector<ImuSample> random_samples(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 3.0);
  std::uniform_int_distribution<int> sensor(0, kNumSensors - 1);
  std::vector<ImuSample> out;
  std::int64_t t = 1'000'000'000;
  for (int i = 0; i < n; ++i) {
    ImuSample s;
    t += (i % 3 == 0) ? 5'000'000 : 0;  // several sensors share an instant
    s.t_ns = t;
    s.sensor = sensor(rng);
    s.has_gyr = (i % 4) != 1;
    s.has_acc = (i % 2) == 0 || !s.has_gyr;
    s.has_mag = sensor_may_have_magnetometer(s.sensor) && (i % 5) == 0;
    if (s.has_gyr) s.gyr_rad_s = Vec3d(g(rng), g(rng), 1e-7 * g(rng));
    if (s.has_acc) s.acc_m_s2 = Vec3d(g(rng), g(rng), 9.81 + g(rng));
    if (s.has_mag) s.mag_ut = Vec3d(10 * g(rng), 10 * g(rng), -40.0 / 3.0);
    out.push_back(s);
  }
  // Make (t, sensor) unique as the format requires.
  for (std::size_t i = 0; i < out.size(); ++i) out[i].t_ns += static_cast<std::int64_t>(i);
  return out;
}

void expect_same(const ImuSample& a, const ImuSample& b) {
  EXPECT_EQ(a.t_ns, b.t_ns);
  EXPECT_EQ(a.sensor, b.sensor);
  EXPECT_EQ(a.has_gyr, b.has_gyr);
  EXPECT_EQ(a.has_acc, b.has_acc);
  EXPECT_EQ(a.has_mag, b.has_mag);
  if (a.has_gyr) {
    EXPECT_EQ(a.gyr_rad_s, b.gyr_rad_s);  // bit-exact
  }
  if (a.has_acc) {
    EXPECT_EQ(a.acc_m_s2, b.acc_m_s2);
  }
  if (a.has_mag) {
    EXPECT_EQ(a.mag_ut, b.mag_ut);
  }
}

class ImuRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(ImuRoundTrip, FileIsBitExact) {
  TempDir dir;
  const auto path = dir / GetParam();
  const auto samples = random_samples(5000, 42);
  {
    ImuCsvWriter w(path);
    for (const auto& s : samples) w.write(s);
    w.commit();
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  // Only the target is left in the folder (the temporary was renamed).
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                          std::filesystem::directory_iterator()),
            1);
  ImuCsvReader r(path);
  ImuSample s;
  std::size_t i = 0;
  while (r.next(s)) {
    ASSERT_LT(i, samples.size());
    expect_same(samples[i], s);
    EXPECT_EQ(r.line(), static_cast<std::int64_t>(i) + 2);
    ++i;
  }
  EXPECT_EQ(i, samples.size());
}

INSTANTIATE_TEST_SUITE_P(PlainAndGzip, ImuRoundTrip, ::testing::Values("imu.csv", "imu.csv.gz"));

TEST(ImuCsv, GzipFileIsCompressed) {
  TempDir dir;
  const auto samples = random_samples(2000, 7);
  for (const char* name : {"imu.csv", "imu.csv.gz"}) {
    ImuCsvWriter w(dir / name);
    for (const auto& s : samples) w.write(s);
    w.commit();
  }
  const std::string gz = test::read_text(dir / "imu.csv.gz");
  ASSERT_GE(gz.size(), 2u);
  EXPECT_EQ(static_cast<unsigned char>(gz[0]), 0x1f);
  EXPECT_EQ(static_cast<unsigned char>(gz[1]), 0x8b);
  EXPECT_LT(gz.size(), std::filesystem::file_size(dir / "imu.csv"));
}

TEST(ImuCsv, StreamRoundTripAndFormat) {
  std::ostringstream os;
  {
    ImuCsvWriter w(os);
    ImuSample s;
    s.t_ns = 1000000000;
    s.sensor = sensor_id(Finger::kIndex, 0);
    s.has_gyr = s.has_acc = true;
    s.gyr_rad_s = Vec3d(0.0123, -0.0041, 0.2210);
    s.acc_m_s2 = Vec3d(0.113, 0.021, 9.794);
    w.write(s);
    w.commit();
  }
  EXPECT_EQ(os.str(),
            "timestamp_ns,sensor,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z\n"
            "1000000000,index_proximal,0.0123,-0.0041,0.221,0.113,0.021,9.794,,,\n");
  std::istringstream is(os.str());
  ImuCsvReader r(is, "<stdin>");
  ImuSample s;
  ASSERT_TRUE(r.next(s));
  EXPECT_EQ(s.sensor, sensor_id(Finger::kIndex, 0));
  EXPECT_TRUE(s.has_gyr && s.has_acc && !s.has_mag);
  EXPECT_EQ(s.gyr_rad_s.x(), 0.0123);
  EXPECT_FALSE(r.next(s));
  EXPECT_EQ(r.name(), "<stdin>");
}

TEST(AtomicFile, UncommittedLeavesNothing) {
  TempDir dir;
  for (bool gz : {false, true}) {
    const auto path = dir / (gz ? "a.csv.gz" : "a.csv");
    {
      AtomicOutputFile f(path, gz);
      f.stream() << "partial";
    }
    EXPECT_FALSE(std::filesystem::exists(path));
  }
  {
    ImuCsvWriter w(dir / "imu.csv");
    w.write(random_samples(1, 1)[0]);
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(AtomicFile, CommitReplacesExistingFile) {
  TempDir dir;
  const auto path = dir / "x.txt";
  test::write_text(path, "old content");
  write_file_atomic(path, "new");
  EXPECT_EQ(test::read_text(path), "new");
  {
    AtomicOutputFile f(path);
    f.stream() << "interrupted";
  }
  EXPECT_EQ(test::read_text(path), "new");  // an interrupted write keeps the old file
}

TEST(AtomicFile, MissingFolderIsInputError) {
  TempDir dir;
  const std::string msg =
      test::input_error_of([&] { AtomicOutputFile f(dir / "no_such_dir" / "x.csv"); });
  EXPECT_NE(msg.find("no_such_dir"), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
}

class TableRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(TableRoundTrip, NaNIsEmptyCellAndNumbersAreExact) {
  TempDir dir;
  const auto path = dir / GetParam();
  const std::vector<std::string> cols = {"index_tip_x_mm", "index_mcp_flex_deg", "hand_qw",
                                         "index_mag_rejected"};
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 50);
  std::vector<std::vector<double>> rows;
  {
    TableCsvWriter w(path, cols);
    EXPECT_EQ(w.columns(), cols);
    for (int i = 0; i < 1000; ++i) {
      std::vector<double> v = {g(rng), g(rng), 1.0 / (i + 3), static_cast<double>(i % 2)};
      if (i % 7 == 0) v[1] = std::numeric_limits<double>::quiet_NaN();
      w.write(1000 * i, v.data());
      rows.push_back(v);
    }
    w.commit();
  }
  const Table t = read_table(path);
  EXPECT_EQ(t.columns, cols);
  ASSERT_EQ(t.t_ns.size(), rows.size());
  ASSERT_EQ(t.column("hand_qw"), std::optional<std::size_t>(2));
  EXPECT_FALSE(t.column("nope").has_value());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(t.t_ns[i], static_cast<std::int64_t>(1000 * i));
    for (std::size_t c = 0; c < cols.size(); ++c) {
      if (std::isnan(rows[i][c])) {
        EXPECT_TRUE(std::isnan(t.data[c][i]));
      } else {
        EXPECT_EQ(t.data[c][i], rows[i][c]);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(PlainAndGzip, TableRoundTrip,
                         ::testing::Values("reference.csv", "reference.csv.gz"));

TEST(TableCsv, WriteWholeTable) {
  TempDir dir;
  Table t;
  t.columns = {"hand_qw", "hand_px_m"};
  t.t_ns = {0, 5, 10};
  t.data = {{1.0, 0.5, std::numeric_limits<double>::quiet_NaN()}, {0.25, -1e-9, 3.0}};
  write_table(t, dir / "reference.csv.gz");
  const Table r = read_table(dir / "reference.csv.gz");
  EXPECT_EQ(r.columns, t.columns);
  EXPECT_EQ(r.t_ns, t.t_ns);
  EXPECT_EQ(r.data[1], t.data[1]);
  EXPECT_EQ(r.data[0][1], 0.5);
  EXPECT_TRUE(std::isnan(r.data[0][2]));
  t.data[1].pop_back();
  EXPECT_THROW(write_table(t, dir / "bad.csv"), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.csv"));
}

TEST(TableCsv, StreamFormatAndColumns) {
  std::ostringstream os;
  TableCsvWriter w(os, {"a_deg", "b_mm"});
  const double v[2] = {0.5, std::numeric_limits<double>::quiet_NaN()};
  w.write(7, v);
  w.flush();
  EXPECT_EQ(os.str(), "timestamp_ns,a_deg,b_mm\n7,0.5,\n");
  std::istringstream is(os.str());
  TableCsvReader r(is, "est");
  EXPECT_EQ(r.columns(), (std::vector<std::string>{"a_deg", "b_mm"}));
  EXPECT_EQ(r.column("b_mm"), std::optional<std::size_t>(1));
  std::int64_t t;
  std::vector<double> row;
  ASSERT_TRUE(r.next(t, row));
  EXPECT_EQ(t, 7);
  EXPECT_EQ(row[0], 0.5);
  EXPECT_TRUE(std::isnan(row[1]));
  EXPECT_FALSE(r.next(t, row));
}

TEST(TableCsv, ReferenceColumnNames) {
  for (const char* c :
       {"index_tip_x_mm", "thumb_tip_z_mm", "thumb_cmc_flex_deg", "little_dip_pro_deg", "hand_qw",
        "thumb_metacarpal_qz", "middle_medial_qx", "hand_px_m", "hand_pz_m"})
    EXPECT_TRUE(is_reference_column(c)) << c;
  for (const char* c : {"timestamp_ns", "index_tip_x", "thumb_pip_flex_deg", "index_cmc_flex_deg",
                        "hand_px_mm", "thumb_medial_qw", "pinky_tip_x_mm", ""})
    EXPECT_FALSE(is_reference_column(c)) << c;
}

TEST(RecordingMeta, RoundTrip) {
  TempDir dir;
  RecordingMeta m;
  m.side = Side::kRight;
  m.protocol = "calibration";
  m.subject = "s01";
  m.description = "free text: with \"quotes\", a colon, # hash\nand a new line";
  m.gyr_range_dps = 2000;
  m.acc_range_g = 16;
  m.phases = {{"flat", 0.0, 5.0}, {"flex", 5.0, 20.125}, {"free", 20.125, 1.0 / 3.0 + 30}};
  write_recording_meta(m, dir / "recording.yaml");
  const RecordingMeta r = read_recording_meta(dir / "recording.yaml");
  EXPECT_EQ(r.format, "handkin-recording/1");
  EXPECT_EQ(r.side, Side::kRight);
  EXPECT_EQ(r.protocol, m.protocol);
  EXPECT_EQ(r.subject, m.subject);
  EXPECT_EQ(r.description, m.description);
  EXPECT_EQ(r.gyr_range_dps, m.gyr_range_dps);
  EXPECT_EQ(r.acc_range_g, m.acc_range_g);
  ASSERT_EQ(r.phases.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(r.phases[i].label, m.phases[i].label);
    EXPECT_EQ(r.phases[i].start_s, m.phases[i].start_s);
    EXPECT_EQ(r.phases[i].end_s, m.phases[i].end_s);
  }
}

TEST(RecordingMeta, MinimalOmitsOptionalKeys) {
  RecordingMeta m;
  m.protocol = "static";
  const std::string y = recording_meta_to_yaml(m);
  EXPECT_EQ(y, "format: handkin-recording/1\nside: left\nprotocol: static\n");
  const RecordingMeta r = parse_recording_meta(y, "mem");
  EXPECT_TRUE(r.subject.empty());
  EXPECT_FALSE(r.gyr_range_dps.has_value());
  EXPECT_TRUE(r.phases.empty());
}

TEST(FindRecording, LocatesFiles) {
  TempDir dir;
  test::write_text(dir / "recording.yaml", "format: handkin-recording/1\n");
  test::write_text(dir / "imu.csv.gz", "");
  test::write_text(dir / "reference.csv", "");
  RecordingFiles f = find_recording(dir.path());
  EXPECT_EQ(f.imu, dir / "imu.csv.gz");
  ASSERT_TRUE(f.reference.has_value());
  EXPECT_EQ(*f.reference, dir / "reference.csv");
  EXPECT_FALSE(f.truth.has_value());
  test::write_text(dir / "truth.yaml", "");
  f = find_recording(dir.path());
  ASSERT_TRUE(f.truth.has_value());
}

HandModel full_model() {
  HandModel m;
  m.side = Side::kRight;
  m.subject = "s02";
  m.hand_q_seg_imu = Quatd(Eigen::AngleAxisd(0.3, Vec3d(1, 2, 3).normalized()));
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 1);
  for (Finger f : {Finger::kThumb, Finger::kIndex, Finger::kLittle}) {
    FingerModel fm;
    fm.root_centre_mm = Vec3d(-8.0 + g(rng), 62.0 + g(rng), -12.0);
    for (int k = 0; k < 3; ++k) {
      fm.segments[k].next_centre_mm = Vec3d(g(rng), 30 + 5 * g(rng), g(rng));
      fm.segments[k].q_seg_imu =
          Quatd(Eigen::AngleAxisd(g(rng), Vec3d(g(rng), g(rng), g(rng)).normalized()));
      fm.segments[k].p_seg_imu_mm = Vec3d(6.5, 22.0 + g(rng), 0.0);
      fm.joints[k].q_neutral = Quatd(Eigen::AngleAxisd(0.1 * g(rng), Vec3d::UnitZ()));
    }
    // A quaternion stored with w < 0 must come back with w >= 0 (the same rotation).
    fm.joints[2].q_neutral = Quatd(-0.5, 0.5, 0.5, 0.5);
    m.fingers[static_cast<int>(f)] = fm;
  }
  ImuIntrinsics hand;
  hand.gyr_bias_rad_s = Vec3d(0.01, -0.002, 0.003);
  hand.mag_hard_iron_ut = Vec3d(3, -4, 5.5);
  Mat3d soft;
  soft << 1.01, 0.02, 0, 0.02, 0.99, 0.001, 0, 0.001, 1.0;
  hand.mag_soft_iron = soft;
  m.intrinsics[kHandSensor] = hand;
  ImuIntrinsics prox;
  prox.gyr_bias_rad_s = Vec3d(1e-4, 2e-4, -3e-4);
  prox.acc_bias_m_s2 = Vec3d(0.05, 0, -0.1);
  Mat3d gyr_t, acc_t;
  gyr_t << 0.99, 0.004, -0.007, 0.001, 1.012, 0.0031, -0.0052, 0.006, 1.003;
  acc_t << 1.004, -0.003, 0.002, 0.0001, 0.998, -0.0045, 0.007, 0.0012, 1.0061;
  prox.gyr_scale_misalignment = gyr_t;
  prox.acc_scale_misalignment = acc_t;
  m.intrinsics[sensor_id(Finger::kIndex, 0)] = prox;
  m.imu_noise = ImuNoise{1.7e-4, 1.9e-5, 2.0e-3, 3.0e-3};
  ModelUncertainty u;
  u.hand_q_seg_imu_deg = Vec3d(0.5, 0.6, 0.7);
  FingerUncertainty fu;
  fu.root_centre_mm = Vec3d(1, 2, 3);
  fu.segments[0].next_centre_mm = Vec3d(0.1, 0.2, 0.3);
  fu.segments[1].q_seg_imu_deg = Vec3d(1, 1, 1);
  fu.segments[2].p_seg_imu_mm = Vec3d(0.4, 0.4, 0.4);
  fu.joints_q_neutral_deg[1] = Vec3d(2, 2, 2);
  u.fingers[static_cast<int>(Finger::kIndex)] = fu;
  u.fingers[static_cast<int>(Finger::kThumb)] = FingerUncertainty{};
  u.intrinsics[kHandSensor].mag_hard_iron_ut = Vec3d(0.3, 0.25, 0.4);
  u.intrinsics[kHandSensor].gyr_bias_rad_s = Vec3d(1e-4, 2e-4, 3e-4);
  u.intrinsics[sensor_id(Finger::kIndex, 0)].acc_bias_m_s2 = Vec3d(0.02, 0.03, 0.04);
  m.uncertainty = u;
  FitReport fit;
  fit.method = "functional";
  fit.inputs = {"runs/calib 1", "runs/calib2"};
  fit.residual_rms = 1.0234;
  fit.solver_summary = "Ceres Solver Report: Iterations: 12, Initial cost: 1.2e+03";
  fit.verdicts = {{"fingers.index.joints.mcp.abduction_axis", Verdict::kWeak,
                   "little abduction in the recording"},
                  {"fingers.thumb.root_centre_mm", Verdict::kNotExcited, ""},
                  {"hand.q_seg_imu", Verdict::kIdentified, "ok"}};
  m.fit = fit;
  return m;
}

void expect_quat_near(const Quatd& a, const Quatd& b) {
  // Same rotation, stored with w >= 0.
  EXPECT_GE(b.w(), 0.0);
  EXPECT_NEAR(std::abs(a.dot(b)), 1.0, 1e-15);
}

TEST(ModelYaml, RoundTripWithAllOptionalBlocks) {
  TempDir dir;
  const HandModel m = full_model();
  write_model(m, dir / "model.yaml");
  const HandModel r = read_model(dir / "model.yaml");
  EXPECT_EQ(r.side, m.side);
  EXPECT_EQ(r.subject, m.subject);
  expect_quat_near(m.hand_q_seg_imu, r.hand_q_seg_imu);
  for (Finger f : kAllFingers) {
    ASSERT_EQ(r.has_finger(f), m.has_finger(f));
    if (!m.has_finger(f)) continue;
    const FingerModel &a = m.finger(f), &b = r.finger(f);
    EXPECT_EQ(a.root_centre_mm, b.root_centre_mm);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(a.segments[k].next_centre_mm, b.segments[k].next_centre_mm);
      EXPECT_EQ(a.segments[k].p_seg_imu_mm, b.segments[k].p_seg_imu_mm);
      expect_quat_near(a.segments[k].q_seg_imu, b.segments[k].q_seg_imu);
      expect_quat_near(a.joints[k].q_neutral, b.joints[k].q_neutral);
    }
  }
  ASSERT_EQ(r.intrinsics.size(), 2u);
  const ImuIntrinsics& h = r.intrinsics.at(kHandSensor);
  EXPECT_EQ(h.gyr_bias_rad_s, m.intrinsics.at(kHandSensor).gyr_bias_rad_s);
  EXPECT_FALSE(h.acc_bias_m_s2.has_value());
  EXPECT_EQ(h.mag_hard_iron_ut, m.intrinsics.at(kHandSensor).mag_hard_iron_ut);
  ASSERT_TRUE(h.mag_soft_iron.has_value());
  EXPECT_EQ(*h.mag_soft_iron, *m.intrinsics.at(kHandSensor).mag_soft_iron);
  const ImuIntrinsics& p = r.intrinsics.at(sensor_id(Finger::kIndex, 0));
  EXPECT_EQ(p.acc_bias_m_s2, m.intrinsics.at(sensor_id(Finger::kIndex, 0)).acc_bias_m_s2);
  EXPECT_FALSE(h.gyr_scale_misalignment.has_value());
  ASSERT_TRUE(p.gyr_scale_misalignment.has_value());
  ASSERT_TRUE(p.acc_scale_misalignment.has_value());
  EXPECT_EQ(*p.gyr_scale_misalignment,
            *m.intrinsics.at(sensor_id(Finger::kIndex, 0)).gyr_scale_misalignment);
  EXPECT_EQ(*p.acc_scale_misalignment,
            *m.intrinsics.at(sensor_id(Finger::kIndex, 0)).acc_scale_misalignment);
  ASSERT_TRUE(r.imu_noise.has_value());
  EXPECT_EQ(r.imu_noise->gyroscope_noise_density, 1.7e-4);
  EXPECT_EQ(r.imu_noise->gyroscope_random_walk, 1.9e-5);
  EXPECT_EQ(r.imu_noise->accelerometer_noise_density, 2.0e-3);
  EXPECT_EQ(r.imu_noise->accelerometer_random_walk, 3.0e-3);
  ASSERT_TRUE(r.uncertainty.has_value());
  EXPECT_EQ(r.uncertainty->hand_q_seg_imu_deg, m.uncertainty->hand_q_seg_imu_deg);
  const auto& fu = r.uncertainty->fingers[static_cast<int>(Finger::kIndex)];
  ASSERT_TRUE(fu.has_value());
  EXPECT_EQ(fu->root_centre_mm, Vec3d(1, 2, 3));
  EXPECT_EQ(fu->segments[0].next_centre_mm, Vec3d(0.1, 0.2, 0.3));
  EXPECT_FALSE(fu->segments[0].q_seg_imu_deg.has_value());
  EXPECT_EQ(fu->segments[1].q_seg_imu_deg, Vec3d(1, 1, 1));
  EXPECT_EQ(fu->segments[2].p_seg_imu_mm, Vec3d(0.4, 0.4, 0.4));
  ASSERT_EQ(r.uncertainty->intrinsics.size(), 2u);
  const IntrinsicsUncertainty& hu = r.uncertainty->intrinsics.at(kHandSensor);
  EXPECT_EQ(hu.mag_hard_iron_ut, Vec3d(0.3, 0.25, 0.4));
  EXPECT_EQ(hu.gyr_bias_rad_s, Vec3d(1e-4, 2e-4, 3e-4));
  EXPECT_FALSE(hu.acc_bias_m_s2.has_value());
  EXPECT_EQ(r.uncertainty->intrinsics.at(sensor_id(Finger::kIndex, 0)).acc_bias_m_s2,
            Vec3d(0.02, 0.03, 0.04));
  EXPECT_FALSE(fu->joints_q_neutral_deg[0].has_value());
  EXPECT_EQ(fu->joints_q_neutral_deg[1], Vec3d(2, 2, 2));
  EXPECT_TRUE(r.uncertainty->fingers[static_cast<int>(Finger::kThumb)].has_value());
  EXPECT_FALSE(r.uncertainty->fingers[static_cast<int>(Finger::kLittle)].has_value());
  ASSERT_TRUE(r.fit.has_value());
  EXPECT_EQ(r.fit->method, "functional");
  EXPECT_EQ(r.fit->inputs, m.fit->inputs);
  EXPECT_EQ(r.fit->residual_rms, 1.0234);
  EXPECT_EQ(r.fit->solver_summary, m.fit->solver_summary);
  ASSERT_EQ(r.fit->verdicts.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(r.fit->verdicts[i].parameter, m.fit->verdicts[i].parameter);
    EXPECT_EQ(r.fit->verdicts[i].verdict, m.fit->verdicts[i].verdict);
    EXPECT_EQ(r.fit->verdicts[i].reason, m.fit->verdicts[i].reason);
  }
  // Writing what was read gives the same text (a fixed point).
  EXPECT_EQ(model_to_yaml(r), model_to_yaml(parse_model(model_to_yaml(r), "again")));
}

TEST(ModelYaml, HandOnlyModelAndSpecExample) {
  HandModel m;
  const HandModel r = parse_model(model_to_yaml(m), "hand_only.yaml");
  for (Finger f : kAllFingers) EXPECT_FALSE(r.has_finger(f));
  EXPECT_FALSE(r.imu_noise.has_value());
  const std::string spec_example = R"(format: handkin-model/1
side: left
subject: s01
hand:
  q_seg_imu: [1, 0, 0, 0]            # IMU -> hand frame
fingers:                             # any subset
  index:
    root_centre_mm: [-8.0, 62.0, -12.0]
    segments:
      proximal: {next_centre_mm: [-1.2, 44.6, 0.4], q_seg_imu: [1, 0, 0, 0], p_seg_imu_mm: [6.5, 22.0, 0.0]}
      medial:   {next_centre_mm: [0, 25, 0], q_seg_imu: [0.7071068, 0.7071068, 0, 0], p_seg_imu_mm: [5, 12, 0]}
      distal:   {next_centre_mm: [0, 20, 0], q_seg_imu: [1, 0, 0, 0], p_seg_imu_mm: [5, 10, 0]}
    joints:
      mcp: {q_neutral: [1, 0, 0, 0]}
      pip: {q_neutral: [1, 0, 0, 0]}
      dip: {q_neutral: [1, 0, 0, 0]}
)";
  const HandModel s = parse_model(spec_example, "spec.yaml");
  ASSERT_TRUE(s.has_finger(Finger::kIndex));
  EXPECT_EQ(s.finger(Finger::kIndex).segments[0].next_centre_mm, Vec3d(-1.2, 44.6, 0.4));
  EXPECT_NEAR(s.finger(Finger::kIndex).segments[1].q_seg_imu.norm(), 1.0, 1e-15);
  EXPECT_TRUE(validate(s).empty());
}

}  // namespace
}  // namespace handkin::io
