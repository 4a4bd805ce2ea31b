// `handkin fit --chip-calibration FILE` through the real program: a bad or missing chip
// calibration file is exit status 2 with one message naming the file, the line and the key.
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
using ::testing::Not;
namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

class CliFitChips : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("handkin_cli_chips_") + info->name() + "_" +
                                        std::to_string(static_cast<long>(::getpid())));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Runs handkin with `args`; returns the exit status and fills err_.
  int run(const std::string& args) {
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd =
        std::string("'") + HANDKIN_EXE + "' " + args + " >/dev/null 2>'" + err.string() + "'";
    const int raw = std::system(cmd.c_str());
    err_ = slurp(err);
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }

  fs::path chips(const std::string& text) {
    const fs::path p = dir_ / "chips.yaml";
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

  /// A recording folder (simulated calibration recording).
  fs::path recording() {
    const fs::path d = dir_ / "rec";
    const std::string cmd = std::string("'") + HANDKIN_EXE +
                            "' simulate --protocol calibration --seed 3 --fingers index --out '" +
                            d.string() + "' >/dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
    return d;
  }

  fs::path dir_;
  std::string err_;
};

TEST_F(CliFitChips, BadFileIsExit2WithTheMessage) {
  const fs::path rec = recording();
  const fs::path c = chips(
      "format: handkin-chips/1\nintrinsics:\n  hand:\n"
      "    gyr_scale_misalignment: [[1, 0, 0], [0, 1, 0], [0, 0, -1]]\n"
      "  index_proxmal: {}\n");
  const fs::path out = dir_ / "model.yaml";
  EXPECT_EQ(run("fit --out '" + out.string() + "' --chip-calibration '" + c.string() + "' '" +
                rec.string() + "'"),
            2);
  EXPECT_THAT(err_, HasSubstr(c.string() + ":4: intrinsics.hand.gyr_scale_misalignment"));
  EXPECT_THAT(err_, HasSubstr("positive determinant"));
  EXPECT_THAT(err_, HasSubstr(c.string() + ":5: intrinsics.index_proxmal: unknown sensor"));
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CliFitChips, GoodFileIsAppliedAndWritten) {
  const fs::path rec = recording();
  const fs::path c = chips(
      "format: handkin-chips/1\nintrinsics:\n  hand:\n"
      "    gyr_scale_misalignment: [[1.01, 0, 0], [0, 0.99, 0], [0, 0, 1]]\n"
      "    acc_scale_misalignment: [[1, 0.002, 0], [0, 1, 0], [0, 0, 1.005]]\n");
  const fs::path out = dir_ / "model.yaml";
  EXPECT_EQ(run("fit --no-uncertainty --out '" + out.string() + "' --chip-calibration '" +
                c.string() + "' '" + rec.string() + "'"),
            0)
      << err_;
  const std::string model = slurp(out);
  EXPECT_THAT(model, HasSubstr("gyr_scale_misalignment: [[1.01, 0, 0], [0, 0.99, 0], [0, 0, 1]]"));
  EXPECT_THAT(model,
              HasSubstr("acc_scale_misalignment: [[1, 0.002, 0], [0, 1, 0], [0, 0, 1.005]]"));
  EXPECT_EQ(run("check '" + out.string() + "'"), 0) << err_;
}

TEST_F(CliFitChips, MissingFileIsExit2NamingIt) {
  const fs::path out = dir_ / "model.yaml";
  const fs::path missing = dir_ / "no_such_chips.yaml";
  EXPECT_EQ(run("fit --out '" + out.string() + "' --chip-calibration '" + missing.string() + "' '" +
                dir_.string() + "'"),
            2);
  EXPECT_THAT(err_, HasSubstr(missing.string()));
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
