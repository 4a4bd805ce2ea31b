// Calibration input: the recordings of `handkin fit`, resampled onto one time grid per recording
// with the phases the calibration needs (flat rest, motion, pinch contact).
//
// Every sensor's gyroscope and accelerometer are linearly interpolated onto a common grid (the
// accelerometer rate, 100 Hz in the paper's glove), in the IMU's own axes:
//   gyr_rad_s[n]    angular velocity of the IMU w.r.t. G, rad/s, gyroscope bias removed
//   dgyr_rad_s2[n]  its time derivative (cubic Savitzky-Golay over ±4 gyroscope samples), rad/s²
//   acc_m_s2[n]     specific force, m/s² (+9.81 up at rest)
//   mag_ut[n]       magnetic field, µT (only where the sensor carries a magnetometer)
// The raw samples of each sensor are kept as well (intrinsics: rest bias, Allan variance, the
// magnetometer ellipsoid fit use them at their own rates).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "handkin/io/imu_sample.h"
#include "handkin/io/recording.h"
#include "handkin/model/hand_model.h"
#include "handkin/model/names.h"
#include "handkin/model/rotation.h"

namespace handkin::calib {

/// Raw samples of one sensor, each channel at its own instants (seconds from the recording's
/// first sample).
struct RawChannel {
  std::vector<double> t_s;
  std::vector<Vec3d> v;
};
struct RawSensor {
  RawChannel gyr, acc, mag;
};

/// One sensor on the common grid. Empty vectors when the sensor is absent.
struct SensorSeries {
  std::vector<Vec3d> gyr_rad_s;
  std::vector<Vec3d> dgyr_rad_s2;
  std::vector<Vec3d> acc_m_s2;
  std::vector<Vec3d> mag_ut;  ///< empty when the sensor has no magnetometer
  bool present() const { return !gyr_rad_s.empty(); }
};

/// Labelled interval in grid indices [begin, end).
struct PhaseSpan {
  std::string label;
  std::size_t begin = 0;
  std::size_t end = 0;
};

struct CalibRecording {
  std::string name;  ///< folder or label used in messages and in the fit block
  io::RecordingMeta meta;
  double dt_s = 0.01;    ///< grid step
  std::size_t size = 0;  ///< grid length
  double t0_s = 0.0;     ///< time of grid index 0, seconds from the first sample
  std::array<SensorSeries, kNumSensors> sensors{};
  std::array<RawSensor, kNumSensors> raw{};
  /// Phases on the grid: from recording.yaml when it has them, else detected: "flat" (the first
  /// rest of at least FitOptions::min_flat_s), "rest" (later rests), "motion" (everything else).
  std::vector<PhaseSpan> phases;
  bool phases_from_file = false;
  /// Gyroscope bias per sensor removed from gyr_rad_s (estimated from the rest phases).
  std::array<std::optional<Vec3d>, kNumSensors> gyr_bias_rad_s{};
  /// True once apply_chip_calibration() has turned the raw samples into T·raw; the calibration
  /// it applied (so that a second, different one is refused rather than skipped).
  bool chip_calibrated = false;
  std::map<SensorId, ImuIntrinsics> applied_chips;

