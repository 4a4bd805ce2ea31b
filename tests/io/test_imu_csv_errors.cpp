// Bad imu.csv input: every kind gives one InputError naming the file, the line, the column, what
// was found and what was expected; the tolerated irregularities give a warning naming the line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <sstream>

#include "handkin/io/imu_csv.h"
#include "io_test_util.h"

namespace handkin::io {
namespace {

using ::testing::HasSubstr;

const std::string kHeader =
    "timestamp_ns,sensor,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z\n";
const std::string kRow1 = "1000000000,hand,0.01,0.02,0.03,0.1,0.2,9.8,20,0,-40\n";
const std::string kRow2 = "1005000000,index_proximal,0.01,0.02,0.03,,,,,,\n";

/// Reads all of `text`; returns the samples read.
std::vector<ImuSample> read_all(const std::string& text, const std::string& name = "run1/imu.csv") {
  std::istringstream in(text);
  ImuCsvReader r(in, name);
  std::vector<ImuSample> out;
  ImuSample s;
  while (r.next(s)) out.push_back(s);
  return out;
}

std::string error_of(const std::string& text) {
  return test::input_error_of([&] { read_all(text); });
}

TEST(ImuCsvErrors, GoodInputHasNoWarnings) {
  test::WarningCapture w;
  const auto s = read_all(kHeader + kRow1 + kRow2);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_TRUE(s[0].has_gyr && s[0].has_acc && s[0].has_mag);
  EXPECT_TRUE(s[1].has_gyr && !s[1].has_acc && !s[1].has_mag);
  EXPECT_EQ(s[0].mag_ut, Vec3d(20, 0, -40));
  EXPECT_TRUE(w.warnings().empty()) << w.all();
}

TEST(ImuCsvErrors, EmptyFile) {
  const std::string m = error_of("");
  EXPECT_THAT(m, HasSubstr("run1/imu.csv: empty file"));
  EXPECT_THAT(m, HasSubstr("expected the header line timestamp_ns,sensor,gyr_x"));
}

TEST(ImuCsvErrors, HeaderOnlyIsZeroRows) { EXPECT_TRUE(read_all(kHeader).empty()); }

TEST(ImuCsvErrors, MissingRequiredColumn) {
  const std::string m =
      error_of("timestamp_ns,sensor,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z\n1,hand,0,0,0,0,0,9.8\n");
  EXPECT_THAT(m, HasSubstr("run1/imu.csv:1: missing required columns mag_x, mag_y, mag_z"));
  EXPECT_THAT(m, HasSubstr("found header 'timestamp_ns,sensor,gyr_x"));
  EXPECT_THAT(m, HasSubstr("all eleven"));
}

TEST(ImuCsvErrors, NoHeaderAtAll) {
  const std::string m = error_of(kRow1 + kRow2);
  EXPECT_THAT(m, HasSubstr("run1/imu.csv:1: missing required columns timestamp_ns, sensor"));
}

TEST(ImuCsvErrors, DuplicateColumn) {
  EXPECT_THAT(error_of("timestamp_ns,sensor,gyr_x,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,"
                       "mag_y,mag_z\n"),
              HasSubstr("run1/imu.csv:1: column gyr_x appears twice"));
}

TEST(ImuCsvErrors, ExtraColumnsIgnoredWithOneWarningAndColumnsMatchedByName) {
  test::WarningCapture w;
  const auto s = read_all(
      "temp_c,sensor,timestamp_ns,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z,mag_x,mag_y,mag_z,note\n"
      "25.5,hand,7,1,2,3,0.1,0.2,0.3,,,,hello\n"
      "25.6,hand,8,1,2,3,0.1,0.2,0.4,,,,world\n");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].t_ns, 7);
  EXPECT_EQ(s[0].acc_m_s2, Vec3d(1, 2, 3));
  EXPECT_EQ(s[1].gyr_rad_s, Vec3d(0.1, 0.2, 0.4));
  ASSERT_EQ(w.warnings().size(), 1u) << w.all();
  EXPECT_THAT(w.warnings()[0], HasSubstr("run1/imu.csv:1: ignoring extra columns 'temp_c', "
                                         "'note'"));
}

TEST(ImuCsvErrors, NonNumericCell) {
  const std::string m = error_of(kHeader + kRow1 + "1005000000,hand,abc,0,0,,,,,,\n");
  EXPECT_EQ(m,
            "run1/imu.csv:3: column gyr_x: found 'abc', expected a finite number or an "
            "empty cell");
}

