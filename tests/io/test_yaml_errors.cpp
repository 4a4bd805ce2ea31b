// Bad YAML input (model, recording.yaml, the YamlDoc helper): every problem is reported at once
// with file, line, key path, the value found and the rule.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "handkin/io/model_yaml.h"
#include "handkin/io/recording.h"
#include "handkin/io/yaml_util.h"
#include "io_test_util.h"

namespace handkin::io {
namespace {

using test::replaced;

using ::testing::HasSubstr;
using ::testing::Not;

// A valid model; tests break one thing at a time by text replacement.
const std::string kModel = R"(format: handkin-model/1
side: left
subject: s01
hand:
  q_seg_imu: [1, 0, 0, 0]
fingers:
  index:
    root_centre_mm: [-8.0, 62.0, -12.0]
    segments:
      proximal: {next_centre_mm: [-1.2, 44.6, 0.4], q_seg_imu: [1, 0, 0, 0], p_seg_imu_mm: [6.5, 22.0, 0.0]}
      medial: {next_centre_mm: [0, 25, 0], q_seg_imu: [1, 0, 0, 0], p_seg_imu_mm: [5, 12, 0]}
      distal: {next_centre_mm: [0, 20, 0], q_seg_imu: [1, 0, 0, 0], p_seg_imu_mm: [5, 10, 0]}
    joints:
      mcp: {q_neutral: [1, 0, 0, 0]}
      pip: {q_neutral: [1, 0, 0, 0]}
      dip: {q_neutral: [1, 0, 0, 0]}
)";

std::string model_error(const std::string& text) {
  return test::input_error_of([&] { parse_model(text, "model.yaml"); });
}

TEST(ModelYamlErrors, ValidModelParses) { EXPECT_NO_THROW(parse_model(kModel, "model.yaml")); }

TEST(ModelYamlErrors, NonUnitQuaternion) {
  const std::string m =
      model_error(replaced(kModel, "medial: {next_centre_mm: [0, 25, 0], q_seg_imu: [1, 0, 0, 0]",
                           "medial: {next_centre_mm: [0, 25, 0], q_seg_imu: [1, 0, 0, 0.2]"));
  EXPECT_EQ(m,
            "model.yaml:11: fingers.index.segments.medial.q_seg_imu = [1, 0, 0, 0.2] (norm "
            "1.0198): must be a unit quaternion (norm within 1e-3 of 1)");
}

TEST(ModelYamlErrors, SlightlyOffQuaternionIsNormalized) {
  const HandModel m = parse_model(
      replaced(kModel, "  q_seg_imu: [1, 0, 0, 0]", "  q_seg_imu: [1.0005, 0, 0, 0]"), "m");
  EXPECT_EQ(m.hand_q_seg_imu.w(), 1.0);
}

TEST(ModelYamlErrors, UnknownKeyWithPath) {
  const std::string m =
      model_error(replaced(kModel, "      pip: {q_neutral: [1, 0, 0, 0]}",
                           "      pip: {q_neutral: [1, 0, 0, 0], axis: [0, 0, 1]}"));
  EXPECT_EQ(m,
            "model.yaml:15: fingers.index.joints.pip.axis: unknown key, expected one of: "
            "q_neutral");
  EXPECT_THAT(model_error(kModel + "colour: blue\n"),
              HasSubstr("model.yaml:17: colour: unknown key, expected one of: format, side"));
}

TEST(ModelYamlErrors, WrongTypes) {
  EXPECT_THAT(model_error(replaced(kModel, "root_centre_mm: [-8.0, 62.0, -12.0]",
                                   "root_centre_mm: [-8.0, sixty, -12.0]")),
              HasSubstr("model.yaml:8: fingers.index.root_centre_mm = [-8.0, sixty, -12.0]: "
                        "element 2 'sixty': expected a number"));
  EXPECT_THAT(model_error(replaced(kModel, "root_centre_mm: [-8.0, 62.0, -12.0]",
                                   "root_centre_mm: [-8.0, 62.0]")),
              HasSubstr("fingers.index.root_centre_mm = [-8.0, 62.0]: expected a list of 3 "
                        "numbers"));
  EXPECT_THAT(model_error(replaced(kModel, "subject: s01", "subject: [s, 01]")),
              HasSubstr("model.yaml:3: subject = [s, 01]: expected a string"));
  EXPECT_THAT(model_error(replaced(kModel, "  q_seg_imu: [1, 0, 0, 0]", "  q_seg_imu: 1")),
              HasSubstr("model.yaml:5: hand.q_seg_imu = 1: expected a list of 4 numbers"));
  EXPECT_THAT(model_error(replaced(kModel, "root_centre_mm: [-8.0, 62.0, -12.0]",
                                   "root_centre_mm: [-8.0, .nan, -12.0]")),
              HasSubstr("expected a finite number"));
  EXPECT_THAT(model_error(replaced(kModel, "  index:\n    root", "  index: 3\n  x:\n    root")),
              HasSubstr("fingers.index = 3: expected a mapping"));
}

TEST(ModelYamlErrors, TooShortSegment) {
  EXPECT_EQ(model_error(replaced(kModel, "distal: {next_centre_mm: [0, 20, 0]",
                                 "distal: {next_centre_mm: [0, 2, 0]")),
            "model.yaml:12: fingers.index.segments.distal.next_centre_mm = [0, 2, 0] (length 2 "
            "mm): the segment must be at least 3 mm long");
  EXPECT_THAT(model_error(replaced(kModel, "distal: {next_centre_mm: [0, 20, 0]",
                                   "distal: {next_centre_mm: [0, -2.5, 0]")),
              HasSubstr("(length 2.5 mm): the segment must be at least 3 mm long"));
}

TEST(ModelYamlErrors, ValuesThatDescribeNoHandOrChip) {
  // Bounds (docs/formats.md): beyond them the file is broken or in the wrong unit, and the
  // estimator would write infinite or empty rows marked valid.
  EXPECT_THAT(model_error(replaced(kModel, "distal: {next_centre_mm: [0, 20, 0]",
                                   "distal: {next_centre_mm: [0, 1e300, 0]")),
              HasSubstr("found a segment 1e+300 mm long, expected at most 200 mm"));
  EXPECT_THAT(
      model_error(replaced(kModel, "p_seg_imu_mm: [5, 10, 0]", "p_seg_imu_mm: [5, 1e3, 0]")),
      HasSubstr("found the IMU 1000.01 mm from its segment's origin, expected at most 100 mm"));
  EXPECT_THAT(
      model_error(replaced(kModel, "root_centre_mm: [-8.0, 62.0, -12.0]",
                           "root_centre_mm: [-8.0, 620.0, -12.0]")),
      HasSubstr("fingers.index.root_centre_mm = [-8.0, 620.0, -12.0]: found 620.168 mm from the "
                "hand IMU, expected at most 300 mm"));
  const std::string in = kModel + "intrinsics:\n  index_distal:\n";
  EXPECT_THAT(model_error(in + "    gyr_bias_rad_s: [1e308, 0, 0]\n"),
              HasSubstr("found 1e+308 on an axis, expected at most 2"));
  EXPECT_THAT(model_error(in + "    acc_bias_m_s2: [0, -9.81, 0]\n"),
              HasSubstr("expected at most 5"));
  EXPECT_THAT(model_error(in + "    mag_hard_iron_ut: [0, 0, 5000]\n"),
              HasSubstr("expected at most 1000"));
  EXPECT_THAT(model_error(in + "    gyr_scale_misalignment: [[57.3, 0, 0], [0, 57.3, 0], [0, 0, "
                               "57.3]]\n"),
              HasSubstr("found an entry 56.3 from the identity's, expected a correction within 0.5 "
                        "of the identity in every entry"));
  EXPECT_THAT(model_error(in + "    mag_soft_iron: [[3, 0, 0], [0, 1, 0], [0, 0, 1]]\n"),
              HasSubstr("expected a correction within 1 of the identity"));
  // Near-identity corrections, as a chip's and the simulator's are, pass.
  EXPECT_NO_THROW(parse_model(in + "    gyr_scale_misalignment: [[1.02, 0.01, 0], [0, 0.98, 0], "
                                   "[0, -0.01, 1]]\n    gyr_bias_rad_s: [0.03, -0.02, 0.1]\n",
                              "model.yaml"));
}

TEST(ModelYamlErrors, MissingSegmentOrJoint) {
  const std::string m = model_error(
      replaced(kModel,
               "      medial: {next_centre_mm: [0, 25, 0], q_seg_imu: [1, 0, 0, 0], p_seg_imu_mm: "
               "[5, 12, 0]}\n",
               ""));
  EXPECT_THAT(m, HasSubstr("model.yaml:10: fingers.index.segments.medial: missing, expected a "
                           "mapping {next_centre_mm, q_seg_imu, p_seg_imu_mm} (a finger needs all "
                           "three segments: proximal, medial, distal)"));
  EXPECT_THAT(model_error(replaced(kModel, "      dip: {q_neutral: [1, 0, 0, 0]}\n", "")),
              HasSubstr("fingers.index.joints.dip: missing, expected a mapping {q_neutral} (a "
                        "finger needs all three joints: mcp, pip, dip)"));
  EXPECT_THAT(model_error(replaced(kModel, "q_seg_imu: [1, 0, 0, 0], p_seg_imu_mm: [5, 10, 0]",
                                   "q_seg_imu: [1, 0, 0, 0]")),
              HasSubstr("fingers.index.segments.distal.p_seg_imu_mm: missing, expected a list of "
                        "3 numbers"));
  // The thumb's part names.
  const std::string thumb = replaced(kModel, "  index:", "  thumb:");
  EXPECT_THAT(model_error(thumb), HasSubstr("fingers.thumb.segments.metacarpal: missing"));
  EXPECT_THAT(model_error(thumb), HasSubstr("fingers.thumb.segments.medial: unknown key, "
                                            "expected one of: metacarpal, proximal, distal"));
  EXPECT_THAT(model_error(thumb), HasSubstr("fingers.thumb.joints.cmc: missing"));
}

TEST(ModelYamlErrors, UnknownFingerAndFormatAndSide) {
  EXPECT_THAT(model_error(replaced(kModel, "  index:", "  pinky:")),
              HasSubstr("model.yaml:7: fingers.pinky: unknown finger, expected thumb, index, "
                        "middle, ring or little"));
  EXPECT_EQ(model_error(replaced(kModel, "handkin-model/1", "handkin-model/2")),
            "model.yaml:1: format = handkin-model/2: expected handkin-model/1");
  EXPECT_THAT(model_error(replaced(kModel, "format: handkin-model/1\n", "")),
              HasSubstr("format: missing, expected a string"));
  EXPECT_THAT(model_error(replaced(kModel, "side: left", "side: both")),
              HasSubstr("model.yaml:2: side = both: expected left or right"));
}

TEST(ModelYamlErrors, EveryProblemIsListed) {
  std::string t = replaced(kModel, "side: left", "side: up");
  t = replaced(t, "distal: {next_centre_mm: [0, 20, 0]", "distal: {next_centre_mm: [0, 1, 0]");
  t = replaced(t, "      mcp: {q_neutral: [1, 0, 0, 0]}", "      mcp: {q_neutral: [2, 0, 0, 0]}");
  t += "extra: 1\n";
  try {
    parse_model(t, "model.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, HasSubstr("model.yaml: 4 problems:\n"));
    EXPECT_THAT(m, HasSubstr("\n  model.yaml:2: side = up"));
    EXPECT_THAT(m, HasSubstr("\n  model.yaml:12: fingers.index.segments.distal.next_centre_mm"));
    EXPECT_THAT(m, HasSubstr("\n  model.yaml:14: fingers.index.joints.mcp.q_neutral = [2, 0, 0, "
                             "0] (norm 2)"));
    EXPECT_THAT(m, HasSubstr("\n  model.yaml:17: extra: unknown key"));
    EXPECT_EQ(e.file(), "model.yaml");
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.key(), "side");
  }
}

TEST(ModelYamlErrors, InvalidYamlHasLine) {
  const std::string m =
      model_error("format: handkin-model/1\nside: left\nhand: {q_seg_imu: [1, 0\n");
  EXPECT_THAT(m, HasSubstr("model.yaml:"));
  EXPECT_THAT(m, HasSubstr("invalid YAML"));
  EXPECT_EQ(test::input_error_of([] { parse_model("", "empty.yaml"); }),
            "empty.yaml: empty document, expected a mapping of keys");
  EXPECT_THAT(test::input_error_of([] { parse_model("- 1\n- 2\n", "list.yaml"); }),
              HasSubstr("list.yaml:1: the document is [1, 2], expected a mapping"));
  EXPECT_THAT(test::input_error_of([] { parse_model("a: 1\na: 2\n", "dup.yaml"); }),
              HasSubstr("dup.yaml:2: a: duplicate key"));
}

TEST(ModelYamlErrors, MissingFile) {
  test::TempDir dir;
  EXPECT_THAT(test::input_error_of([&] { read_model(dir / "none.yaml"); }),
              HasSubstr("none.yaml: cannot open: No such file"));
}

TEST(ModelYamlErrors, AFileOverTheCapOrAnEndlessDeviceIsRefusedUnread) {
  // yaml-cpp holds ~250 bytes per byte of a list: a runaway file or /dev/zero would take all
  // memory. A file one byte over the cap is refused, one at the cap is read (and parsed).
  test::TempDir dir;
  const std::string pad = "\n# padding\n";
  std::string text = kModel + pad;
  text += std::string(kMaxYamlFileBytes - text.size(), ' ');
  test::write_text(dir / "at_cap.yaml", text);
  EXPECT_NO_THROW(read_model(dir / "at_cap.yaml"));
  test::write_text(dir / "over.yaml", text + " ");
  EXPECT_THAT(test::input_error_of([&] { read_model(dir / "over.yaml"); }),
              HasSubstr("over.yaml: larger than 4 MiB: expected a YAML file of at most that size"));
  if (std::filesystem::exists("/dev/zero")) {
    EXPECT_THAT(test::input_error_of([&] { read_model("/dev/zero"); }), HasSubstr("larger than"));
  }
}

TEST(ModelYamlErrors, OptionalBlocks) {
  EXPECT_THAT(
      model_error(kModel + "intrinsics:\n  index_medial:\n    mag_hard_iron_ut: [1, 2, 3]\n"),
      HasSubstr("model.yaml:19: intrinsics.index_medial.mag_hard_iron_ut = [1, 2, 3]: "
                "index_medial carries no magnetometer"));
  EXPECT_THAT(model_error(kModel + "intrinsics:\n  wrist:\n    gyr_bias_rad_s: [1, 2, 3]\n"),
              HasSubstr("intrinsics.wrist: unknown sensor, expected one of: hand, "
                        "thumb_metacarpal"));
  EXPECT_THAT(model_error(kModel + "intrinsics:\n  hand:\n    gyr_bias: [1, 2, 3]\n"),
              HasSubstr("intrinsics.hand.gyr_bias: unknown key, expected one of: "
                        "gyr_bias_rad_s, acc_bias_m_s2, gyr_scale_misalignment, "
                        "acc_scale_misalignment, mag_hard_iron_ut, mag_soft_iron"));
  EXPECT_THAT(model_error(kModel + "imu_noise:\n  gyroscope_noise_density: 1e-4\n"),
              HasSubstr("imu_noise.gyroscope_random_walk: missing, expected a number"));
  EXPECT_THAT(
      model_error(kModel + "imu_noise: {gyroscope_noise_density: -1, gyroscope_random_walk: 0, "
                           "accelerometer_noise_density: 0, accelerometer_random_walk: 0}\n"),
      HasSubstr("imu_noise.gyroscope_noise_density = -1: expected >= 0"));
  EXPECT_THAT(model_error(kModel + "uncertainty:\n  fingers:\n    ring: {root_centre_mm: [1, 1, "
                                   "1]}\n"),
              HasSubstr("uncertainty.fingers.ring: the model has no finger ring"));
  EXPECT_THAT(model_error(kModel + "uncertainty:\n  hand: {q_seg_imu_deg: [1, -1, 1]}\n"),
              HasSubstr("uncertainty.hand.q_seg_imu_deg = [1, -1, 1]: standard deviations must "
                        "be >= 0"));
  EXPECT_THAT(model_error(kModel + "fit:\n  method: functional\n  verdicts:\n    - {parameter: "
                                   "a, verdict: maybe}\n"),
              HasSubstr("fit.verdicts[0].verdict = maybe: expected identified, weak or "
                        "not_excited"));
  EXPECT_THAT(model_error(kModel + "intrinsics:\n  hand:\n    mag_soft_iron: [[1, 0], [0, 1]]\n"),
              HasSubstr("intrinsics.hand.mag_soft_iron = [[1, 0], [0, 1]]: expected a 3x3 matrix"));
  EXPECT_THAT(model_error(kModel + "intrinsics:\n  index_medial:\n    gyr_scale_misalignment: "
                                   "[[1, 0, 0], [0, 1, 0], [0, 0, -1]]\n"),
              HasSubstr("intrinsics.index_medial.gyr_scale_misalignment = [[1, 0, 0], [0, 1, 0], "
                        "[0, 0, -1]]: expected an invertible matrix with a positive determinant"));
  EXPECT_THAT(model_error(kModel + "intrinsics:\n  hand:\n    acc_scale_misalignment: "
                                   "[[1, 0, 0], [0, 1, 0]]\n"),
              HasSubstr("intrinsics.hand.acc_scale_misalignment = [[1, 0, 0], [0, 1, 0]]: "
                        "expected a 3x3 matrix"));
  // Intrinsics' standard deviations: strict keys, only for intrinsics the model carries.
  const std::string with_hard_iron =
      kModel + "intrinsics:\n  hand: {mag_hard_iron_ut: [1, 2, 3]}\n";
  EXPECT_THAT(model_error(with_hard_iron +
                          "uncertainty:\n  intrinsics:\n    hand: {mag_hard_iron: [1, 1, 1]}\n"),
              HasSubstr("uncertainty.intrinsics.hand.mag_hard_iron: unknown key, expected one of: "
                        "gyr_bias_rad_s, acc_bias_m_s2, mag_hard_iron_ut"));
  EXPECT_THAT(model_error(with_hard_iron +
                          "uncertainty:\n  intrinsics:\n    hand: {acc_bias_m_s2: [1, 1, 1]}\n"),
              HasSubstr("uncertainty.intrinsics.hand.acc_bias_m_s2 = [1, 1, 1]: the model has "
                        "no intrinsics.hand.acc_bias_m_s2"));
  EXPECT_THAT(model_error(with_hard_iron +
                          "uncertainty:\n  intrinsics:\n    wrist: {acc_bias_m_s2: [1, 1, 1]}\n"),
              HasSubstr("uncertainty.intrinsics.wrist: unknown sensor"));
  EXPECT_THAT(
      model_error(with_hard_iron +
                  "uncertainty:\n  intrinsics:\n    hand: {mag_hard_iron_ut: [1, -1, 1]}\n"),
      HasSubstr("uncertainty.intrinsics.hand.mag_hard_iron_ut = [1, -1, 1]: standard deviations "
                "must be >= 0"));
}

// --- recording.yaml ----------------------------------------------------------------------------

const std::string kMeta = R"(format: handkin-recording/1
side: left
protocol: calibration
subject: s01
gyr_range_dps: 2000
phases:
  - {label: flat, start_s: 0.0, end_s: 5.0}
)";

