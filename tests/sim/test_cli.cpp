// `handkin simulate` from the command line: exit statuses and the folder it writes. Skips when
// the handkin binary has not been built.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>

#include "handkin/io/model_yaml.h"
#include "handkin/io/recording.h"

namespace handkin::sim {
namespace {

namespace fs = std::filesystem;

int run(const std::string& args) {
  const fs::path bin = fs::path(HANDKIN_BINARY_DIR) / "apps" / "handkin";
  const std::string cmd = bin.string() + " simulate " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class SimCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(fs::path(HANDKIN_BINARY_DIR) / "apps" / "handkin"))
      GTEST_SKIP() << "handkin binary not built (ninja -C build handkin)";
    // One folder per test: ctest runs the tests of this program in parallel.
    dir_ = fs::path(HANDKIN_BINARY_DIR) / "test_sim_tmp" /
           ("cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
  }
  fs::path dir_;
};

TEST_F(SimCli, WritesARecordingFolder) {
  ASSERT_EQ(run("--protocol flexion --fingers index --duration-s 2 --side right --seed 5 --out " +
                dir_.string()),
            0);
  const io::RecordingFiles files = io::find_recording(dir_);
  EXPECT_EQ(io::read_recording_meta(files.recording_yaml).side, Side::kRight);
  ASSERT_TRUE(files.truth.has_value());
  EXPECT_TRUE(io::read_model(*files.truth).has_finger(Finger::kIndex));
  EXPECT_EQ(run("--help"), 0);
}

TEST_F(SimCli, BadOptionsExitWithStatus2) {
  const std::string out = " --out " + dir_.string();
  EXPECT_EQ(run("--protocol jogging" + out), 2);
  EXPECT_EQ(run("--protocol flexion --fingers index,pinky" + out), 2);
  EXPECT_EQ(run("--protocol flexion --duration-s -3" + out), 2);
  EXPECT_EQ(run("--protocol flexion --duration-s 0" + out), 2);
  EXPECT_EQ(run("--protocol flexion --duration-s abc" + out), 2);
  EXPECT_EQ(run("--protocol flexion --duration-s 1e9" + out), 2);  // over 24 h
  EXPECT_EQ(run("--protocol flexion --duration-s inf" + out), 2);
  EXPECT_EQ(run("--protocol flexion --side middle" + out), 2);
  EXPECT_EQ(run("--protocol flexion --seed -1" + out), 2);
  EXPECT_EQ(run("--protocol flexion"), 2);  // no --out
  EXPECT_FALSE(fs::exists(dir_ / "imu.csv.gz"));
}

}  // namespace
}  // namespace handkin::sim
