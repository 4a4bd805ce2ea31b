#include "handkin/io/recording.h"

#include <cmath>
#include <sstream>

#include "handkin/io/atomic_file.h"
#include "handkin/io/errors.h"
#include "handkin/io/yaml_util.h"

namespace handkin::io {

namespace {

constexpr const char* kRecordingFormat = "handkin-recording/1";

RecordingMeta parse_meta_unguarded(const std::string& yaml_text, const std::string& name) {
  YamlDoc doc = YamlDoc::parse(yaml_text, name);
  YamlMap root = doc.root();
  RecordingMeta meta;
  const std::string format = root.get<std::string>("format");
  if (root.node("format").IsScalar() && format != kRecordingFormat)
    root.problem("format", std::string("expected ") + kRecordingFormat);
  meta.format = kRecordingFormat;
  const std::string side = root.get<std::string>("side");
  if (root.node("side").IsScalar()) {
    if (auto s = parse_side(side))
      meta.side = *s;
    else
      root.problem("side", "expected left or right");
  }
  meta.protocol = root.get<std::string>("protocol");
  if (root.node("protocol").IsScalar() && meta.protocol.empty())
    root.problem("protocol", "expected a non-empty label");
  meta.subject = root.get_optional<std::string>("subject").value_or("");
  meta.description = root.get_optional<std::string>("description").value_or("");
  meta.gyr_range_dps = root.get_optional<double>("gyr_range_dps");
  // Full scales of MEMS gyroscopes run from 125 to a few thousand deg/s, of accelerometers from
  // 2 to 400 g: far outside, every sample would read as clipped (or none could be).
  if (meta.gyr_range_dps && !(*meta.gyr_range_dps >= 10.0 && *meta.gyr_range_dps <= 1e5))
    root.problem("gyr_range_dps",
                 "expected a full-scale range in degrees per second, from 10 to 100000");
  meta.acc_range_g = root.get_optional<double>("acc_range_g");
  if (meta.acc_range_g && !(*meta.acc_range_g >= 0.5 && *meta.acc_range_g <= 1e4))
    root.problem("acc_range_g", "expected a full-scale range in g, from 0.5 to 10000");
  for (const YamlMap& p : root.list_of_maps("phases", false)) {
    Phase ph;
    ph.label = p.get<std::string>("label");
    ph.start_s = p.get<double>("start_s");
    ph.end_s = p.get<double>("end_s");
    if (p.has("label") && ph.label.empty()) p.problem("label", "expected a non-empty label");
    if (p.has("start_s") && p.has("end_s") && ph.end_s < ph.start_s)
      p.problem("end_s", "expected end_s >= start_s = " + yaml_number(ph.start_s));
    meta.phases.push_back(ph);
  }
  doc.finish();
  return meta;
}

}  // namespace

RecordingMeta parse_recording_meta(const std::string& yaml_text, const std::string& name) {
  return guard_yaml(name, [&] { return parse_meta_unguarded(yaml_text, name); });
}

RecordingMeta read_recording_meta(const std::filesystem::path& file) {
  return parse_recording_meta(read_text_file(file), file.string());
}

std::string recording_meta_to_yaml(const RecordingMeta& meta) {
  std::ostringstream os;
  os << "format: " << kRecordingFormat << "\n";
  os << "side: " << side_name(meta.side) << "\n";
  os << "protocol: " << yaml_quote(meta.protocol) << "\n";
  if (!meta.subject.empty()) os << "subject: " << yaml_quote(meta.subject) << "\n";
  if (!meta.description.empty()) os << "description: " << yaml_quote(meta.description) << "\n";
  if (meta.gyr_range_dps) os << "gyr_range_dps: " << yaml_number(*meta.gyr_range_dps) << "\n";
  if (meta.acc_range_g) os << "acc_range_g: " << yaml_number(*meta.acc_range_g) << "\n";
  if (!meta.phases.empty()) {
    os << "phases:\n";
    for (const Phase& p : meta.phases)
      os << "  - {label: " << yaml_quote(p.label) << ", start_s: " << yaml_number(p.start_s)
         << ", end_s: " << yaml_number(p.end_s) << "}\n";
  }
  return os.str();
}

void write_recording_meta(const RecordingMeta& meta, const std::filesystem::path& file) {
  write_file_atomic(file, recording_meta_to_yaml(meta));
}

RecordingFiles find_recording(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(dir, ec))
    throw_input_error(dir.string(), 0, "no such folder, expected a recording folder");
  if (!fs::is_directory(dir, ec))
    throw_input_error(dir.string(), 0,
                      "is not a folder, expected a recording folder (recording.yaml, imu.csv)");
  RecordingFiles files;
  files.dir = dir;
  files.recording_yaml = dir / "recording.yaml";
  if (!fs::is_regular_file(files.recording_yaml, ec))
    throw_input_error(files.recording_yaml.string(), 0,
                      "missing: a recording folder needs recording.yaml (SPEC section 3)");
  const fs::path csv = dir / "imu.csv", gz = dir / "imu.csv.gz";
  const bool has_csv = fs::is_regular_file(csv, ec), has_gz = fs::is_regular_file(gz, ec);
  if (has_csv && has_gz)
    throw_input_error(dir.string(), 0,
                      "has both imu.csv and imu.csv.gz, expected exactly one of them");
  if (!has_csv && !has_gz)
    throw_input_error(csv.string(), 0, "missing: a recording folder needs imu.csv or imu.csv.gz");
  files.imu = has_csv ? csv : gz;
  const fs::path rcsv = dir / "reference.csv", rgz = dir / "reference.csv.gz";
  const bool has_rcsv = fs::is_regular_file(rcsv, ec), has_rgz = fs::is_regular_file(rgz, ec);
  if (has_rcsv && has_rgz)
    throw_input_error(dir.string(), 0,
                      "has both reference.csv and reference.csv.gz, expected at most one");
  if (has_rcsv) files.reference = rcsv;
  if (has_rgz) files.reference = rgz;
  if (fs::is_regular_file(dir / "truth.yaml", ec)) files.truth = dir / "truth.yaml";
  return files;
}

}  // namespace handkin::io
