// `handkin check` through the real program: exit status 0 / 2 and the one message on stderr.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

struct CliRun {
  int status = -1;
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

class CliCheck : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // The process id keeps concurrent runs of the suite (two build trees, ctest -j) apart.
    dir_ = fs::temp_directory_path() / (std::string("handkin_cli_") + info->name() + "_" +
                                        std::to_string(static_cast<long>(::getpid())));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliRun run(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = std::string("'") + HANDKIN_EXE + "' " + args + " >'" + out.string() +
                            "' 2>'" + err.string() + "'";
    const int raw = std::system(cmd.c_str());
    CliRun r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  /// A small valid recording folder; returns its path.
  fs::path recording(const std::string& name, const std::string& imu_rows) {
    const fs::path d = dir_ / name;
    fs::create_directories(d);
    write_text(d / "recording.yaml",
               "format: handkin-recording/1\nside: left\nprotocol: static\n"
               "phases:\n  - {label: flat, start_s: 0, end_s: 0.01}\n");
    write_text(
        d / "imu.csv",
        "timestamp_ns,sensor,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z\n" + imu_rows);
    return d;
  }

  fs::path dir_;
};

const std::string kRows =
    "0,hand,0.01,0.02,0.03,0.1,0.2,9.8,20,0,-40\n"
    "0,index_proximal,0.01,0.02,0.03,0.1,0.2,9.8,,,\n"
    "5000000,hand,0.01,0.02,0.03,,,,,,\n"
    "5000000,index_proximal,0.01,0.02,0.03,,,,,,\n"
    "10000000,hand,0.01,0.02,0.03,0.1,0.2,9.8,20,0,-40\n"
    "10000000,index_proximal,0.01,0.02,0.03,0.1,0.2,9.8,,,\n";

TEST_F(CliCheck, ValidRecordingSummary) {
  const fs::path d = recording("good", kRows);
  const CliRun r = run("check '" + d.string() + "'");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("valid recording (static, left, 1 phase): 2 sensors, 6 rows, "
                               "0.010 s; hand: gyr 3 @ 200.0 Hz, acc 2 @ 100.0 Hz, mag 2 @ 100.0 "
                               "Hz; index_proximal: gyr 3 @ 200.0 Hz, acc 2 @ 100.0 Hz"));
  EXPECT_EQ(r.err, "");
}

TEST_F(CliCheck, BadImuRowExitsTwoWithTheMessage) {
  const fs::path d = recording("bad", kRows + "15000000,hand,abc,0,0,,,,,,\n");
  const CliRun r = run("check '" + d.string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "handkin: error: " + (d / "imu.csv").string() +
                       ":8: column gyr_x: found 'abc', expected a finite number or an empty "
                       "cell\n");
  EXPECT_EQ(r.out, "");
}

TEST_F(CliCheck, DegreesPerSecondIsCaught) {
  const fs::path d = recording("deg", kRows + "15000000,hand,0.1,171.9,0,,,,,,\n");
  const CliRun r = run("check '" + d.string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("imu.csv:8: column gyr_y: found '171.9', expected rad/s"));
}

TEST_F(CliCheck, TimestampsInMicrosecondsAreNamed) {
  // 20 hand gyroscope rows 5 us apart: a 200 Hz gyroscope with its times in µs read as ns
  // (200 kHz). Valid, but a warning says what the times look like (before: no word).
  std::string rows;
  for (int i = 0; i < 20; ++i)
    rows += std::to_string(i * 5000) + ",hand,0.01,0.02,0.03,0.1,0.2,9.8,,,\n";
  const fs::path d = recording("us", rows);
  const CliRun r = run("check '" + d.string() + "'");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("sensor hand gyr at 200000.0 Hz: expected timestamp_ns in "
                               "nanoseconds (SPEC §2)"));
  EXPECT_THAT(r.err, HasSubstr("these look like microseconds or milliseconds"));
  // The usual rates say nothing.
  EXPECT_EQ(run("check '" + recording("good", kRows).string() + "'").err, "");
}

TEST_F(CliCheck, MissingFileAndFolder) {
  CliRun r = run("check '" + (dir_ / "nowhere").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("nowhere: no such file or folder"));
  const fs::path d = dir_ / "no_imu";
  fs::create_directories(d);
  write_text(d / "recording.yaml", "format: handkin-recording/1\nside: left\nprotocol: x\n");
  r = run("check '" + d.string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("imu.csv: missing: a recording folder needs imu.csv or "
                               "imu.csv.gz"));
  r = run("check '" + (dir_ / "model.yaml").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("model.yaml: no such file or folder"));
}