  bool has_sensor(SensorId s) const { return sensors[s].present(); }
  /// All spans with this label.
  std::vector<PhaseSpan> spans(const std::string& label) const;
};

/// Options of the resampling and of the rest detection.
struct DataOptions {
  double rest_gyr_rad_s = 0.15;     ///< every gyroscope norm below this ...
  double rest_acc_dev_m_s2 = 0.5;   ///< ... every acc within this of its mean over ...
  double rest_window_s = 0.2;       ///< ... this centred window, that mean's norm ...
  double rest_acc_norm_m_s2 = 1.5;  ///< ... within this of g (a chip's bias and scale), ...
  double max_rest_gap_s = 0.05;     ///< ... gaps up to this long closed, for ...
  double min_rest_s = 1.0;          ///< ... at least this long: a rest
  double min_flat_s = 2.0;          ///< the first rest at least this long is the flat pose; ...
  /// ... a later one too when every IMU's mean accelerometer direction is within this of its
  /// direction in the first (the hand laid flat again); 0: only the first
  double flat_match_deg = 2.0;
  double gravity_m_s2 = 9.81;
  /// Flexion detection (detect_flexion): the outermost gyroscope norm of every long finger but
  /// at most one exceeds the hand's by this, ...
  double flex_rate_rad_s = 1.0;
  double max_flex_gap_s = 0.6;  ///< ... lapses up to this long closed (the turn-arounds), ...
  double min_flex_s = 5.0;      ///< ... for at least this long: a flexion phase
  /// Angular acceleration (dgyr_rad_s2): the derivative of a cubic fitted by least squares to
  /// this many gyroscope samples on either side (1: the central difference). The lever-arm
  /// costs multiply it by the joint centres, so its noise shrinks them (errors in the
  /// regressor); docs/calibration.md, "Data".
  int angular_acc_half_window = 4;
};

/// Builds the grid, removes the rest-phase gyroscope bias, and labels the phases. Throws
/// io::InputError naming `name` when the samples cannot be used (no hand IMU, no accelerometer,
/// fewer than 1 s of data).
CalibRecording make_recording(const io::RecordingMeta& meta, const std::vector<ImuSample>& samples,
                              const std::string& name, const DataOptions& options = {});

/// Applies a bench calibration of the chips (io::ChipCalibration: per sensor the gyroscope's and
/// the accelerometer's scale/misalignment T, corrected = T (raw - bias)) to a recording made by
/// make_recording: every raw gyroscope and accelerometer sample v becomes T v (in rec.raw, so
/// that the intrinsics step sees it too), then the grid, the phases and the rest-phase gyroscope
/// bias are built again from them. The bias estimated from T·raw is T times the raw-frame bias;
/// the fit writes it back as T⁻¹ b (calibration.h, FitOptions::chips). Magnetometers unchanged.
/// Does nothing when rec.chip_calibrated with the same matrices (already applied); throws
/// io::InputError when it was corrected with different ones (T2·T1·raw would be neither).
void apply_chip_calibration(CalibRecording& rec, const std::map<SensorId, ImuIntrinsics>& chips,
                            const DataOptions& options = {});

/// Reads a recording folder (recording.yaml and imu.csv[.gz] only; never truth or reference).
CalibRecording load_recording(const std::filesystem::path& dir, const DataOptions& options = {});

/// Rest detection on a built grid, as [begin, end) spans of at least min_rest_s (trimmed by
/// 0.2 s where they border motion): every present gyroscope below rest_gyr_rad_s, every
/// accelerometer steady (within rest_acc_dev_m_s2 of its mean over rest_window_s) at about g
/// (that mean's norm within rest_acc_norm_m_s2 of gravity_m_s2, so that a chip whose bias or
/// scale puts |acc| at rest 0.5 m/s² off g still rests); a lapse of at most max_rest_gap_s (a
/// noise spike) does not split a rest.
std::vector<PhaseSpan> detect_rest(const CalibRecording& rec, const DataOptions& options);

/// Masks over the grid (1: the instant has the property), as the detections use them:
/// close_gaps sets every run of zeros of at most max_gap samples that lies between ones (not at
/// the ends); mask_runs gives the runs of ones of at least min_len samples, as [begin, end).
void close_gaps(std::vector<char>& mask, std::size_t max_gap);
std::vector<std::pair<std::size_t, std::size_t>> mask_runs(const std::vector<char>& mask,
                                                           std::size_t min_len);

/// Flexion detection on a built grid whose phases are labelled (rests found): the spans, labelled
/// "flex", of the motion in which the long fingers flex and extend together, as in the
/// calibration's flex phase (SPEC §7). An instant flexes when the gyroscope norm of the
/// outermost IMU of every long finger exceeds the hand IMU's by flex_rate_rad_s, or of all but
/// one where the glove has three or four (a finger that cannot flex, say a stiff joint, does not
/// keep the others' flexion from counting). The hand turning alone, a spread, the thumb alone,
/// or fewer fingers do not count. Lapses of at most max_flex_gap_s (the
/// turn-arounds between flexion and extension) are closed, and spans shorter than min_flex_s
/// dropped. Empty without the hand IMU or with fewer than two long fingers. fit() labels these
/// spans where no recording of the fit has a `flex` phase of its own.
std::vector<PhaseSpan> detect_flexion(const CalibRecording& rec, const DataOptions& options);

}  // namespace handkin::calib