std::string meta_error(const std::string& text) {
  return test::input_error_of([&] { parse_recording_meta(text, "run1/recording.yaml"); });
}

TEST(RecordingMetaErrors, Rules) {
  EXPECT_NO_THROW(parse_recording_meta(kMeta, "r"));
  EXPECT_EQ(meta_error(replaced(kMeta, "handkin-recording/1", "handkin-model/1")),
            "run1/recording.yaml:1: format = handkin-model/1: expected handkin-recording/1");
  EXPECT_EQ(meta_error(replaced(kMeta, "side: left", "side: Left")),
            "run1/recording.yaml:2: side = Left: expected left or right");
  EXPECT_EQ(meta_error(replaced(kMeta, "end_s: 5.0", "end_s: -1")),
            "run1/recording.yaml:7: phases[0].end_s = -1: expected end_s >= start_s = 0");
  EXPECT_THAT(meta_error(replaced(kMeta, "gyr_range_dps: 2000", "gyr_range_dps: lots")),
              HasSubstr("run1/recording.yaml:5: gyr_range_dps = lots: expected a number"));
  // A full scale no MEMS chip has (every sample would read as clipped, or none could).
  for (const char* range : {"0", "-2000", "1e-300", "1e300"})
    EXPECT_THAT(
        meta_error(replaced(kMeta, "gyr_range_dps: 2000", std::string("gyr_range_dps: ") + range)),
        HasSubstr("expected a full-scale range in degrees per second, from 10 to 100000"))
        << range;
  EXPECT_NO_THROW(
      parse_recording_meta(replaced(kMeta, "gyr_range_dps: 2000", "gyr_range_dps: 125"), "r"));
  EXPECT_THAT(meta_error(kMeta + "sample_rate: 100\n"),
              HasSubstr("run1/recording.yaml:8: sample_rate: unknown key, expected one of: "
                        "format, side, protocol, subject, description, gyr_range_dps, "
                        "acc_range_g, phases"));
  EXPECT_THAT(meta_error(replaced(kMeta, "protocol: calibration\n", "")),
              HasSubstr("protocol: missing, expected a string"));
  EXPECT_THAT(meta_error(replaced(kMeta, "{label: flat, ", "{lable: flat, ")),
              HasSubstr("phases[0].label: missing"));
  EXPECT_THAT(meta_error(replaced(kMeta, "  - {label", "  - 3\n  - {label")),
              HasSubstr("phases[0] = 3: expected a mapping"));
}

