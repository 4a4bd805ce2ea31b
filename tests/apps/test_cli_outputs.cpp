// Bad outputs and bad combinations of inputs through the real program, each refused with exit
// status 2 and one message before any work: an output path that is a folder, empty, or in a
// folder that does not exist; NaN priors; the same recording folder twice, or a copy of it; two
// subjects in one fit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "temp_dir.h"

namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class CliOutputs : public ::testing::Test {
 protected:
  /// Runs handkin with `args`; returns the exit status and fills err_.
  int run(const std::string& args) {
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd =
        std::string("'") + HANDKIN_EXE + "' " + args + " >/dev/null 2>'" + err.string() + "'";
    const int raw = std::system(cmd.c_str());
    std::ifstream in(err);
    err_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }
  /// A short simulated recording of subject `seed`.
  fs::path recording(const std::string& name, const std::string& protocol, int seed) {
    const fs::path d = dir_ / name;
    EXPECT_EQ(run("simulate --protocol " + protocol + " --seed " + std::to_string(seed) +
                  " --fingers index --duration-s 12 --out '" + d.string() + "'"),
              0)
        << err_;
    return d;
  }
  handkin::test::ScopedTempDir tmp_{"handkin_cli_outputs"};
  fs::path dir_ = tmp_.path();
  std::string err_;
};

TEST_F(CliOutputs, FitRefusesABadOutputOrBadInputsBeforeFitting) {
  const fs::path rec = recording("cal", "calibration", 3);
  const std::string r = " '" + rec.string() + "'";
  fs::create_directories(dir_ / "models");
  EXPECT_EQ(run("fit --out '" + (dir_ / "models").string() + "'" + r), 2);
  EXPECT_THAT(err_, HasSubstr("--out: found the folder"));
  EXPECT_EQ(run("fit --out ''" + r), 2);
  EXPECT_THAT(err_, HasSubstr("--out: found an empty path"));
  EXPECT_EQ(run("fit --out '" + (dir_ / "none" / "m.yaml").string() + "'" + r), 2);
  EXPECT_THAT(err_, HasSubstr("does not exist"));
  EXPECT_EQ(run("fit --out m.yaml --hand-length-mm nan" + r), 2);
  EXPECT_THAT(err_, HasSubstr("--hand-length-mm: found nan"));
  EXPECT_EQ(run("fit --out m.yaml" + r + " '" + rec.string() + "/'"), 2);
  EXPECT_THAT(err_, HasSubstr("given twice"));
  // A copy in another folder: the same samples twice (it counted twice, shrinking the sds).
  fs::copy(rec, dir_ / "cal_copy", fs::copy_options::recursive);
  EXPECT_EQ(run("fit --out m.yaml" + r + " '" + (dir_ / "cal_copy").string() + "'"), 2);
  EXPECT_THAT(err_, HasSubstr("cal_copy: the same samples as"));
  const fs::path other = recording("cal2", "calibration", 4);
  EXPECT_EQ(run("fit --out '" + (dir_ / "m.yaml").string() + "'" + r + " '" + other.string() + "'"),
            2);
  EXPECT_THAT(err_, HasSubstr("subject: found 'sim-s4', expected 'sim-s3'"));
  EXPECT_FALSE(fs::exists(dir_ / "m.yaml"));
}

TEST_F(CliOutputs, RunAndEvalRefuseABadOutput) {
  const fs::path rec = recording("flex", "flexion", 3);
  const std::string model = " --model '" + (rec / "truth.yaml").string() + "'";
  EXPECT_EQ(run("run" + model + " --out '" + dir_.string() + "' '" + rec.string() + "'"), 2);
  EXPECT_THAT(err_, HasSubstr("--out: found the folder"));
  EXPECT_EQ(run("run" + model + " --out '" + (dir_ / std::string(300, 'a')).string() + ".csv' '" +
                rec.string() + "'"),
            2);
  EXPECT_THAT(err_, HasSubstr("cannot create the file (File name too long)"));
  for (const char* input : {"truth.yaml", "imu.csv.gz", "recording.yaml"}) {
    EXPECT_EQ(run("run" + model + " --out '" + (rec / input).string() + "' '" + rec.string() + "'"),
              2)
        << input;
    EXPECT_THAT(err_, HasSubstr("one of the inputs")) << input;
  }
  EXPECT_TRUE(fs::exists(rec / "imu.csv.gz"));
  EXPECT_EQ(run("eval --tree '" + dir_.string() + "' --method truth --out '" +
                (rec / "recording.yaml").string() + "'"),
            2);
  EXPECT_THAT(err_, HasSubstr("--out: found the file"));
}

TEST_F(CliOutputs, RunWithoutTheHandIsAnErrorAndAFingerNeverEstimatedIsNamed) {
  // A recording of the index only, run with a five-finger model: four fingers named as never
  // estimated. The same rows without the hand IMU: nothing can be estimated, exit 2.
  const fs::path five = recording("five", "flexion", 3);
  EXPECT_EQ(run("simulate --protocol flexion --seed 3 --fingers thumb --duration-s 2 --out '" +
                (dir_ / "thumb").string() + "'"),
            0);
  const std::string model = " --model '" + (five / "truth.yaml").string() + "'";
  EXPECT_EQ(run("run" + model + " --out '" + (dir_ / "a.csv").string() + "' '" +
                (dir_ / "thumb").string() + "'"),
            0)
      << err_;
  EXPECT_THAT(err_, HasSubstr("no index_proximal, index_medial, index_distal rows: the index "
                              "finger was not estimated (index_valid is 0 on every row)"));
  EXPECT_THAT(err_, ::testing::Not(HasSubstr("the thumb finger was not estimated")));
  std::ofstream(dir_ / "nohand.csv")
      << "timestamp_ns,sensor,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z\n"
         "1000000000,index_proximal,0.1,0,0,0,0,9.81,,,\n";
  EXPECT_EQ(run("run" + model + " --out - - < '" + (dir_ / "nohand.csv").string() + "'"), 2);
  EXPECT_THAT(err_, HasSubstr("<stdin>: no 'hand' rows with a gyroscope"));
}

}  // namespace
