// `handkin eval` exit statuses and messages (SPEC §6): bad input is exit 2 with one message naming
// the file and key; a batch with a failing recording still writes its tables and exits 1.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <system_error>

#include "temp_dir.h"

namespace {

namespace fs = std::filesystem;

const fs::path kHandkin = fs::path(HANDKIN_BINARY_DIR) / "apps" / "handkin";

struct CliRun {
  int status;
  std::string err;
};

CliRun run(const std::string& args) {
  const fs::path err =
      fs::temp_directory_path() / ("handkin_test_cli_eval_" + std::to_string(::getpid()) + ".err");
  const std::string cmd = kHandkin.string() + " " + args + " 2>" + err.string() + " >/dev/null";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  in.close();
  std::error_code ec;
  fs::remove(err, ec);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, ss.str()};
}

class CliEval : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kHandkin)) GTEST_SKIP() << "handkin not built at " << kHandkin;
    // A folder of its own per test and process (ctest runs the tests in parallel), removed at
    // the end of the test.
    tmp_ = std::make_unique<handkin::test::ScopedTempDir>("handkin_test_cli_eval");
    dir_ = tmp_->path();
  }
  std::unique_ptr<handkin::test::ScopedTempDir> tmp_;
  fs::path dir_;
};

TEST_F(CliEval, BadManifestIsExitTwoNamingTheKey) {
  std::ofstream(dir_ / "m.yaml")
      << "format: handkin-eval/1\nentries:\n  - recordings: [a]\n    method: paper\n";
  const CliRun r =
      run("eval --manifest " + (dir_ / "m.yaml").string() + " --out " + (dir_ / "out").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("m.yaml: entries[0].calibration"), std::string::npos) << r.err;
}

TEST_F(CliEval, BadShardAndNothingToDoAreExitTwo) {
  std::ofstream(dir_ / "m.yaml")
      << "format: handkin-eval/1\nentries:\n  - {recordings: [a], method: truth}\n";
  CliRun r = run("eval --manifest " + (dir_ / "m.yaml").string() + " --shard 3/2 --out " +
                 (dir_ / "o").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("expected K/N"), std::string::npos) << r.err;
  r = run("eval --out " + (dir_ / "o").string());
  EXPECT_EQ(r.status, 2) << r.err;
  r = run("eval --merge --out " + (dir_ / "o").string() + " " + (dir_ / "nothing").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("results.csv"), std::string::npos) << r.err;
}

TEST_F(CliEval, FailingRecordingIsReportedAndTheTablesWritten) {
  // A recording folder without imu.csv: the entry fails, the batch still writes its files.
  fs::create_directories(dir_ / "rec");
  std::ofstream(dir_ / "rec" / "recording.yaml")
      << "format: handkin-recording/1\nside: left\nprotocol: flexion\n";
  std::ofstream(dir_ / "m.yaml")
      << "format: handkin-eval/1\nentries:\n  - {recordings: [rec], method: truth}\n";
  const CliRun r = run("eval --manifest " + (dir_ / "m.yaml").string() +
                       " --progress lines --out " + (dir_ / "out").string());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("FAILED"), std::string::npos) << r.err;
  for (const char* f : {"results.csv", "status.csv", "summary.md", "report.html"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
}

}  // namespace
