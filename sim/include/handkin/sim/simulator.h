// Synthetic recordings (SPEC §7 protocols, SPEC §9 error sources). A subject is drawn from
// anthropometric spread with a seed; the motion of each protocol drives a hand whose joints are
// not the model's ideal; every IMU is simulated at its true lever arm with the error sources of
// a real glove. The result carries the truth (reference.csv and truth.yaml) that only tests and
// `handkin eval` may read.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "handkin/io/imu_sample.h"
#include "handkin/io/recording.h"
#include "handkin/io/table_csv.h"
#include "handkin/model/hand_model.h"

namespace handkin::sim {

struct SimOptions {
  std::string protocol = "calibration";  ///< a name of SPEC §7
  std::uint64_t seed = 1;
  unsigned fingers = 0x1f;           ///< bit i = finger i (thumb = bit 0)
  std::optional<double> duration_s;  ///< default: the protocol's natural length
  Side side = Side::kLeft;
  bool magnetic_disturbance = false;  ///< a ferromagnetic object near the hand for a while
  bool sensor_errors = true;          ///< false (--no-noise): ideal sensors
  bool ideal_joints = false;          ///< true (--ideal-joints): joints exactly the model's
  /// Repetition of a recording by the same subject with the same glove (--trial, a handkin extra):
  /// the seed fixes the subject, the mounting and the chips' fixed errors; the trial varies the
  /// motion's variation, the noise, the turn-on biases, the clock and the disturbance.
  std::uint32_t trial = 0;
};

struct SimRecording {
  io::RecordingMeta meta;
  std::vector<ImuSample> samples;  ///< time-ordered, as imu.csv
  io::Table reference;             ///< SPEC §3 reference columns
  HandModel truth;                 ///< truth.yaml
};

/// Names of the protocols of SPEC §7.
std::vector<std::string> protocol_names();

/// Receives a simulated recording as it is made: first what is known before the motion, then
/// per 200 Hz instant the reference row and that instant's sensor rows, in time order.
class SimSink {
 public:
  virtual ~SimSink() = default;
  /// `meta` and `truth` as for SimRecording; `steps` instants of `sensors` IMUs will follow.
  virtual void begin(const io::RecordingMeta& meta, const HandModel& truth,
                     const std::vector<std::string>& reference_columns, std::int64_t steps,
                     std::size_t sensors) = 0;
  /// One reference row: a value per column of `begin`'s reference_columns.
  virtual void reference_row(std::int64_t t_ns, const double* values) = 0;
  virtual void sample(const ImuSample& sample) = 0;
};

/// The longest recording simulate accepts (24 h), s.
inline constexpr double kMaxDurationS = 86400.0;

/// Simulate a recording into `sink`, in memory of constant size. Throws io::InputError for an
/// unknown protocol, a bad finger mask or a duration outside (0, kMaxDurationS].
void simulate(const SimOptions& options, SimSink& sink);

/// Simulate a whole recording in memory (about 0.4 MB per simulated second of a full hand).
SimRecording simulate(const SimOptions& options);

/// Write a recording folder: recording.yaml, imu.csv.gz, reference.csv.gz, truth.yaml.
void write_recording(const SimRecording& recording, const std::filesystem::path& dir);

/// What simulate_to_folder wrote.
struct SimSummary {
  std::int64_t instants = 0;     ///< reference rows (200 Hz)
  std::int64_t sensor_rows = 0;  ///< imu.csv rows
  std::size_t phases = 0;
};

/// Simulate straight into a recording folder (the files of write_recording, the same bytes),
/// never holding more than one instant in memory: for recordings of hours.
SimSummary simulate_to_folder(const SimOptions& options, const std::filesystem::path& dir);

}  // namespace handkin::sim