TEST(ImuCsvErrors, NaNAndInfCells) {
  EXPECT_THAT(error_of(kHeader + "1,hand,nan,0,0,,,,,,\n"),
              HasSubstr("run1/imu.csv:2: column gyr_x: found 'nan', expected a finite number"));
  EXPECT_THAT(error_of(kHeader + "1,hand,,,,0,inf,0,,,\n"),
              HasSubstr("run1/imu.csv:2: column acc_y: found 'inf', expected a finite number"));
  EXPECT_THAT(error_of(kHeader + "1,hand,,,,0,0,0,1,2,-Infinity\n"),
              HasSubstr("column mag_z: found '-Infinity'"));
}

TEST(ImuCsvErrors, BadTimestamp) {
  EXPECT_THAT(error_of(kHeader + "1.5e9,hand,0,0,0,,,,,,\n"),
              HasSubstr("run1/imu.csv:2: column timestamp_ns: found '1.5e9', expected an integer "
                        "number of nanoseconds"));
  EXPECT_THAT(error_of(kHeader + ",hand,0,0,0,,,,,,\n"),
              HasSubstr("column timestamp_ns: found '', expected an integer"));
  // INT64_MIN then a usual time: their difference overflowed int64 (an all-invalid run).
  EXPECT_THAT(error_of(kHeader + "-9223372036854775808,hand,0,0,0,,,,,,\n"),
              HasSubstr("run1/imu.csv:2: column timestamp_ns: found '-9223372036854775808', "
                        "expected a time within +-4611686018427387904 ns"));
  EXPECT_THAT(error_of(kHeader + "4611686018427387905,hand,0,0,0,,,,,,\n"),
              HasSubstr("found '4611686018427387905', expected a time within"));
}

TEST(ImuCsvErrors, PartiallyFilledChannel) {
  const std::string m = error_of(kHeader + "1,hand,0.1,,0.3,,,,,,\n");
  EXPECT_THAT(m, HasSubstr("run1/imu.csv:2: column gyr_y: found an empty cell while gyr_"));
  EXPECT_THAT(m, HasSubstr("expected all three gyr_* cells filled or all three empty"));
}

TEST(ImuCsvErrors, RowWithoutAnyChannel) {
  EXPECT_THAT(error_of(kHeader + "1,hand,,,,,,,,,\n"),
              HasSubstr("run1/imu.csv:2: all channel cells are empty, expected at least one"));
}

TEST(ImuCsvErrors, TimeGoingBackwards) {
  const std::string m = error_of(kHeader + kRow1 + kRow2 + "1004999999,index_medial,0,0,0,,,,,,\n");
  EXPECT_EQ(m,
            "run1/imu.csv:4: column timestamp_ns: found 1004999999, expected >= 1005000000 "
            "(line 3): time goes backwards");
}

TEST(ImuCsvErrors, SameSensorTwiceAtOneInstant) {
  EXPECT_THAT(error_of(kHeader + kRow1 + "1000000000,hand,0.5,0.02,0.03,,,,,,\n"),
              HasSubstr("run1/imu.csv:3: column timestamp_ns: found 1000000000 for sensor hand "
                        "again (also on line 2)"));
}

TEST(ImuCsvErrors, UnknownSensor) {
  const std::string m = error_of(kHeader + "1,pinky_distal,0,0,0,,,,,,\n");
  EXPECT_THAT(m, HasSubstr("run1/imu.csv:2: column sensor: found 'pinky_distal', expected a "
                           "sensor name (hand, thumb_metacarpal,"));
  EXPECT_THAT(m, HasSubstr("little_distal)"));
}

TEST(ImuCsvErrors, MagnetometerOnASegmentWithoutOne) {
  EXPECT_TRUE(read_all(kHeader + "1,index_distal,,,,,,,1,2,3\n")[0].has_mag);
  const std::string m = error_of(kHeader + "1,index_medial,,,,,,,1,2,3\n");
  EXPECT_THAT(m, HasSubstr("run1/imu.csv:2: column mag_x: found a magnetometer value on "
                           "index_medial, expected empty mag_* cells"));
}

