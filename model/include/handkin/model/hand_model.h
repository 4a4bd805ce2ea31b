// The subject's hand model (SPEC §4): what `handkin fit` identifies and `handkin run` consumes.
//
// Frames (SPEC §2): H is the hand frame (origin at the hand IMU's origin, x dorsal, y toward the
// middle-finger MCP, z = x × y). Each segment frame has its origin at the centre of the segment's
// proximal joint, x dorsal in the flat calibration pose, z the functional flexion axis of its
// proximal joint, y = z × x along the bone. Lengths in millimetres.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "handkin/model/names.h"
#include "handkin/model/rotation.h"

namespace handkin {

/// One phalanx (or the thumb metacarpal) with its IMU.
struct SegmentModel {
  /// Centre of the next joint (distal segment: the fingertip) in this segment's frame, mm.
  Vec3d next_centre_mm{0.0, 30.0, 0.0};
  /// IMU → segment rotation (sensor-to-segment calibration).
  Quatd q_seg_imu = Quatd::Identity();
  /// IMU origin in the segment frame, mm.
  Vec3d p_seg_imu_mm{0.0, 15.0, 5.0};

  double length_mm() const { return next_centre_mm.norm(); }
};

/// A joint: q_neutral = q_parent_child in the flat calibration pose (so all angles are 0 there).
struct JointModel {
  Quatd q_neutral = Quatd::Identity();
};

struct FingerModel {
  /// MCP centre (thumb: CMC centre) in H, mm.
  Vec3d root_centre_mm = Vec3d::Zero();
  std::array<SegmentModel, kSegmentsPerFinger> segments{};
  std::array<JointModel, kSegmentsPerFinger> joints{};
};

/// Per-IMU sensor intrinsics (optional block of SPEC §4). The corrected readings are
///   gyr = gyr_scale_misalignment * (gyr_raw - gyr_bias),
///   acc = acc_scale_misalignment * (acc_raw - acc_bias),
///   mag = mag_soft_iron * (mag_raw - mag_hard_iron),
/// each factor the identity (or zero) when absent. The scale/misalignment matrices are the
/// inverse of the chip's response matrix C in raw = C * true + bias (a per-glove bench
/// calibration, e.g. a turntable or a multi-position test; `handkin fit` does not fit them).
struct ImuIntrinsics {
  std::optional<Vec3d> gyr_bias_rad_s;
  std::optional<Vec3d> acc_bias_m_s2;
  std::optional<Mat3d> gyr_scale_misalignment;  ///< dimensionless, rows
  std::optional<Mat3d> acc_scale_misalignment;  ///< dimensionless, rows
  std::optional<Vec3d> mag_hard_iron_ut;
  std::optional<Mat3d> mag_soft_iron;  ///< dimensionless, maps raw deviation to corrected µT
};

/// Continuous-time noise parameters with Kalibr's names and units.
struct ImuNoise {
  double gyroscope_noise_density = 0.0;      ///< rad/s/√Hz
  double gyroscope_random_walk = 0.0;        ///< rad/s²/√Hz
  double accelerometer_noise_density = 0.0;  ///< m/s²/√Hz
  double accelerometer_random_walk = 0.0;    ///< m/s³/√Hz
};

/// Identification verdict for one fitted parameter.
enum class Verdict { kIdentified, kWeak, kNotExcited };

struct ParameterVerdict {
  std::string parameter;  ///< key path, e.g. "fingers.index.joints.mcp.abduction_axis"
  Verdict verdict = Verdict::kIdentified;
  std::string reason;  ///< plain words, e.g. "no abduction in the recording"
};

/// The `fit` block: how a model was obtained.
struct FitReport {
  std::string method;               ///< "functional", "paper", ...
  std::vector<std::string> inputs;  ///< recording folders used
  double residual_rms = 0.0;        ///< whitened residual RMS of the final solve
  std::string solver_summary;       ///< Ceres BriefReport
  std::vector<ParameterVerdict> verdicts;
};

/// The `uncertainty` block: one standard deviation per fitted parameter, same shape as the model.
/// Rotations (q_seg_imu, q_neutral) are given as a 3-vector of standard deviations of the
/// right-perturbation rotation vector, in degrees; positions and lengths in mm.
struct SegmentUncertainty {
  std::optional<Vec3d> next_centre_mm;
  std::optional<Vec3d> q_seg_imu_deg;
  std::optional<Vec3d> p_seg_imu_mm;
};
struct FingerUncertainty {
  std::optional<Vec3d> root_centre_mm;
  std::array<SegmentUncertainty, kSegmentsPerFinger> segments{};
  std::array<std::optional<Vec3d>, kSegmentsPerFinger> joints_q_neutral_deg{};
};
/// Standard deviations of one IMU's fitted intrinsics (the `intrinsics` block's fields that have
/// one; units as there).
struct IntrinsicsUncertainty {
  std::optional<Vec3d> gyr_bias_rad_s;
  std::optional<Vec3d> acc_bias_m_s2;
  std::optional<Vec3d> mag_hard_iron_ut;
};
struct ModelUncertainty {
  std::optional<Vec3d> hand_q_seg_imu_deg;
  std::array<std::optional<FingerUncertainty>, kNumFingers> fingers{};
  /// Only for intrinsics the model carries.
  std::map<SensorId, IntrinsicsUncertainty> intrinsics;
};

struct HandModel {
  Side side = Side::kLeft;
  std::string subject;
  /// Hand IMU → hand frame H.
  Quatd hand_q_seg_imu = Quatd::Identity();
  /// Fingers present in the model (any subset).
  std::array<std::optional<FingerModel>, kNumFingers> fingers{};

  /// Optional blocks.
  std::map<SensorId, ImuIntrinsics> intrinsics;  ///< by sensor
  std::optional<ImuNoise> imu_noise;
  std::optional<ModelUncertainty> uncertainty;
  std::optional<FitReport> fit;

  bool has_finger(Finger f) const { return fingers[static_cast<int>(f)].has_value(); }
  const FingerModel& finger(Finger f) const { return *fingers[static_cast<int>(f)]; }
  FingerModel& finger(Finger f) { return *fingers[static_cast<int>(f)]; }

  /// q_seg_imu of any sensor (hand or segment).
  Quatd q_seg_imu(SensorId s) const;
};

/// Bounds of a hand model's values (docs/formats.md). Beyond them a value describes no hand or
/// chip: a broken file or a unit slip, which the estimator would turn into infinite or empty
/// rows. The model reader and validate() refuse them.
namespace model_bounds {
inline constexpr double kMinSegmentLengthMm = 3.0;
inline constexpr double kMaxSegmentLengthMm = 200.0;
inline constexpr double kMaxImuOffsetMm = 100.0;               ///< |p_seg_imu_mm|
inline constexpr double kMaxRootCentreMm = 300.0;              ///< |root_centre_mm|
inline constexpr double kMaxScaleMisalignmentDeviation = 0.5;  ///< max |T - I| entry
inline constexpr double kMaxSoftIronDeviation = 1.0;           ///< max |D - I| entry
inline constexpr double kMaxGyrBiasRadS = 2.0;                 ///< per axis
inline constexpr double kMaxAccBiasMS2 = 5.0;                  ///< per axis
inline constexpr double kMaxHardIronUt = 1000.0;               ///< per axis
}  // namespace model_bounds

/// Problems found by validate(): each names the key path, the value and the rule broken, e.g.
/// "fingers.index.segments.medial.next_centre_mm = [0, 2, 0] (length 2 mm): must be >= 3 mm".
/// Empty when the model is valid.
std::vector<std::string> validate(const HandModel& model);

}  // namespace handkin
