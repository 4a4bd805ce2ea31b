#include "handkin/io/imu_csv.h"

#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "handkin/io/atomic_file.h"
#include "handkin/io/errors.h"
#include "text_input.h"

namespace handkin::io {

namespace {

constexpr int kNumImuColumns = 11;
constexpr std::array<const char*, kNumImuColumns> kImuColumns = {
    "timestamp_ns", "sensor", "gyr_x", "gyr_y", "gyr_z", "acc_x",
    "acc_y",        "acc_z",  "mag_x", "mag_y", "mag_z"};
constexpr const char* kImuHeader =
    "timestamp_ns,sensor,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z";

// Plausibility limits: a value beyond these is almost surely in another unit.
constexpr double kMaxGyrRadS = 100.0;          // 5730 deg/s; real gyroscopes clip at ~35 rad/s
constexpr double kMaxAccMs2 = 50.0 * 9.80665;  // 50 g
constexpr double kMaxMagUt = 5000.0;           // 5 mT; the earth field is ~50 uT
constexpr int kMaxDuplicateWarnings = 20;

std::string sensor_list() {
  std::string s;
  for (SensorId i = 0; i < kNumSensors; ++i) {
    if (i) s += ", ";
    s += sensor_name(i);
  }
  return s;
}

}  // namespace

struct ImuCsvReader::Impl {
  std::unique_ptr<detail::LineSource> src;
  std::array<int, kNumImuColumns> col{};  // header position of each required column
  std::size_t num_cols = 0;
  std::vector<std::string_view> cells;
  std::string prev_line;
  std::int64_t prev_line_no = 0;
  bool have_prev = false;
  std::int64_t last_t = 0;
  std::int64_t last_t_line = 0;
  std::array<std::int64_t, kNumSensors> sensor_last_t{};
  std::array<std::int64_t, kNumSensors> sensor_last_line{};
  std::int64_t row_line = 0;
  std::int64_t duplicates = 0;
  std::unique_ptr<detail::CsvRows> rows;
  bool finished = false;

  void read_header();
  bool next(ImuSample& s);
  [[noreturn]] void fail(const std::string& msg) const {
    throw_input_error(src->name(), src->line_number(), msg);
  }
  [[noreturn]] void bad_cell(int c, std::string_view cell, const std::string& expected) const {
    fail(std::string("column ") + kImuColumns[c] + ": found '" + detail::printable(cell) +
         "', expected " + expected);
  }
  void finish();
  bool read_channel(int first_col, int kind, SensorId sensor, Vec3d& v);
};

void ImuCsvReader::Impl::read_header() {
  std::string_view line;
  bool terminated = false;
  if (!src->next(line, terminated))
    throw_input_error(src->name(), 0,
                      std::string("empty file, expected the header line ") + kImuHeader);
  std::vector<std::string_view> names(256);
  const std::size_t n = detail::split_cells(line, names.data(), names.size());
  if (n > names.size())
    fail("header has " + std::to_string(n) +
         " columns, expected the 11 of SPEC section 3 (and "
         "at most 256 in all)");
  names.resize(n);
  col.fill(-1);
  std::vector<std::string> extra;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string_view name = detail::trim(names[i]);
    bool known = false;
    for (int c = 0; c < kNumImuColumns; ++c) {
      if (name == kImuColumns[c]) {
        if (col[c] >= 0) fail(std::string("column ") + kImuColumns[c] + " appears twice");
        col[c] = static_cast<int>(i);
        known = true;
      }
    }
    if (!known) {
      std::string quoted(1, '\'');
      quoted += detail::printable(name);
      quoted += '\'';
      extra.push_back(quoted);
    }
  }
  std::vector<std::string> missing;
  for (int c = 0; c < kNumImuColumns; ++c)
    if (col[c] < 0) missing.push_back(kImuColumns[c]);
  if (!missing.empty())
    fail("missing required column" + std::string(missing.size() > 1 ? "s " : " ") +
         detail::join(missing) + ": found header '" + detail::printable(line, 120) +
         "', expected " + kImuHeader + " (all eleven, even when a channel is never sampled)");
  if (!extra.empty())
    warn(src->name() + ":1: ignoring extra column" + (extra.size() > 1 ? "s " : " ") +
         detail::join(extra));
  num_cols = n;
  cells.resize(n);
  rows = std::make_unique<detail::CsvRows>(*src);
}