TEST(ImuCsvErrors, WrongNumberOfCells) {
  EXPECT_EQ(error_of(kHeader + "1,hand,0,0,0,,,,,\n" + kRow2),
            "run1/imu.csv:2: found 10 cells, expected 11 (one per header column)");
  EXPECT_THAT(error_of(kHeader + "1,hand,0,0,0,,,,,,,\n"),
              HasSubstr("found 12 cells, expected 11"));
  // Too many cells on an unterminated last line is an error too (not a truncation).
  EXPECT_THAT(error_of(kHeader + "1,hand,0,0,0,,,,,,,"), HasSubstr(":2: found 12 cells"));
}

TEST(ImuCsvErrors, AbsurdMagnitudesNameTheUnit) {
  EXPECT_THAT(error_of(kHeader + "1,hand,180.5,0,0,,,,,,\n"),
              HasSubstr("run1/imu.csv:2: column gyr_x: found '180.5', expected rad/s with |value| "
                        "<= 100 (this looks like degrees per second"));
  EXPECT_THAT(error_of(kHeader + "1,hand,,,,0,0,9810,,,\n"),
              HasSubstr("column acc_z: found '9810', expected m/s^2 with |value| <= 490 (50 g"));
  EXPECT_THAT(error_of(kHeader + "1,hand,,,,,,,20000,0,-40000\n"),
              HasSubstr("column mag_x: found '20000', expected microtesla"));
  // Just inside the limits is accepted.
  EXPECT_EQ(read_all(kHeader + "1,hand,-99.9,0,0,0,0,-490,,,\n").size(), 1u);
}

TEST(ImuCsvErrors, BinaryGarbage) {
  std::string garbage;
  for (int i = 0; i < 300; ++i) garbage += static_cast<char>((i * 73 + 11) % 256);
  const std::string m = error_of(garbage);
  EXPECT_THAT(m, HasSubstr("run1/imu.csv:"));
  EXPECT_THAT(m, HasSubstr("missing required columns timestamp_ns"));
  EXPECT_THAT(m, HasSubstr("\\x"));  // unprintable bytes are escaped in the message
  EXPECT_EQ(m.find('\n'), std::string::npos);
}

TEST(ImuCsvErrors, GarbageAfterAGoodHeader) {
  std::string garbage = kHeader + kRow1;
  for (int i = 0; i < 200; ++i) garbage += static_cast<char>((i * 37 + 5) % 256);
  EXPECT_THAT(error_of(garbage), HasSubstr("run1/imu.csv:3: "));
}

TEST(ImuCsvErrors, TruncatedLastRowDroppedWithWarning) {
  test::WarningCapture w;
  const auto s = read_all(kHeader + kRow1 + kRow2 + "1010000000,hand,0.01,0.0");
  EXPECT_EQ(s.size(), 2u);
  ASSERT_EQ(w.warnings().size(), 1u) << w.all();
  EXPECT_THAT(w.warnings()[0], HasSubstr("run1/imu.csv:4: dropped the last line: it has 4 of 11 "
                                         "cells and no line end"));
}

TEST(ImuCsvErrors, CompleteLastRowWithoutNewlineIsKept) {
  test::WarningCapture w;
  std::string text = kHeader + kRow1 + kRow2;
  text.pop_back();
  EXPECT_EQ(read_all(text).size(), 2u);
  EXPECT_TRUE(w.warnings().empty()) << w.all();
}

TEST(ImuCsvErrors, ShortRowInTheMiddleIsAnError) {
  EXPECT_THAT(error_of(kHeader + "1,hand,0.01\n" + kRow2), HasSubstr(":2: found 3 cells"));
}

TEST(ImuCsvErrors, ExactDuplicateRowsDroppedWithWarning) {
  test::WarningCapture w;
  const auto s = read_all(kHeader + kRow1 + kRow1 + kRow2 + kRow2 + kRow2);
  EXPECT_EQ(s.size(), 2u);
  ASSERT_EQ(w.warnings().size(), 3u) << w.all();
  EXPECT_THAT(w.warnings()[0], HasSubstr("run1/imu.csv:3: dropped an exact duplicate of line 2"));
  EXPECT_THAT(w.warnings()[1], HasSubstr("run1/imu.csv:5: dropped an exact duplicate of line 4"));
  EXPECT_THAT(w.warnings()[2], HasSubstr("run1/imu.csv:6: dropped an exact duplicate of line 4"));
}

