// `handkin run`: the batch and streaming driver of HandEstimator (the same code path).
#include <array>
#include <cerrno>
#include <cstring>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "handkin/estimator/hand_estimator.h"
#include "handkin/io/errors.h"
#include "handkin/io/imu_csv.h"
#include "handkin/io/recording.h"
#include "handkin/io/table_csv.h"

namespace handkin {

void run_recording(const HandModel& model, const EstimatorParams& params,
                   const std::filesystem::path& rec_dir_or_dash,
                   const std::filesystem::path& out_csv_or_dash) {
  const bool stream_in = rec_dir_or_dash == "-";
  const bool stream_out = out_csv_or_dash == "-";
  RecordingInfo info;
  std::unique_ptr<io::ImuCsvReader> reader;
  if (stream_in) {
    reader = std::make_unique<io::ImuCsvReader>(std::cin, "<stdin>");
  } else {
    const io::RecordingFiles files = io::find_recording(rec_dir_or_dash);
    const io::RecordingMeta meta = io::read_recording_meta(files.recording_yaml);
    info.gyr_range_dps = meta.gyr_range_dps;
    if (meta.side != model.side) {
      io::warn(files.recording_yaml.string() + ": side " + std::string(side_name(meta.side)) +
               " differs from the hand model's side " + std::string(side_name(model.side)));
    }
    reader = std::make_unique<io::ImuCsvReader>(files.imu);
  }
  HandEstimator est(model, params, info);
  std::unique_ptr<io::TableCsvWriter> writer =
      stream_out ? std::make_unique<io::TableCsvWriter>(std::cout, est.columns())
                 : std::make_unique<io::TableCsvWriter>(out_csv_or_dash, est.columns());
  std::vector<double> values(est.columns().size());
  HandEstimate e;
  // Standard output that fails: a reader that went away (EPIPE: `| head`) ends the run cleanly,
  // as for any Unix filter whose consumer has all it wants; any other error is reported.
  // (`handkin run` ignores SIGPIPE when writing to standard output, so EPIPE arrives here.)
  bool consumer_gone = false;
  auto check_out = [&] {
    if (!stream_out || std::cout.good()) return;
    const int err = errno;
    if (err == EPIPE) {
      consumer_gone = true;
      return;
    }
    io::throw_input_error("<stdout>", 0,
                          std::string("cannot write the estimates to standard output: ") +
                              (err ? std::strerror(err) : "write failed"));
  };
  auto drain = [&] {
    while (est.pop(&e)) {
      est.values(e, values.data());
      writer->write(e.t_ns, values.data());
      if (stream_in) writer->flush();  // bounded latency: one row out per instant in
      check_out();
      if (consumer_gone) return;
    }
  };
  ImuSample s;
  std::array<bool, kNumSensors> seen{};  // a gyroscope sample of each sensor arrived
  while (reader->next(s)) {
    if (s.has_gyr && s.sensor < kNumSensors) seen[s.sensor] = true;
    try {
      est.push(s);
    } catch (const std::invalid_argument& ex) {
      io::throw_input_error(reader->name(), reader->line(), ex.what());
    }
    drain();
    if (consumer_gone) return;
  }
  est.finish();  // end of input: the last instant
  drain();
  if (consumer_gone) return;
  // Nothing estimated is bad input, not an empty result; a finger never estimated is named.
  if (!seen[kHandSensor])
    io::throw_input_error(reader->name(), 0,
                          "no 'hand' rows with a gyroscope: expected the hand IMU, which every "
                          "estimate needs (SPEC §1)");
  for (Finger f : kAllFingers) {
    std::string missing;  // (rows of a finger the model lacks: the estimator warns as they come)
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const SensorId id = sensor_id(f, k);
      if (model.has_finger(f) && !seen[id])
        missing += (missing.empty() ? "" : ", ") + sensor_name(id);
    }
    if (!missing.empty())
      io::warn(reader->name() + ": no " + missing + " rows: the " + std::string(finger_name(f)) +
               " finger was not estimated (" + std::string(finger_name(f)) +
               "_valid is 0 on every row)");
  }
  writer->commit();
  check_out();
}

}  // namespace handkin
