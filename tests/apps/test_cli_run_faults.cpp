// `handkin run` as a Unix filter, through the real program: end of standard input flushes the
// last instant (the streamed rows equal the batch file byte for byte); a reader that closes the
// pipe early (`| head`) ends the run cleanly (exit status 0, nothing on stderr), also for an
// input that would go on for hours; standard output that cannot be written is an error.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "handkin/sim/simulator.h"

namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

class CliRunFaults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ =
        new fs::path(fs::temp_directory_path() /
                     ("handkin_cli_run_faults_" + std::to_string(static_cast<long>(::getpid()))));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    handkin::sim::SimOptions o;
    o.protocol = "flexion";
    o.seed = 7;
    o.duration_s = 3.0;
    handkin::sim::write_recording(handkin::sim::simulate(o), *dir_ / "rec");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }

  /// Runs a bash script; returns its exit status (-1 when killed).
  static int bash(const std::string& script) {
    const fs::path f = *dir_ / "script.sh";
    std::ofstream(f) << script << "\n";
    const int raw = std::system(("bash " + q(f)).c_str());
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }
  /// PIPESTATUS of the last pipeline of a script that ends with `echo "${PIPESTATUS[@]}" > st`.
  static std::string pipestatus() {
    std::string s = slurp(*dir_ / "st");
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return s;
  }
  static std::string exe() { return std::string("'") + HANDKIN_EXE + "'"; }
  static fs::path rec() { return *dir_ / "rec"; }
  static fs::path model() { return *dir_ / "rec" / "truth.yaml"; }

  static fs::path* dir_;
};
fs::path* CliRunFaults::dir_ = nullptr;

TEST_F(CliRunFaults, EndOfStdinFlushesTheLastInstant) {
  const fs::path batch = *dir_ / "batch.csv", streamed = *dir_ / "streamed.csv",
                 err = *dir_ / "err.txt";
  ASSERT_EQ(bash(exe() + " run --model " + q(model()) + " --out " + q(batch) + " " + q(rec())), 0);
  ASSERT_EQ(bash("set -o pipefail; zcat " + q(rec() / "imu.csv.gz") + " | " + exe() +
                 " run --model " + q(model()) + " --out - - > " + q(streamed) + " 2> " + q(err)),
            0);
  EXPECT_EQ(slurp(err), "");
  const std::string a = slurp(batch), b = slurp(streamed);
  ASSERT_GT(a.size(), 10000u);
  EXPECT_EQ(a, b);  // the same rows, the last one included
  // One row per hand gyroscope sample (every hand row has one), and the header.
  ASSERT_EQ(bash("zcat " + q(rec() / "imu.csv.gz") + " | grep -c ',hand,' > " + q(*dir_ / "n.txt")),
            0);
  EXPECT_EQ(std::count(b.begin(), b.end(), '\n'), std::stol(slurp(*dir_ / "n.txt")) + 1);
}

TEST_F(CliRunFaults, ReaderClosingThePipeEndsTheStreamCleanly) {
  const fs::path out = *dir_ / "head.txt", err = *dir_ / "err.txt";
  ASSERT_EQ(bash("zcat " + q(rec() / "imu.csv.gz") + " | " + exe() + " run --model " + q(model()) +
                 " --out - - 2> " + q(err) + " | head -n 5 > " + q(out) +
                 "; echo \"${PIPESTATUS[@]}\" > " + q(*dir_ / "st")),
            0);
  // zcat may die of SIGPIPE (141) when handkin has stopped reading: that is the point.
  const std::string st = pipestatus();
  std::istringstream is(st);
  int s_zcat = -1, s_run = -1, s_head = -1;
  is >> s_zcat >> s_run >> s_head;
  EXPECT_EQ(s_run, 0) << "handkin's exit status: " << st;
  EXPECT_EQ(s_head, 0) << st;
  EXPECT_EQ(slurp(err), "");
  const std::string o = slurp(out);
  EXPECT_EQ(std::count(o.begin(), o.end(), '\n'), 5);
  EXPECT_THAT(o, ::testing::StartsWith("timestamp_ns,hand_qw"));
}

TEST_F(CliRunFaults, ReaderClosingThePipeEndsTheBatchRunCleanly) {
  const fs::path out = *dir_ / "head.txt", err = *dir_ / "err.txt";
  ASSERT_EQ(bash(exe() + " run --model " + q(model()) + " --out - " + q(rec()) + " 2> " + q(err) +
                 " | head -n 2 > " + q(out) + "; echo \"${PIPESTATUS[@]}\" > " + q(*dir_ / "st")),
            0);
  EXPECT_EQ(pipestatus(), "0 0");
  EXPECT_EQ(slurp(err), "");
}

TEST_F(CliRunFaults, StopsReadingAnEndlessInputWhenTheReaderIsGone) {
  // 20 million hand rows (28 hours at 200 Hz): if handkin went on reading after head left, the
  // pipeline would run into the timeout (status 124).
  const fs::path out = *dir_ / "head.txt", err = *dir_ / "err.txt";
  std::ofstream(*dir_ / "gen.awk")
      << "BEGIN {\n"
         "  print \"timestamp_ns,sensor,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z\"\n"
         "  for (i = 0; i < 20000000; i++)\n"
         "    printf \"%.0f,hand,0.01,0.02,0.03,0.1,0.2,9.8,20,0,-40\\n\", i * 5000000\n"
         "}\n";
  std::ofstream(*dir_ / "inner.sh")
      << "awk -f " << q(*dir_ / "gen.awk") << " | " << exe() << " run --model " << q(model())
      << " --out - - 2> " << q(err) << " | head -n 3 > " << q(out)
      << "; echo \"${PIPESTATUS[@]}\" > " << q(*dir_ / "st") << "\n";
  const int status = bash("timeout 120 bash " + q(*dir_ / "inner.sh"));
  EXPECT_NE(status, 124) << "handkin did not stop";
  const std::string st = pipestatus();
  std::istringstream is(st);
  int s_gen = -1, s_run = -1, s_head = -1;
  is >> s_gen >> s_run >> s_head;
  EXPECT_EQ(s_run, 0) << st;
  EXPECT_EQ(s_head, 0) << st;
  EXPECT_EQ(slurp(err), "");
  const std::string o = slurp(out);
  EXPECT_EQ(std::count(o.begin(), o.end(), '\n'), 3);
}

TEST_F(CliRunFaults, UnwritableStdoutIsAnError) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  const fs::path err = *dir_ / "err.txt";
  const int status = bash(exe() + " run --model " + q(model()) + " --out - " + q(rec()) +
                          " > /dev/full 2> " + q(err));
  EXPECT_EQ(status, 2);
  EXPECT_THAT(slurp(err), HasSubstr("cannot write the estimates to standard output"));
}

}  // namespace
