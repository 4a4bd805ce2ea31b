// Fingertip lengths of the thumb and the index from tip-to-tip pinches (SPEC §7 `contact`
// phases: the thumb tip and the index tip coincide).
//
// During a contact the two tips are one point. With the model's orientations and the segment
// orientations during the contact, the tip of finger f in H is (paper eq. 1)
//   p_tip,f = root_f + R_H_seg0 n_0 + R_H_seg1 n_1 + ℓ_f R_H_seg2 ê_2,
// n_k = next_centre_mm of the proximal and medial segments, ê_2 the direction of the distal
// segment's next_centre_mm (its y in a model handkin fit writes), ℓ_f the fingertip length (mm),
// so
//   p_tip,thumb - p_tip,index = d + ℓ_t u_t - ℓ_i u_i = 0,
// linear in (ℓ_t, ℓ_i). The segment orientations come from the gyroscopes alone: every IMU's
// rotation Δ_s(t) since the nearest flat pose (strapdown, trapezoidal rate, bias removed),
// where all joint angles are 0 and the model gives the relative IMU orientations:
//   R_imuH_imus(t) = Δ_H(t)^T R_imuH_imus(flat) Δ_s(t),
//   R_imuH_imus(flat) = R_imuH_H (Π_k R_neutral,k) R_seg_imus,
//   R_H_seg(t) = R_H_imuH R_imuH_imus(t) R_imus_seg.
// Each contact's mean residual (3 coordinates, standard deviation sigma_mm each: the chain's
// geometry and orientation errors, not the sensor noise, which the mean over ~100 samples removes)
// and the regression prior of each length give a linear least-squares problem; when the contacts
// disagree more than sigma_mm says (reduced chi-square above 1) their σ is scaled by it and the
// problem solved again. A result more than 3 regression sd from the prior is flagged
// inconsistent (PinchFit::consistent).
//
// The thumb CMC centre (cmc_prior_sd_mm given): the CMC centre in H enters d with +1, so a
// shift δ of it adds δ to every contact's row; it is an unknown with a zero-mean prior of the
// given sd (per axis, H), next to the two lengths. The contacts see the CMC centre only against
// the index MCP centre (both in d); the index MCP is held: it is the better known of the two
// (the thumb CMC is no ball joint, and its regression spread is twice the MCP's), and sharing
// the difference by the priors' variances made the index MCP worse on the simulated study
// (docs/calibration.md "Pinch"). A shift beyond 3 prior sd makes the fit inconsistent too.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "handkin/calib/data.h"
#include "handkin/model/hand_model.h"

namespace handkin::calib {

struct PinchFit {
  int contacts = 0;                ///< contact phases used
  std::array<double, 2> tip_mm{};  ///< fitted fingertip length: thumb, index (mm)
  std::array<double, 2> sd_mm{};   ///< their standard deviations (mm)
  double residual_rms_mm = 0.0;    ///< RMS tip-to-tip distance of the contacts after the fit
  double chi2_per_dof = 0.0;       ///< of the contact rows and the priors
  /// Both lengths within 3 regression sd of the prior: a larger pull is an error of the rest of
  /// the chain (centres, axes) seen through the tip-to-tip vector, and the caller keeps the prior.
  bool consistent = true;
  /// The thumb CMC centre fitted as well (cmc_prior_sd_mm given): its shift in H (mm; add to
  /// the thumb's root_centre_mm) and the shift's sd per axis.
  bool cmc_fitted = false;
  Vec3d cmc_shift_mm = Vec3d::Zero();
  Vec3d cmc_sd_mm = Vec3d::Zero();
};

/// The tip-to-tip vector of the thumb and the index in H (mm) at the grid instants [begin, end)
/// of a recording, by the model's kinematics with the orientations strapped down from the flat
/// pose at `from` (above): thumb tip - index tip = d + ℓ_t u_thumb + ℓ_i u_index for fingertip
/// lengths ℓ_t, ℓ_i (u_index already carries the minus sign).
struct TipToTip {
  std::vector<Vec3d> d, u_thumb, u_index;
};
TipToTip tip_to_tip(const CalibRecording& rec, const HandModel& model, std::size_t from,
                    std::size_t begin, std::size_t end);

/// Options of the contact detection.
struct ContactOptions {
  double max_distance_mm = 30.0;  ///< tips within this of each other (about 60 mm apart or more
                                  ///< otherwise in SPEC's calibration), ...
  double max_speed_mm_s = 10.0;   ///< ... their vector moving slower than this, ...
  double min_contact_s = 0.5;     ///< ... for at least this long (after the trim): a contact
  double trim_s = 0.05;           ///< trimmed at both ends (the approach and the release)
  double max_from_flat_s = 60.0;  ///< only this long after the flat pose (strapdown drift)
};

/// Thumb-index contacts of a recording that labels none (SPEC §7 `contact`): the spans of the
/// motion after a flat pose, outside the flex phases, in which the model (with the fingertip
/// lengths tip_mm, thumb then index) puts the two tips within max_distance_mm of each other and
/// their tip-to-tip vector holds still (slower than max_speed_mm_s). The model's tips need not
/// meet: with the regression's lengths they are 10-20 mm apart during a simulated contact.
/// Labelled "contact"; an instant in two overlapping phases counts once. Empty when the model
/// or the recording lacks the thumb or the index.
std::vector<PhaseSpan> detect_contacts(const CalibRecording& rec, const HandModel& model,
                                       const std::array<double, 2>& tip_mm,
                                       const ContactOptions& options = {});

/// Fits the thumb and index fingertip lengths from the `contact` phases of the recordings, with
/// the rest of `model` held (it must have the thumb and the index). prior_mm / prior_sd_mm: the
/// regression's lengths and spread (thumb, index). nullopt when no recording has a contact phase
/// with a flat phase to start the strapdown from, or a finger is missing. cmc_prior_sd_mm: when
/// given (sd per axis in H, mm, each > 0), the thumb CMC centre's shift is fitted too (above).
/// contacts: when given, the contact spans per recording (as recs) to use instead of the
/// recordings' `contact` phases (detect_contacts).
std::optional<PinchFit> fit_pinch_tips(
    const std::vector<CalibRecording>& recs, const HandModel& model,
    const std::array<double, 2>& prior_mm, const std::array<double, 2>& prior_sd_mm,
    double sigma_mm = 3.0, const std::optional<Vec3d>& cmc_prior_sd_mm = {},
    const std::vector<std::vector<PhaseSpan>>* contacts = nullptr);

}  // namespace handkin::calib