TEST(ImuCsvErrors, ManyDuplicatesAreCountedAtTheEnd) {
  test::WarningCapture w;
  std::string text = kHeader;
  for (int i = 0; i < 50; ++i) text += kRow1;
  EXPECT_EQ(read_all(text).size(), 1u);
  ASSERT_EQ(w.warnings().size(), 21u);
  EXPECT_THAT(w.warnings().back(), HasSubstr("49 exact duplicate rows dropped in total"));
}

TEST(ImuCsvErrors, BomAndCrlfAccepted) {
  test::WarningCapture w;
  std::string text = "\xEF\xBB\xBF" + kHeader + kRow1 + kRow2;
  std::string crlf;
  for (char c : text) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const auto s = read_all(crlf);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].mag_ut.z(), -40.0);
  EXPECT_TRUE(w.warnings().empty()) << w.all();
}

TEST(ImuCsvErrors, BlankLines) {
  {
    test::WarningCapture w;
    EXPECT_EQ(read_all(kHeader + kRow1 + "\n\n").size(), 1u);
    ASSERT_EQ(w.warnings().size(), 1u);
    EXPECT_THAT(w.warnings()[0], HasSubstr("run1/imu.csv:3: ignoring 2 empty line(s) at the end"));
  }
  EXPECT_THAT(error_of(kHeader + kRow1 + "\n" + kRow2),
              HasSubstr("run1/imu.csv:3: found an empty line, expected a row of 11 cells"));
}

TEST(ImuCsvErrors, MissingFileAndFolder) {
  test::TempDir dir;
  EXPECT_THAT(test::input_error_of([&] { ImuCsvReader r(dir / "imu.csv"); }),
              HasSubstr("imu.csv: cannot open: No such file"));
  EXPECT_THAT(test::input_error_of([&] { ImuCsvReader r(dir.path()); }),
              HasSubstr("is a folder, expected a file"));
}

TEST(ImuCsvErrors, NotGzipAndCorruptGzip) {
  test::TempDir dir;
  test::write_text(dir / "plain.csv.gz", kHeader + kRow1);
  EXPECT_THAT(test::input_error_of([&] { ImuCsvReader r(dir / "plain.csv.gz"); }),
              HasSubstr("plain.csv.gz: not a gzip file: found bytes 74 69, expected the gzip "
                        "signature 1f 8b"));

  // A valid gzip stream of many rows, then damaged in the middle, then cut short.
  std::string text = kHeader;
  for (int i = 0; i < 20000; ++i)
    text += std::to_string(1000 + i) + ",hand,0.01,0.02," + std::to_string(i % 97) + ",,,,,,\n";
  std::string gz(compressBound(text.size()) + 64, '\0');
  {
    z_stream zs{};
    deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
    zs.next_in = reinterpret_cast<Bytef*>(text.data());
    zs.avail_in = static_cast<uInt>(text.size());
    zs.next_out = reinterpret_cast<Bytef*>(gz.data());
    zs.avail_out = static_cast<uInt>(gz.size());
    ASSERT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
    gz.resize(zs.total_out);
    deflateEnd(&zs);
  }
  test::write_text(dir / "good.csv.gz", gz);
  {
    ImuCsvReader r(dir / "good.csv.gz");
    ImuSample s;
    int n = 0;
    while (r.next(s)) ++n;
    EXPECT_EQ(n, 20000);
  }
  std::string corrupt = gz;
  for (std::size_t i = corrupt.size() / 2; i < corrupt.size() / 2 + 64; ++i) corrupt[i] ^= 0x5a;
  test::write_text(dir / "corrupt.csv.gz", corrupt);
  const std::string m1 = test::input_error_of([&] {
    ImuCsvReader r(dir / "corrupt.csv.gz");
    ImuSample s;
    while (r.next(s)) {
    }
  });
  EXPECT_THAT(m1, HasSubstr("corrupt.csv.gz:"));
  // Either zlib notices the damage, or a damaged row fails to parse: never silence.
  EXPECT_FALSE(m1.empty());

  test::write_text(dir / "cut.csv.gz", gz.substr(0, gz.size() * 2 / 3));
  const std::string m2 = test::input_error_of([&] {
    ImuCsvReader r(dir / "cut.csv.gz");
    ImuSample s;
    while (r.next(s)) {
    }
  });
  EXPECT_THAT(m2, HasSubstr("cut.csv.gz:"));
  EXPECT_THAT(m2, HasSubstr("corrupt or truncated gzip data"));
}

}  // namespace
}  // namespace handkin::io