bool ImuCsvReader::Impl::read_channel(int first_col, int kind, SensorId sensor, Vec3d& v) {
  int empty = 0;
  for (int k = 0; k < 3; ++k)
    if (detail::trim(cells[col[first_col + k]]).empty()) ++empty;
  if (empty == 3) return false;
  if (empty != 0) {
    // Name the first empty cell and a filled one.
    int e = first_col, f = first_col;
    for (int k = 0; k < 3; ++k) {
      if (detail::trim(cells[col[first_col + k]]).empty())
        e = first_col + k;
      else
        f = first_col + k;
    }
    std::string group(kImuColumns[first_col], 3);
    fail(std::string("column ") + kImuColumns[e] + ": found an empty cell while " + kImuColumns[f] +
         " is '" + detail::printable(cells[col[f]]) + "', expected all three " + group +
         "_* cells filled or all three empty");
  }
  if (kind == 2 && !sensor_may_have_magnetometer(sensor))
    fail(std::string("column ") + kImuColumns[first_col] + ": found a magnetometer value on " +
         sensor_name(sensor) +
         ", expected empty mag_* cells (only hand and the *_distal segments carry a "
         "magnetometer)");
  for (int k = 0; k < 3; ++k) {
    const int c = first_col + k;
    const std::string_view cell = cells[col[c]];
    double x;
    if (!detail::parse_double(cell, x)) bad_cell(c, cell, "a finite number or an empty cell");
    const double a = std::abs(x);
    if (kind == 0 && a > kMaxGyrRadS)
      bad_cell(c, cell,
               "rad/s with |value| <= 100 (this looks like degrees per second; convert with "
               "pi/180)");
    if (kind == 1 && a > kMaxAccMs2)
      bad_cell(c, cell, "m/s^2 with |value| <= 490 (50 g; is it in another unit, e.g. mg?)");
    if (kind == 2 && a > kMaxMagUt)
      bad_cell(c, cell, "microtesla with |value| <= 5000 (is it in nT?)");
    v[k] = x;
  }
  return true;
}

void ImuCsvReader::Impl::finish() {
  if (finished) return;
  finished = true;
  if (duplicates > kMaxDuplicateWarnings)
    warn(src->name() + ": " + std::to_string(duplicates) +
         " exact duplicate rows dropped in total (the first " +
         std::to_string(kMaxDuplicateWarnings) + " were named above)");
  if (rows) rows->finish();
}

bool ImuCsvReader::Impl::next(ImuSample& s) {
  if (finished) return false;
  std::string_view line;
  while (true) {
    if (!rows->next(cells.data(), num_cols, line)) {
      finish();
      return false;
    }
    if (have_prev && line == prev_line) {
      ++duplicates;
      if (duplicates <= kMaxDuplicateWarnings)
        warn(src->name() + ":" + std::to_string(src->line_number()) +
             ": dropped an exact duplicate of line " + std::to_string(prev_line_no));
      continue;
    }
    break;
  }
  const std::int64_t line_no = src->line_number();

  const std::string_view tcell = cells[col[0]];
  std::int64_t t;
  if (!detail::parse_int64(tcell, t)) bad_cell(0, tcell, "an integer number of nanoseconds");
  if (t > kMaxAbsTimestampNs || t < -kMaxAbsTimestampNs)
    bad_cell(0, tcell,
             "a time within +-" + std::to_string(kMaxAbsTimestampNs) +
                 " ns (146 years either side of the clock's zero, so that time differences fit "
                 "in int64)");
  const std::string_view scell = detail::trim(cells[col[1]]);
  const std::optional<SensorId> sensor = parse_sensor_name(scell);
  if (!sensor) bad_cell(1, scell, "a sensor name (" + sensor_list() + ")");
  if (have_prev && t < last_t)
    fail("column timestamp_ns: found " + std::to_string(t) +
         ", expected >= " + std::to_string(last_t) + " (line " + std::to_string(last_t_line) +
         "): time goes backwards");
  if (sensor_last_line[*sensor] > 0 && sensor_last_t[*sensor] == t)
    fail("column timestamp_ns: found " + std::to_string(t) + " for sensor " + sensor_name(*sensor) +
         " again (also on line " + std::to_string(sensor_last_line[*sensor]) +
         "), expected one row per sensor per sampling instant");

  s.t_ns = t;
  s.sensor = *sensor;
  s.has_gyr = read_channel(2, 0, *sensor, s.gyr_rad_s);
  s.has_acc = read_channel(5, 1, *sensor, s.acc_m_s2);
  s.has_mag = read_channel(8, 2, *sensor, s.mag_ut);
  if (!s.has_gyr) s.gyr_rad_s.setZero();
  if (!s.has_acc) s.acc_m_s2.setZero();
  if (!s.has_mag) s.mag_ut.setZero();
  if (!s.has_gyr && !s.has_acc && !s.has_mag)
    fail("all channel cells are empty, expected at least one of gyr_*, acc_*, mag_* filled");

  prev_line.assign(line.data(), line.size());
  prev_line_no = line_no;
  have_prev = true;
  last_t = t;
  last_t_line = line_no;
  sensor_last_t[*sensor] = t;
  sensor_last_line[*sensor] = line_no;
  row_line = line_no;
  return true;
}