TEST_F(CliCheck, BadRecordingYaml) {
  const fs::path d = recording("meta", kRows);
  write_text(d / "recording.yaml", "format: handkin-recording/1\nside: middle\nprotocol: x\n");
  const CliRun r = run("check '" + d.string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "handkin: error: " + (d / "recording.yaml").string() +
                       ":2: side = middle: expected left or right\n");
}

TEST_F(CliCheck, BadReferenceAndTruth) {
  fs::path d = recording("ref", kRows);
  write_text(d / "reference.csv", "timestamp_ns,index_tip_x_mm\n0,1\n5000000,oops\n");
  CliRun r = run("check '" + d.string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("reference.csv:3: column index_tip_x_mm: found 'oops'"));

  d = recording("truth", kRows);
  write_text(d / "truth.yaml",
             "format: handkin-model/1\nside: left\nhand: {q_seg_imu: [1, 0, 0, "
             "0]}\nfingers: {index: {}}\n");
  r = run("check '" + d.string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("truth.yaml: "));
  EXPECT_THAT(r.err, HasSubstr("fingers.index.root_centre_mm: missing"));
}

TEST_F(CliCheck, ModelFiles) {
  write_text(dir_ / "hand.yaml",
             "format: handkin-model/1\nside: right\nhand: {q_seg_imu: [1, 0, "
             "0, 0]}\n");
  CliRun r = run("check '" + (dir_ / "hand.yaml").string() + "'");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("hand.yaml: valid hand model (right, hand only)"));

  write_text(dir_ / "bad.yaml",
             "format: handkin-model/1\nside: right\nhand: {q_seg_imu: [1, 0, "
             "0, 0.5]}\n");
  r = run("check '" + (dir_ / "hand.yaml").string() + "' '" + (dir_ / "bad.yaml").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("hand.yaml: valid hand model"));  // the valid one is still listed
  EXPECT_THAT(r.err, HasSubstr("bad.yaml:3: hand.q_seg_imu = [1, 0, 0, 0.5] (norm 1.11803): must "
                               "be a unit quaternion"));
}

TEST_F(CliCheck, GarbageAndNoArguments) {
  const fs::path d = recording("garbage", "");
  std::string junk;
  for (int i = 0; i < 4096; ++i) junk += static_cast<char>((i * 131 + 7) % 256);
  write_text(d / "imu.csv", junk);
  CliRun r = run("check '" + d.string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("imu.csv:1: "));
  fs::remove(d / "imu.csv");
  write_text(d / "imu.csv.gz", junk);
  r = run("check '" + d.string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("imu.csv.gz: not a gzip file"));
  r = run("check");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("PATH"));
}

TEST_F(CliCheck, SimulatedRecordingIsValid) {
  const fs::path d = dir_ / "sim";
  const CliRun sim =
      run("simulate --protocol calibration --seed 7 --duration-s 3 --out '" + d.string() + "'");
  if (sim.status == 1 && sim.err.find("not in this version") != std::string::npos)
    GTEST_SKIP() << "handkin simulate is not in this build";
  ASSERT_EQ(sim.status, 0) << sim.err;
  const CliRun r = run("check '" + d.string() + "'");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("valid recording (calibration, left, "));
  EXPECT_THAT(r.out, HasSubstr("16 sensors"));
  EXPECT_THAT(r.out, HasSubstr("reference.csv.gz: "));
  EXPECT_THAT(r.out, HasSubstr("truth.yaml: fingers thumb,index,middle,ring,little"));
  EXPECT_EQ(r.err, "");  // no warnings either
}

TEST_F(CliCheck, BroadTrial) {
  const fs::path broad =
      fs::path(HANDKIN_SHARED_DIR) / "data" / "broad" / "01_undisturbed_slow_rotation_A";
  if (!fs::is_directory(broad)) GTEST_SKIP() << "BROAD data not found at " << broad;
  const CliRun r = run("check '" + broad.string() + "'");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("1 sensor, 56940 rows"));
  EXPECT_THAT(r.out, HasSubstr("hand: gyr 56940 @ 285.7 Hz"));
}

}  // namespace
