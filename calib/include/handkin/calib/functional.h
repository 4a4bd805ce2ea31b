// The functional calibration's parameters and the map from them to the hand model (SPEC §4).
//
// All parameters live in the IMUs' own axes, where the residuals of costs.h are written:
//   x[s]        up direction of IMU s in the flat pose (unit)            → segment / hand x
//   j_p[i], j_c[i]  flexion axis of joint i in its parent's / child's IMU (unit, signed)
//   c_p[i], c_c[i]  centre of joint i in its parent's / child's IMU (mm)
//   tip_mm[f]   fingertip length of finger f (joint centre to tip along the distal segment's y)
//   L, B        hand length and breadth (mm) of the anthropometric prior
//   acc_bias[s] accelerometer bias of IMU s (m/s², its axes) → intrinsics.<s>.acc_bias_m_s2
// Joint i is the joint whose child is sensor i + 1 (names.h numbering). The model follows:
//   R_imu_seg = [x, z × x, z], z = j_c ⊥ x           (SPEC §2, paper eq. 34 with a functional z)
//   R_imu_H   = [x_0, y, x_0 × y], y = c_p(middle MCP) ⊥ x_0
//   p_seg_imu = R_seg_imu (0 - c_c),  next_centre = R_seg_imu (c_p(next joint) - c_c)
//   root_centre = R_H_imu c_p(root joint),  q_neutral = Rx(α) with Rx(α) e_z = (R_par_imu j_p) ⊥ x
#pragma once

#include <array>
#include <string>
#include <vector>

#include "handkin/calib/calibration.h"
#include "handkin/calib/steps.h"

namespace handkin::calib {

constexpr int kNumJoints = kNumFingers * kSegmentsPerFinger;
constexpr int joint_index(Finger f, int k) { return sensor_id(f, k) - 1; }

template <std::size_t N>
std::array<Vec3d, N> zero_vec3s() {
  std::array<Vec3d, N> a;
  a.fill(Vec3d::Zero());
  return a;
}

struct FunctionalParams {
  Side side = Side::kLeft;
  std::array<bool, kNumSensors> has_imu{};
  std::array<bool, kNumFingers> has_finger{};
  std::array<Vec3d, kNumSensors> x{};
  std::array<Vec3d, kNumJoints> j_p{}, j_c{}, c_p{}, c_c{};
  /// Root joints: the abduction axis in the child's IMU (UniversalJointCost; starts at x).
  std::array<Vec3d, kNumJoints> a_c{};
  /// Pronation per flexion of each joint (rad/rad; coupled_axis() in costs.h), 0 unless fitted.
  std::array<double, kNumJoints> pro_per_flex{};
  /// Soft-tissue azimuth drift of each joint's relative axis per flexion (rad/rad; e of
  /// coupled_axis()), a nuisance parameter (the model has no slot for it), 0 unless fitted.
  std::array<double, kNumJoints> tissue_drift{};
  /// Soft tissue driven by the neighbouring joints (rad/rad; RelativeHingeTissueCost), nuisance
  /// parameters: the child IMU turning with the next joint's flexion (child's axes) and the
  /// parent IMU with the previous joint's (parent's axes); 0 unless fitted.
  std::array<Vec3d, kNumJoints> tissue_next = zero_vec3s<kNumJoints>();
  std::array<Vec3d, kNumJoints> tissue_prev = zero_vec3s<kNumJoints>();
  std::array<double, kNumFingers> tip_mm{};
  /// Accelerometer bias of each IMU (m/s², IMU axes; corrected specific force a - b), fitted in
  /// the joint refinement (FlatUpCost, LeverArmCost, AccBiasPrior), 0 before.
  std::array<Vec3d, kNumSensors> acc_bias = zero_vec3s<kNumSensors>();
  /// Symmetric part of each accelerometer's scale/misalignment error (S, IMU axes; corrected
  /// specific force (I + S) a - b; [S00 S11 S22 S01 S02 S12]), 0 unless fitted
  /// (FitOptions::acc_scale_sigma).
  std::array<Eigen::Matrix<double, 6, 1>, kNumSensors> acc_sym = [] {
    std::array<Eigen::Matrix<double, 6, 1>, kNumSensors> a;
    for (auto& v : a) v.setZero();
    return a;
  }();
  double L = 190.0, B = 85.0;
  /// Direction that fixes H's y in the hand IMU when the middle finger is absent (constant).
  Vec3d y_ref = Vec3d::UnitY();
  bool middle_defines_y = false;

  /// The vector whose part perpendicular to x[0] is H's y, in hand-IMU axes.
  const Vec3d& hand_y() const {
    return middle_defines_y ? c_p[joint_index(Finger::kMiddle, 0)] : y_ref;
  }
};

/// The hand model the parameters describe (no optional blocks).
HandModel assemble_model(const FunctionalParams& p);

/// Diagnostics of one functional fit, for the verdicts and the fit block.
struct FunctionalDiagnostics {
  std::array<std::size_t, kNumJoints> hinge_samples{}, lever_samples{};
  std::array<double, kNumJoints> parent_peak_rad_s{};
  /// RMS of the root joint's hinge residual outside / inside the flex phases (rad/s): a joint
  /// that abducts leaves the hinge model.
  std::array<double, kNumJoints> off_hinge_rms_rad_s{}, on_hinge_rms_rad_s{};
  /// RMS flexion rate θ̇ = j_c·ω_c - j_p·ω_p over the hinge samples (rad/s): a joint that did not
  /// bend has none, however much the hand turned.
  std::array<double, kNumJoints> flex_rate_rms_rad_s{};
  double residual_rms = 0.0;
  std::string solver_summary;
};

/// The identification steps (flat, axes, centres, signs) without refinement.
FunctionalParams initialise_functional(const std::vector<CalibRecording>& recs,
                                       const FitOptions& options,
                                       FunctionalDiagnostics* diagnostics = nullptr);

/// The whole functional fit: steps, joint refinement, covariance and verdicts.
HandModel fit_functional(const std::vector<CalibRecording>& recs, const FitOptions& options);

/// The paper's method (eq. 34 with anthropometric geometry).
HandModel fit_paper(const std::vector<CalibRecording>& recs, const FitOptions& options);

}  // namespace handkin::calib