// --- the helper itself ---------------------------------------------------------------------------

TEST(YamlDoc, TypedGettersAndUnknownKeys) {
  YamlDoc doc = YamlDoc::parse(
      "rate_hz: 200\nname: run\nflag: true\nn: 7\nv: [1, 2, 3]\nl: [1.5, 2]\nnames: [a, b]\n"
      "m: {x: 1}\nq: [0, 1, 0, 0]\nR: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n",
      "cfg.yaml");
  YamlMap root = doc.root();
  EXPECT_EQ(root.get<double>("rate_hz"), 200.0);
  EXPECT_EQ(root.get<std::string>("name"), "run");
  EXPECT_TRUE(root.get<bool>("flag"));
  EXPECT_EQ(root.get<int>("n"), 7);
  EXPECT_EQ(root.get<Vec3d>("v"), Vec3d(1, 2, 3));
  EXPECT_EQ(root.get<std::vector<double>>("l"), (std::vector<double>{1.5, 2}));
  EXPECT_EQ(root.get<std::vector<std::string>>("names"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(root.map("m").get<double>("x"), 1.0);
  EXPECT_EQ(root.get<Quatd>("q").x(), 1.0);
  EXPECT_EQ(root.get<Mat3d>("R"), Mat3d::Identity());
  EXPECT_FALSE(root.get_optional<double>("absent").has_value());
  EXPECT_TRUE(doc.ok());
  EXPECT_NO_THROW(doc.finish());
}

TEST(YamlDoc, CollectsAllProblems) {
  YamlDoc doc = YamlDoc::parse("a: x\nb: 1.5\nc: yes\nd: '3'\nzz: 1\n", "cfg.yaml");
  YamlMap root = doc.root();
  root.get<double>("a");
  root.get<int>("b");
  root.get<bool>("c");
  root.get<double>("d");
  root.get<double>("e");
  const double z = root.get<double>("zz");
  if (z < 2) root.problem("zz", "must be >= 2");
  EXPECT_FALSE(doc.ok());
  const std::string m = test::input_error_of([&] { doc.finish(); });
  EXPECT_THAT(m, HasSubstr("cfg.yaml: 6 problems:"));
  EXPECT_THAT(m, HasSubstr("cfg.yaml:1: a = x: expected a number"));
  EXPECT_THAT(m, HasSubstr("cfg.yaml:2: b = 1.5: expected an integer"));
  EXPECT_THAT(m, HasSubstr("cfg.yaml:3: c = yes: expected true or false"));
  EXPECT_THAT(m, HasSubstr("cfg.yaml:4: d = '3': expected a number, found a quoted string"));
  EXPECT_THAT(m, HasSubstr("cfg.yaml:1: e: missing, expected a number"));
  EXPECT_THAT(m, HasSubstr("cfg.yaml:5: zz = 1: must be >= 2"));
}

TEST(YamlDoc, QuotingForOutput) {
  EXPECT_EQ(yaml_quote("calibration"), "calibration");
  EXPECT_EQ(yaml_quote("runs/s01.a-b"), "runs/s01.a-b");
  EXPECT_EQ(yaml_quote("yes"), "\"yes\"");
  EXPECT_EQ(yaml_quote("12"), "\"12\"");
  EXPECT_EQ(yaml_quote(""), "\"\"");
  EXPECT_EQ(yaml_quote("a: b\n\"c\""), "\"a: b\\n\\\"c\\\"\"");
  EXPECT_EQ(yaml_number(1e-4), "1.0e-04");
  EXPECT_EQ(yaml_number(0.1), "0.1");
  EXPECT_EQ(yaml_quat(Quatd(-1, 0, 0, 0)), "[1, -0, -0, -0]");
  for (const std::string s : {"yes", "12", "", "a: b\n\"c\"", "tab\there", "x#y", "- z"}) {
    YamlDoc doc = YamlDoc::parse("k: " + yaml_quote(s) + "\n", "q");
    EXPECT_EQ(doc.root().get<std::string>("k"), s);
  }
}

}  // namespace
}  // namespace handkin::io

namespace handkin::io {
namespace {

TEST(ModelYamlErrors, AliasCyclesAndDeepNestingEndAsInputError) {
  EXPECT_THAT(test::input_error_of([] { parse_model("format: &a [*a, 1]\n", "cycle.yaml"); }),
              ::testing::HasSubstr("cycle.yaml:1: format = ["));
  EXPECT_THAT(test::input_error_of([] { parse_model("fingers: &f {index: *f}\n", "cycle2.yaml"); }),
              ::testing::HasSubstr("cycle2.yaml"));
  const std::string deep = std::string(5000, '[') + std::string(5000, ']');
  EXPECT_THAT(test::input_error_of([&] { parse_model("format: " + deep + "\n", "deep.yaml"); }),
              ::testing::HasSubstr("deep.yaml"));
}

}  // namespace
}  // namespace handkin::io
