// write_recording(): a recording folder of SPEC §3 through the io writers (each file atomic).
#include <filesystem>
#include <memory>
#include <utility>
#include <vector>

#include "handkin/io/errors.h"
#include "handkin/io/imu_csv.h"
#include "handkin/io/model_yaml.h"
#include "handkin/io/recording.h"
#include "handkin/io/table_csv.h"
#include "handkin/sim/simulator.h"

namespace handkin::sim {

namespace {

/// Checks `dir` (created if missing) can take a new recording.
void prepare_folder(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw io::InputError(dir.string(), 0, "", dir.string() + ": found a file, expected a folder");
  fs::create_directories(dir, ec);
  if (ec)
    throw io::InputError(dir.string(), 0, "",
                         dir.string() + ": cannot create the folder (" + ec.message() + ")");
  // Uncompressed files of an earlier recording would make the folder ambiguous (SPEC §3).
  for (const char* stale : {"imu.csv", "reference.csv"})
    if (fs::exists(dir / stale))
      throw io::InputError((dir / stale).string(), 0, "",
                           (dir / stale).string() +
                               ": found an earlier recording's file, expected a folder without "
                               "it (simulate writes imu.csv.gz and reference.csv.gz)");
}

/// Writes the recording's files as it is made; finish() commits them (each file atomic).
class FolderSink final : public SimSink {
 public:
  explicit FolderSink(std::filesystem::path dir) : dir_(std::move(dir)) {}
  /// Called once the options are known good, so a bad option leaves no folder behind.
  void begin(const io::RecordingMeta& meta, const HandModel& truth,
             const std::vector<std::string>& reference_columns, std::int64_t /*steps*/,
             std::size_t /*sensors*/) override {
    prepare_folder(dir_);
    summary_.phases = meta.phases.size();
    meta_ = meta;
    truth_ = truth;
    imu_ = std::make_unique<io::ImuCsvWriter>(dir_ / "imu.csv.gz");
    table_ = std::make_unique<io::TableCsvWriter>(dir_ / "reference.csv.gz", reference_columns);
  }
  void reference_row(std::int64_t t_ns, const double* values) override {
    table_->write(t_ns, values);
    ++summary_.instants;
  }
  void sample(const ImuSample& s) override {
    imu_->write(s);
    ++summary_.sensor_rows;
  }
  const SimSummary& summary() const { return summary_; }
  void finish() {
    imu_->commit();
    table_->commit();
    io::write_model(truth_, dir_ / "truth.yaml");
    io::write_recording_meta(meta_, dir_ / "recording.yaml");
  }

 private:
  std::filesystem::path dir_;
  io::RecordingMeta meta_;
  HandModel truth_;
  std::unique_ptr<io::ImuCsvWriter> imu_;
  std::unique_ptr<io::TableCsvWriter> table_;
  SimSummary summary_;
};

}  // namespace

void write_recording(const SimRecording& recording, const std::filesystem::path& dir) {
  FolderSink sink(dir);
  const io::Table& ref = recording.reference;
  sink.begin(recording.meta, recording.truth, ref.columns,
             static_cast<std::int64_t>(ref.t_ns.size()), 0);
  for (const ImuSample& s : recording.samples) sink.sample(s);
  std::vector<double> row(ref.columns.size());
  for (std::size_t k = 0; k < ref.t_ns.size(); ++k) {
    for (std::size_t c = 0; c < row.size(); ++c) row[c] = ref.data[c][k];
    sink.reference_row(ref.t_ns[k], row.data());
  }
  sink.finish();
}

SimSummary simulate_to_folder(const SimOptions& options, const std::filesystem::path& dir) {
  FolderSink sink(dir);
  simulate(options, sink);
  sink.finish();
  return sink.summary();
}

}  // namespace handkin::sim
