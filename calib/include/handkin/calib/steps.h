// The identification steps of the functional calibration, each usable (and tested) alone:
// flat-pose up directions, hinge axes, joint centres. calibration.h chains them and refines
// everything jointly.
#pragma once

#include <ceres/ceres.h>

#include <optional>
#include <vector>

#include "handkin/calib/calibration.h"
#include "handkin/calib/data.h"

namespace handkin::calib {

/// One instant of a joint's two gyroscopes (IMU axes, rad/s, bias removed).
struct HingeSample {
  Vec3d w_p, w_c;
};
/// One instant of a joint's two IMUs for the lever-arm constraint: specific force (m/s²) and
/// Γ = [ω]×² + [ω̇]× (1/s²) of the parent and the child.
struct LeverSample {
  Vec3d a_p, a_c;
  Mat3d G_p, G_c;
};

/// One instant of a joint for RelativeHingeCost: the child's rate ω_c (its axes), the parent's
/// rate in its flat-pose axes v_p = Δ_p ω_p, and the child's rotation since the flat pose Δ_c.
struct RelativeSample {
  Vec3d w_c, v_p;
  Mat3d D_p, D_c;
  double phi = 0.0;  ///< the joint's flexion since the flat pose (rad), set once axes are known
  /// The neighbouring joints at the same instant, for the soft tissue's neighbour terms
  /// (RelativeHingeTissueCost): the next IMU of the finger (the child's child) and the IMU
  /// before the parent (the hand for the joint after a root joint), each its rate (its axes)
  /// and its rotation since the same flat pose; has_* false where that IMU is absent, at a root
  /// joint and where FitOptions::neighbour_tissue_sigma is 0.
  bool has_next = false, has_prev = false;
  Vec3d w_n = Vec3d::Zero(), w_pp = Vec3d::Zero();
  Mat3d D_n = Mat3d::Identity(), D_pp = Mat3d::Identity();
  /// The neighbouring joints' flexion rates (rad/s) and the next joint's flexion since the flat
  /// pose (rad), set once their axes are known.
  double rate_next = 0.0, rate_prev = 0.0, phi_next = 0.0;
};

/// One instant of a root joint for UniversalJointCost: both IMUs' rotations since the flat pose.
struct OrientationSample {
  Mat3d D_p, D_c;
};

/// The samples of one joint (parent IMU → child IMU) over all recordings.
struct JointSamples {
  SensorId parent = kHandSensor;
  SensorId child = 1;
  std::vector<HingeSample> hinge;  ///< where the hinge model holds (see collect_joint_samples)
  std::vector<LeverSample> lever;  ///< every moving instant
  /// Hinge samples on the relative rate (strapdown from the nearest flat pose), from the `flex`
  /// phases; empty when the recordings label none (then HingeGyroCost on `hinge` is used).
  std::vector<RelativeSample> relative;
  /// Root joint only: strapdown orientations over the moving instants outside the flex phases
  /// (where it may abduct), for UniversalJointCost.
  std::vector<OrientationSample> universal;
  /// Root joint only, when flex phases are labelled: the moving instants outside them (where
  /// the joint may abduct), kept to tell whether it did.
  std::vector<HingeSample> hinge_other;
  /// Largest rate of the parent IMU seen in the lever samples (rad/s): no rotation, no parent
  /// lever arm.
  double parent_peak_rad_s = 0.0;
};

/// The IMU of the segment before segment k of finger f (the hand for k = 0).
inline SensorId parent_sensor(Finger f, int k) {
  return k == 0 ? kHandSensor : sensor_id(f, k - 1);
}

/// Mean accelerometer direction of a sensor over the `flat` phases (IMU axes, unit), or nullopt
/// when no recording has a flat phase with that sensor.
std::optional<Vec3d> flat_up_direction(const std::vector<CalibRecording>& recs, SensorId s);

/// Mean specific force of a sensor over the `flat` phases (IMU axes, m/s², bias not removed),
/// or nullopt when no recording has a flat phase with that sensor (FlatUpCost).
std::optional<Vec3d> flat_mean_acc(const std::vector<CalibRecording>& recs, SensorId s);

/// Samples of joint k of finger f. The hinge samples come from every moving instant for the
/// 1-DoF joints (k = 1, 2) and, for the root joint (MCP / CMC, 2 DoF), from the `flex` phases when
/// a recording labels them (no abduction there), else from every moving instant. Evenly thinned
/// to options.max_samples_per_joint.
JointSamples collect_joint_samples(const std::vector<CalibRecording>& recs, Finger f, int k,
                                   const FitOptions& options);

/// Rotation Δ(n) of sensor s since grid index `from`, for every n in [begin, end), with
/// R_G_imu(n) = R_G_imu(from) Δ(n): RK4 on q̇ = ½ q ⊗ ω with the rate between grid points from
/// the cubic Hermite of ω and ω̇ (bias-corrected grid gyroscope), forward or backward in time.
/// [begin, end) must lie entirely after `from` or entirely before it.
std::vector<Quatd> strapdown(const CalibRecording& rec, SensorId s, std::size_t from,
                             std::size_t begin, std::size_t end);

/// Grid index to start a strapdown to [begin, end) from: the last sample of the nearest `flat`
/// phase before, or the first of the nearest after; nullopt without one.
std::optional<std::size_t> nearest_flat(const CalibRecording& rec, std::size_t begin,
                                        std::size_t end);

/// Principal axis (unit eigenvector of the largest eigenvalue of Σ v vᵀ); sign arbitrary.
Vec3d principal_axis(const std::vector<Vec3d>& v);

struct AxisFit {
  Vec3d j_p = Vec3d::UnitZ(), j_c = Vec3d::UnitZ();  ///< unit, sign not yet fixed
  double rms_rad_s = 0.0;                            ///< unwhitened residual RMS
};
/// Hinge axes of one joint (HingeGyroCost on SphereManifold, Cauchy loss), from several starts:
/// the child's principal rotation axis and directions perpendicular to the parent's up x_p.
AxisFit fit_hinge_axes(const std::vector<HingeSample>& samples, const Vec3d& x_p, const Vec3d& x_c,
                       const FitOptions& options);

/// Hinge axes from the relative rate (RelativeHingeCost): the rotation ψ about the common up
/// that the flat-pose relative orientation leaves free is searched (2° grid, then golden
/// section) for the relative rate closest to one fixed axis; j_c is then its principal axis and
/// j_p = R0 j_c (one physical axis: consistent signs).
AxisFit fit_relative_axes(const std::vector<RelativeSample>& samples, const Vec3d& x_p,
                          const Vec3d& x_c);

struct CentreFit {
  Vec3d c_p = Vec3d::Zero(), c_c = Vec3d::Zero();  ///< mm, IMU axes
  double rms_m_s2 = 0.0;                           ///< unwhitened residual RMS
};
/// Joint centre in both IMUs (LeverArmCost, Cauchy loss) with the hinge null space fixed by
/// AxisOffsetPrior of standard deviation axis_sigma_mm (j_c, x_c held constant). Starts from
/// c_p0, c_c0 (mm). For a 2-DoF joint that abducts the centre is observable without the prior:
/// pass a large axis_sigma_mm there. The accelerometer biases b_p, b_c (m/s², IMU axes) are held
/// at the values given (the joint refinement fits them).
CentreFit fit_joint_centre(const std::vector<LeverSample>& samples, const Vec3d& j_c,
                           const Vec3d& x_c, const Vec3d& c_p0, const Vec3d& c_c0,
                           double axis_sigma_mm, const FitOptions& options,
                           const Vec3d& b_p = Vec3d::Zero(), const Vec3d& b_c = Vec3d::Zero());

/// The Ceres options every step of the functional calibration starts from (DENSE_QR, one thread,
/// tight tolerances, FitOptions::max_iterations, silent); the joint refinement changes the
/// linear solver to SPARSE_NORMAL_CHOLESKY.
ceres::Solver::Options solver_options(const FitOptions& options);

}  // namespace handkin::calib
