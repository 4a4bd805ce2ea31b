// handkin check PATH... — validate recording folders and hand model files (an aid, not in SPEC
// §6). A folder is checked as a recording (SPEC §3): recording.yaml, every row of imu.csv[.gz],
// reference.csv[.gz] and truth.yaml when present. A .yaml file is checked as a hand model
// (SPEC §4), or as recording metadata when it is named recording.yaml; imu.csv[.gz] and other
// .csv[.gz] files are checked as an IMU stream or a table. One summary line per valid input on
// stdout; for an invalid input the one error message on stderr; exit 0 when all are valid, 2
// otherwise.
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "handkin/io/errors.h"
#include "handkin/io/imu_csv.h"
#include "handkin/io/model_yaml.h"
#include "handkin/io/recording.h"
#include "handkin/io/table_csv.h"

namespace handkin::apps {

namespace {

namespace fs = std::filesystem;

struct ChannelStats {
  std::int64_t count = 0;
  std::int64_t first_t = 0;
  std::int64_t last_t = 0;
  void add(std::int64_t t) {
    if (count == 0) first_t = t;
    last_t = t;
    ++count;
  }
  /// Mean rate in Hz (0 with fewer than two samples).
  double rate_hz() const {
    return count > 1 && last_t > first_t ? (count - 1) * 1e9 / double(last_t - first_t) : 0.0;
  }
};

struct ImuStats {
  std::int64_t rows = 0;
  std::int64_t first_t = 0;
  std::int64_t last_t = 0;
  std::array<std::array<ChannelStats, 3>, kNumSensors> ch{};  // gyr, acc, mag per sensor
};

ImuStats scan_imu(io::ImuCsvReader& reader) {
  ImuStats st;
  ImuSample s;
  while (reader.next(s)) {
    if (st.rows == 0) st.first_t = s.t_ns;
    st.last_t = s.t_ns;
    ++st.rows;
    if (s.has_gyr) st.ch[s.sensor][0].add(s.t_ns);
    if (s.has_acc) st.ch[s.sensor][1].add(s.t_ns);
    if (s.has_mag) st.ch[s.sensor][2].add(s.t_ns);
  }
  return st;
}

double duration_s(const ImuStats& st) { return (st.last_t - st.first_t) * 1e-9; }

std::string describe_imu(const ImuStats& st) {
  int sensors = 0;
  std::string per_sensor;
  for (SensorId i = 0; i < kNumSensors; ++i) {
    const auto& c = st.ch[i];
    if (c[0].count + c[1].count + c[2].count == 0) continue;
    ++sensors;
    per_sensor += fmt::format("; {}:", sensor_name(i));
    const char* names[3] = {"gyr", "acc", "mag"};
    bool first = true;
    for (int k = 0; k < 3; ++k) {
      if (c[k].count == 0) continue;
      per_sensor += fmt::format("{} {} {} @ {:.1f} Hz", first ? "" : ",", names[k], c[k].count,
                                c[k].rate_hz());
      first = false;
    }
  }
  return fmt::format("{} sensor{}, {} rows, {:.3f} s{}", sensors, sensors == 1 ? "" : "s", st.rows,
                     duration_s(st), per_sensor);
}

/// A sampling rate no IMU has (over 20 kHz, or under 1 Hz) means timestamps in another unit than
/// SPEC §2's nanoseconds (µs or ms read as ns give 200 kHz or 200 MHz for a 200 Hz gyroscope):
/// one warning naming the fastest or slowest channel.
void warn_implausible_rates(const std::string& file, const ImuStats& st) {
  constexpr double kMaxHz = 20000.0, kMinHz = 1.0;
  const char* names[3] = {"gyr", "acc", "mag"};
  for (SensorId i = 0; i < kNumSensors; ++i)
    for (int k = 0; k < 3; ++k) {
      const ChannelStats& c = st.ch[i][k];
      if (c.count < 10) continue;
      const double hz = c.rate_hz();
      if (hz > kMaxHz || (hz > 0.0 && hz < kMinHz)) {
        io::warn(fmt::format(
            "{}: sensor {} {} at {:.1f} Hz: expected timestamp_ns in nanoseconds (SPEC §2), "
            "which give an IMU's rate of 1 Hz to 20 kHz; {}",
            file, sensor_name(i), names[k], hz,
            hz > kMaxHz ? "these look like microseconds or milliseconds"
                        : "these look like a coarser unit or a clock that stalls"));
        return;
      }
    }
}

std::string check_table(const fs::path& file) {
  io::TableCsvReader reader(file);
  std::int64_t rows = 0, first_t = 0, last_t = 0;
  std::int64_t t;
  std::vector<double> v;
  while (reader.next(t, v)) {
    if (rows == 0) first_t = t;
    last_t = t;
    ++rows;
  }
  int known = 0;
  for (const std::string& c : reader.columns()) known += io::is_reference_column(c) ? 1 : 0;
  return fmt::format("{} rows x {} columns ({} of SPEC section 3), {:.3f} s", rows,
                     reader.columns().size(), known, (last_t - first_t) * 1e-9);
}

std::string count_fingers(const HandModel& m) {
  std::string fingers;
  for (Finger f : kAllFingers)
    if (m.has_finger(f)) fingers += (fingers.empty() ? "" : ",") + std::string(finger_name(f));
  return fingers.empty() ? "hand only" : "fingers " + fingers;
}

std::string check_model(const fs::path& file) {
  const HandModel m = io::read_model(file);
  std::string extra;
  if (!m.intrinsics.empty()) extra += fmt::format(", intrinsics for {} IMUs", m.intrinsics.size());
  if (m.imu_noise) extra += ", imu_noise";
  if (m.uncertainty) extra += ", uncertainty";
  if (m.fit) extra += ", fit";
  return fmt::format("valid hand model ({}, {}{})", side_name(m.side), count_fingers(m), extra);
}

std::string check_recording(const fs::path& dir) {
  const io::RecordingFiles files = io::find_recording(dir);
  const io::RecordingMeta meta = io::read_recording_meta(files.recording_yaml);
  io::ImuCsvReader reader(files.imu);
  const ImuStats st = scan_imu(reader);
  if (st.rows == 0)
    io::throw_input_error(files.imu.string(), 0, "no samples, expected at least one row");
  warn_implausible_rates(files.imu.string(), st);
  const double dur = duration_s(st);
  for (const io::Phase& p : meta.phases)
    if (p.start_s > dur + 1.0)
      io::warn(fmt::format("{}: phase '{}' starts at {} s, after the last sample ({:.3f} s)",
                           files.recording_yaml.string(), p.label, p.start_s, dur));
  std::string line =
      fmt::format("valid recording ({}, {}, {} phase{}): {}", meta.protocol, side_name(meta.side),
                  meta.phases.size(), meta.phases.size() == 1 ? "" : "s", describe_imu(st));
  if (files.reference)
    line += fmt::format("; {}: {}", files.reference->filename().string(),
                        check_table(*files.reference));
  if (files.truth) {
    const HandModel truth = io::read_model(*files.truth);
    line += fmt::format("; truth.yaml: {}", count_fingers(truth));
  }
  return line;
}

std::string check_path(const fs::path& p) {
  std::error_code ec;
  if (fs::is_directory(p, ec)) return check_recording(p);
  if (!fs::exists(p, ec))
    io::throw_input_error(p.string(), 0,
                          "no such file or folder, expected a recording folder or a model .yaml");
  const std::string name = p.filename().string();
  auto ends = [&](const std::string& suffix) {
    return name.size() >= suffix.size() &&
           name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (name == "recording.yaml") {
    const io::RecordingMeta m = io::read_recording_meta(p);
    return fmt::format("valid recording metadata ({}, {}, {} phases)", m.protocol,
                       side_name(m.side), m.phases.size());
  }
  if (ends(".yaml") || ends(".yml")) return check_model(p);
  if (name == "imu.csv" || name == "imu.csv.gz") {
    io::ImuCsvReader reader(p);
    const ImuStats st = scan_imu(reader);
    warn_implausible_rates(p.string(), st);
    return "valid IMU stream: " + describe_imu(st);
  }
  if (ends(".csv") || ends(".csv.gz")) return "valid table: " + check_table(p);
  io::throw_input_error(p.string(), 0,
                        "unknown kind of input, expected a recording folder, a .yaml model, "
                        "imu.csv[.gz] or a .csv[.gz] table");
}

}  // namespace

Action add_check_command(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "check",
      "Validate recording folders (recording.yaml, all of imu.csv, reference.csv and truth.yaml "
      "when present) and hand model .yaml files; print one summary line per input. Exit 0 when "
      "all are valid, 2 otherwise.");
  auto paths = std::make_shared<std::vector<std::string>>();
  cmd->add_option("PATH", *paths, "recording folder, model .yaml, imu.csv[.gz] or table .csv")
      ->required();
  return [paths] {
    int status = 0;
    for (const std::string& p : *paths) {
      try {
        const std::string summary = check_path(p);
        std::cout << p << ": " << summary << std::endl;
      } catch (const io::InputError& e) {
        std::cerr << "handkin: error: " << e.what() << std::endl;
        status = 2;
      }
    }
    return status;
  };
}

}  // namespace handkin::apps
