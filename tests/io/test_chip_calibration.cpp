// The chip calibration file (handkin-chips/1): round trip, and every kind of bad input is one
// InputError naming the file, the line, the key, the value found and the rule.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "handkin/io/model_yaml.h"
#include "io_test_util.h"

namespace handkin::io {
namespace {

using test::replaced;

using ::testing::HasSubstr;

const std::string kChips = R"(format: handkin-chips/1
intrinsics:
  hand:
    gyr_scale_misalignment: [[1.01, 0.002, 0], [0, 0.99, 0.001], [0.003, 0, 1.002]]
    acc_scale_misalignment: [[0.995, 0, 0], [0.001, 1.004, 0], [0, 0, 1]]
  index_proximal:
    gyr_scale_misalignment: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
  thumb_distal: {}
)";

std::string chips_error(const std::string& text) {
  return test::input_error_of([&] { parse_chip_calibration(text, "chips.yaml"); });
}

TEST(ChipCalibration, ParsesTheMatricesAndNothingElse) {
  const ChipCalibration c = parse_chip_calibration(kChips, "chips.yaml");
  ASSERT_EQ(c.size(), 3u);
  const ImuIntrinsics& h = c.at(kHandSensor);
  ASSERT_TRUE(h.gyr_scale_misalignment && h.acc_scale_misalignment);
  EXPECT_EQ((*h.gyr_scale_misalignment)(0, 0), 1.01);
  EXPECT_EQ((*h.gyr_scale_misalignment)(0, 1), 0.002);
  EXPECT_EQ((*h.gyr_scale_misalignment)(2, 0), 0.003);
  EXPECT_EQ((*h.acc_scale_misalignment)(1, 0), 0.001);
  EXPECT_FALSE(h.gyr_bias_rad_s || h.acc_bias_m_s2 || h.mag_hard_iron_ut || h.mag_soft_iron);
  const SensorId ip = *parse_sensor_name("index_proximal");
  EXPECT_TRUE(c.at(ip).gyr_scale_misalignment);
  EXPECT_FALSE(c.at(ip).acc_scale_misalignment);
  const SensorId td = *parse_sensor_name("thumb_distal");
  EXPECT_FALSE(c.at(td).gyr_scale_misalignment || c.at(td).acc_scale_misalignment);
}

TEST(ChipCalibration, RoundTripIsExact) {
  ChipCalibration c;
  Mat3d g;
  g << 1.0123456789012345, 0.0021, -0.0017, 0.003, 0.98765, 1e-5, -2.5e-4, 0.0011, 1.0001;
  c[kHandSensor].gyr_scale_misalignment = g;
  c[kHandSensor].acc_scale_misalignment = g.transpose();
  c[*parse_sensor_name("little_distal")].acc_scale_misalignment = Mat3d::Identity() * 1.5;
  const ChipCalibration back = parse_chip_calibration(chip_calibration_to_yaml(c), "rt");
  ASSERT_EQ(back.size(), c.size());
  for (const auto& [s, in] : c) {
    const ImuIntrinsics& b = back.at(s);
    ASSERT_EQ(b.gyr_scale_misalignment.has_value(), in.gyr_scale_misalignment.has_value());
    ASSERT_EQ(b.acc_scale_misalignment.has_value(), in.acc_scale_misalignment.has_value());
    if (in.gyr_scale_misalignment) {
      EXPECT_EQ(*b.gyr_scale_misalignment, *in.gyr_scale_misalignment);
    }
    if (in.acc_scale_misalignment) {
      EXPECT_EQ(*b.acc_scale_misalignment, *in.acc_scale_misalignment);
    }
  }
  test::TempDir dir;
  write_chip_calibration(c, dir / "chips.yaml");
  EXPECT_EQ(read_chip_calibration(dir / "chips.yaml").size(), c.size());
  EXPECT_EQ(parse_chip_calibration(chip_calibration_to_yaml({}), "empty").size(), 0u);
}

TEST(ChipCalibration, UnknownKeyIsAnError) {
  const std::string m = chips_error(
      replaced(kChips, "  thumb_distal: {}", "  thumb_distal: {gyr_bias_rad_s: [0, 0, 0]}"));
  EXPECT_THAT(m, HasSubstr("chips.yaml:8: intrinsics.thumb_distal.gyr_bias_rad_s"));
  EXPECT_THAT(m, HasSubstr("unknown key"));
  EXPECT_THAT(chips_error(kChips + "extra: 1\n"), HasSubstr("chips.yaml:9: extra"));
}

TEST(ChipCalibration, UnknownSensorIsAnError) {
  const std::string m = chips_error(replaced(kChips, "  index_proximal:", "  index_proxmal:"));
  EXPECT_THAT(m, HasSubstr("chips.yaml:6: intrinsics.index_proxmal: unknown sensor, expected one "
                           "of: hand, "));
}

TEST(ChipCalibration, BadMatrixShapeIsAnError) {
  const std::string m =
      chips_error(replaced(kChips, "[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "[[1, 0, 0], [0, 1, 0]]"));
  EXPECT_THAT(m, HasSubstr("chips.yaml:7: intrinsics.index_proximal.gyr_scale_misalignment = "
                           "[[1, 0, 0], [0, 1, 0]]"));
  EXPECT_THAT(m, HasSubstr("3x3 matrix"));
  EXPECT_THAT(chips_error(replaced(kChips, "[[1, 0, 0], [0, 1, 0], [0, 0, 1]]",
                                   "[[1, 0, 0], [0, 1, x], [0, 0, 1]]")),
              HasSubstr("chips.yaml:7: intrinsics.index_proximal.gyr_scale_misalignment"));
}

TEST(ChipCalibration, NonPositiveDeterminantIsAnError) {
  // A reflection (det -1) and a singular matrix (det 0).
  const std::string m = chips_error(
      replaced(kChips, "[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "[[1, 0, 0], [0, 1, 0], [0, 0, -1]]"));
  EXPECT_THAT(m, HasSubstr("chips.yaml:7: intrinsics.index_proximal.gyr_scale_misalignment = "
                           "[[1, 0, 0], [0, 1, 0], [0, 0, -1]]: expected an invertible matrix "
                           "with a positive determinant"));
  EXPECT_THAT(chips_error(replaced(kChips, "[[0.995, 0, 0], [0.001, 1.004, 0], [0, 0, 1]]",
                                   "[[1, 0, 0], [1, 0, 0], [0, 0, 1]]")),
              HasSubstr("chips.yaml:5: intrinsics.hand.acc_scale_misalignment"));
}

TEST(ChipCalibration, WrongFormatOrMissingBlockIsAnError) {
  EXPECT_THAT(chips_error(replaced(kChips, "handkin-chips/1", "handkin-model/1")),
              HasSubstr("chips.yaml:1: format = handkin-model/1: expected handkin-chips/1"));
  EXPECT_THAT(chips_error("format: handkin-chips/1\n"), HasSubstr("intrinsics"));
  EXPECT_THAT(test::input_error_of([] { read_chip_calibration("/nonexistent/chips.yaml"); }),
              HasSubstr("/nonexistent/chips.yaml"));
}

}  // namespace
}  // namespace handkin::io
