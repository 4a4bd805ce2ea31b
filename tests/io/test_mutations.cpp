// Property: no input, however mangled, makes a parser throw anything but InputError (or crash).
// Valid texts are mutated at random (fixed seeds) and fed to the in-memory entry points that a
// libFuzzer target would call.
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "handkin/io/imu_csv.h"
#include "handkin/io/model_yaml.h"
#include "handkin/io/recording.h"
#include "handkin/io/table_csv.h"
#include "io_test_util.h"

namespace handkin::io {
namespace {

std::string mutate(const std::string& in, std::mt19937& rng) {
  std::string s = in;
  static const std::string alphabet = ",\n\r-+.0123456789eE:[]{}# \"'\t\x00\xff\xef\xbb\xbfnaif";
  std::uniform_int_distribution<int> n_edits(1, 6);
  const int edits = n_edits(rng);
  for (int e = 0; e < edits && !s.empty(); ++e) {
    std::uniform_int_distribution<std::size_t> pos(0, s.size() - 1);
    std::uniform_int_distribution<std::size_t> ch(0, alphabet.size() - 1);
    const std::size_t p = pos(rng);
    switch (rng() % 5) {
      case 0:
        s[p] = alphabet[ch(rng)];
        break;
      case 1:
        s.insert(p, 1, alphabet[ch(rng)]);
        break;
      case 2:
        s.erase(p, 1 + rng() % 8);
        break;
      case 3:
        s.resize(p);
        break;  // truncation
      case 4:
        s[p] = static_cast<char>(rng() & 0xff);
        break;
    }
  }
  return s;
}

template <typename F>
void expect_only_input_errors(const std::string& valid, int trials, std::uint32_t seed, F&& parse) {
  test::WarningCapture quiet;
  std::mt19937 rng(seed);
  int errors = 0;
  for (int i = 0; i < trials; ++i) {
    const std::string text = mutate(valid, rng);
    try {
      parse(text);
    } catch (const InputError& e) {
      ++errors;
      const std::string what = e.what();
      ASSERT_FALSE(what.empty());
    } catch (const std::exception& e) {
      FAIL() << "mutation " << i << " threw a non-InputError: " << e.what() << "\ninput:\n" << text;
    }
  }
  // The mutations must actually exercise the error paths.
  EXPECT_GT(errors, trials / 10);
}

TEST(Mutations, ImuCsv) {
  std::string valid = "timestamp_ns,sensor,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z\n";
  for (int i = 0; i < 10; ++i)
    valid += std::to_string(1000 + 5 * i) + ",hand,0.01,-0.2,3e-3,0.1,0.2,9.81,20,0.5,-40\n" +
             std::to_string(1000 + 5 * i) + ",index_medial,0.01,-0.2,3e-3,,,,,,\n";
  expect_only_input_errors(valid, 3000, 1, [](const std::string& t) {
    std::istringstream in(t);
    ImuCsvReader r(in, "m.csv");
    ImuSample s;
    while (r.next(s)) {
    }
  });
}

TEST(Mutations, Table) {
  std::string valid = "timestamp_ns,index_tip_x_mm,hand_qw\n";
  for (int i = 0; i < 10; ++i) valid += std::to_string(i) + ",1.5,\n";
  expect_only_input_errors(valid, 2000, 2, [](const std::string& t) {
    std::istringstream in(t);
    TableCsvReader r(in, "m.csv");
    read_table(r);
  });
}

TEST(Mutations, Model) {
  HandModel m;
  FingerModel f;
  m.fingers[0] = f;
  m.fingers[2] = f;
  m.imu_noise = ImuNoise{1e-4, 1e-5, 1e-3, 1e-4};
  ImuIntrinsics in;
  in.mag_soft_iron = Mat3d::Identity();
  in.gyr_scale_misalignment = Mat3d::Identity() * 1.01;
  m.intrinsics[0] = in;
  FitReport fit;
  fit.method = "functional";
  fit.verdicts = {{"a.b", Verdict::kWeak, "r"}};
  m.fit = fit;
  const std::string valid = model_to_yaml(m);
  ASSERT_NO_THROW(parse_model(valid, "m.yaml"));
  expect_only_input_errors(valid, 3000, 3, [](const std::string& t) { parse_model(t, "m.yaml"); });
}

TEST(Mutations, ChipCalibration) {
  ChipCalibration chips;
  Mat3d t;
  t << 0.99, 0.004, -0.007, 0.001, 1.012, 0.003, -0.005, 0.006, 1.003;
  chips[0].gyr_scale_misalignment = t;
  chips[0].acc_scale_misalignment = t.transpose();
  chips[3].gyr_scale_misalignment = Mat3d::Identity();
  const std::string valid = chip_calibration_to_yaml(chips);
  ASSERT_NO_THROW(parse_chip_calibration(valid, "chips.yaml"));
  expect_only_input_errors(valid, 2000, 5,
                           [](const std::string& t) { parse_chip_calibration(t, "chips.yaml"); });
}

TEST(Mutations, RecordingMeta) {
  RecordingMeta meta;
  meta.protocol = "calibration";
  meta.description = "text: \"q\"";
  meta.gyr_range_dps = 2000;
  meta.phases = {{"flat", 0, 5}, {"flex", 5, 10}};
  const std::string valid = recording_meta_to_yaml(meta);
  expect_only_input_errors(valid, 2000, 4,
                           [](const std::string& t) { parse_recording_meta(t, "recording.yaml"); });
}

}  // namespace
}  // namespace handkin::io