ImuCsvReader::ImuCsvReader(const std::filesystem::path& file) : impl_(std::make_unique<Impl>()) {
  impl_->src = std::make_unique<detail::LineSource>(file);
  impl_->read_header();
}

ImuCsvReader::ImuCsvReader(std::istream& in, std::string name) : impl_(std::make_unique<Impl>()) {
  impl_->src = std::make_unique<detail::LineSource>(in, std::move(name));
  impl_->read_header();
}

ImuCsvReader::~ImuCsvReader() = default;

bool ImuCsvReader::next(ImuSample& sample) { return impl_->next(sample); }
std::int64_t ImuCsvReader::line() const { return impl_->row_line; }
const std::string& ImuCsvReader::name() const { return impl_->src->name(); }

// ---------------------------------------------------------------------------------------------

struct ImuCsvWriter::Impl {
  std::unique_ptr<AtomicOutputFile> file;
  std::ostream* out = nullptr;
  std::array<char, 512> buf{};
  std::array<std::string, kNumSensors> names;
  void header() {
    for (SensorId i = 0; i < kNumSensors; ++i) names[i] = sensor_name(i);
    *out << kImuHeader << '\n';
  }
};

ImuCsvWriter::ImuCsvWriter(const std::filesystem::path& file) : impl_(std::make_unique<Impl>()) {
  impl_->file = std::make_unique<AtomicOutputFile>(file, detail::ends_with_gz(file));
  impl_->out = &impl_->file->stream();
  impl_->header();
}

ImuCsvWriter::ImuCsvWriter(std::ostream& out) : impl_(std::make_unique<Impl>()) {
  impl_->out = &out;
  impl_->header();
}

ImuCsvWriter::~ImuCsvWriter() = default;

void ImuCsvWriter::write(const ImuSample& s) {
  if (s.sensor < 0 || s.sensor >= kNumSensors)
    throw std::invalid_argument("ImuCsvWriter: sensor id " + std::to_string(s.sensor) +
                                " out of range");
  char* p = impl_->buf.data();
  char* const e = p + impl_->buf.size();
  p = detail::format_int64(p, e, s.t_ns);
  *p++ = ',';
  const std::string& name = impl_->names[s.sensor];
  for (char c : name) *p++ = c;
  auto channel = [&](bool has, const Vec3d& v, const char* what) {
    for (int k = 0; k < 3; ++k) {
      *p++ = ',';
      if (!has) continue;
      if (!std::isfinite(v[k]))
        throw std::invalid_argument(std::string("ImuCsvWriter: non-finite ") + what +
                                    " value for " + name + " at t_ns " + std::to_string(s.t_ns));
      p = detail::format_double(p, e, v[k]);
    }
  };
  channel(s.has_gyr, s.gyr_rad_s, "gyroscope");
  channel(s.has_acc, s.acc_m_s2, "accelerometer");
  channel(s.has_mag, s.mag_ut, "magnetometer");
  *p++ = '\n';
  impl_->out->write(impl_->buf.data(), p - impl_->buf.data());
}

void ImuCsvWriter::flush() { impl_->out->flush(); }

void ImuCsvWriter::commit() {
  impl_->out->flush();
  if (impl_->file) impl_->file->commit();
}

}  // namespace handkin::io
