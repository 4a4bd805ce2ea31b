// `handkin fit`: identify a subject's hand model (SPEC §4) from calibration recordings.
//
// Two methods:
//  - kPaper: the paper's procedure (Kortier et al. 2014, eq. 34): the flat pose gives each IMU's
//    dorsal axis x from its accelerometer, the flexion phase gives the flexion axis z from the
//    principal axis of its gyroscope, R_imu_seg = [x, z × x, z] (z made perpendicular to x);
//    lengths, centres, IMU positions and joint neutrals come from the anthropometric regression
//    (model/anthropometry.h).
//  - kFunctional (default): every joint's flexion axis from the gyroscopes of the two segments it
//    joins (hinge constraint, Seel et al. 2012), every joint centre in both neighbouring IMUs from
//    their accelerometers and gyroscopes (rotating lever arm), the hand frame and the neutrals from
//    those, then one joint refinement of everything with anthropometric priors weighted by their
//    spread, standard deviations by ceres::Covariance and a verdict per parameter.
// See docs/calibration.md for the derivations, tunables and the accuracy study.
//
// The calibration reads recording.yaml and imu.csv only, never truth.yaml or reference.csv.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "handkin/calib/data.h"
#include "handkin/model/anthropometry.h"
#include "handkin/model/hand_model.h"

namespace handkin::calib {

enum class Method { kFunctional, kPaper };

/// "functional" / "paper".
std::string method_name(Method m);

/// Tunables of the fit. Standard deviations whiten the residuals (costs.h); they are the noise
/// one residual shows on a real glove, not the sensor's datasheet noise alone.
struct FitOptions {
  Method method = Method::kFunctional;
  DataOptions data;
  /// Bench calibration of the glove's chips (io::read_chip_calibration, `handkin fit
  /// --chip-calibration`): per sensor the gyroscope's and the accelerometer's scale/misalignment
  /// T of corrected = T (raw - bias) (dimensionless; only those two members are used). Empty
  /// (default): the fit is exactly as without. Else every raw gyroscope and accelerometer sample
  /// v of every recording becomes T v before anything else (apply_chip_calibration in data.h:
  /// rest biases, the grid, every fit step, the intrinsics step), the biases estimated on T·raw
  /// (b_c: gyr_bias_rad_s, and acc_bias_m_s2 where the full bias model writes it) are written in
  /// the raw frame as T⁻¹ b_c, their sd per axis as √diag(T⁻¹ diag(sd²) T⁻ᵀ) (the axes' sd
  /// taken as uncorrelated), and the matrices are written to the model's intrinsics so that
  /// `handkin run` applies them. Magnetometer intrinsics are unaffected.
  std::map<SensorId, ImuIntrinsics> chips;
  /// Prior hand measures (mm) and their population spread (anthropometry.h). The functional
  /// method estimates both; the paper method uses them as given.
  HandDimensions prior_dims;
  HandDimensionsSpread prior_spread;
  /// Flat pose: standard deviation of the "up" direction of one IMU, rad (accelerometer bias and
  /// a table that is not quite flat).
  double flat_sigma_rad = 0.005;
  /// Hinge residual (HingeGyroCost), rad/s.
  double hinge_sigma_rad_s = 0.05;
  /// Prior sd of each IMU's accelerometer bias per axis (m/s², AccBiasPrior; the population's
  /// turn-on bias after mounting, ~10 mg). The joint refinement fits an offset per IMU
  /// (LeverArmCost; FlatUpCost in the full bias model); 0 fits none.
  double acc_bias_sigma_m_s2 = 0.1;
  /// true: the bias is the accelerometer's (a - b everywhere: the flat pose and every lever arm)
  /// and is written to the model's intrinsics (exact for accelerometers whose only error is a
  /// bias). false (default): so only where the hand turned fast (full_bias_min_gamma_s2);
  /// elsewhere the nuisance mode: the norm form of the lever arm cannot tell a bias from the
  /// scale and misalignment errors of the same size (1 %, 0.5° of g ≈ 0.1 m/s²) while the hand
  /// turns slowly, so the offset enters only the lever arms between two finger IMUs, as a
  /// nuisance parameter that absorbs those errors, and is not written (measured:
  /// docs/calibration.md, accuracy study).
  bool acc_bias_full_model = false;
  /// The full bias model is used where the hand turned fast enough to tell the hand IMU's bias
  /// from the root centres: the RMS over the root joints' lever samples of |Γ_H| (Frobenius
  /// norm of the hand IMU's [ω]×² + [ω̇]×, s⁻²) at least this. The simulated calibration's hand
  /// shake gives 19-46 s⁻² (seeds 1-5), a hand that only tilts about 3, mostly the
  /// differentiated gyroscope's noise (the full model then drags the root centres by 5-20 mm:
  /// docs/calibration.md, "Root centres: the hand shake"). A negative value: never.
  double full_bias_min_gamma_s2 = 10.0;
  /// In the full bias model, also fit each finger IMU's accelerometer scale and misalignment:
  /// the symmetric part S of its correction, (I + S) a - b in every lever arm
  /// (LeverArmScaledCost; prior acc_scale_sd on the scale factors, acc_misalignment_sd_rad / √2
  /// off the diagonal), written to the model as acc_scale_misalignment = I + S with the bias in
  /// the raw axes. Not the hand IMU's (it traded against the root centres) nor a chip with a
  /// bench matrix (FitOptions::chips). Measured on the simulated study (seeds 1-15): p_seg_imu
  /// 2.12 → 1.66 mm, MCP/CMC centres 2.56 → 2.30 mm, lengths 0.98 → 0.90 mm, the fingertips end
  /// to end 5.1 → 4.1 mm (docs/calibration.md, "The accelerometers' scale and misalignment").
  bool fit_acc_scale = true;
  /// Lever-arm residual (LeverArmCost), m/s².
  double lever_sigma_m_s2 = 0.2;
  /// IMU origin off the plane of its hinge, mm (AxisOffsetPrior; MountingPrior's z).
  double axis_offset_sigma_mm = 3.0;
  /// NextCentreLateralPrior: the distal joint centre's distance from the bone's long axis (the
  /// segment's y), 1 sd per axis (x, z), mm. Anatomical joint centres lie within a few mm of
  /// the bone's axis; without the prior the data leave the distal centre free along the
  /// (nearly parallel) flexion axes. 0 adds no prior.
  double next_centre_lateral_sigma_mm = 2.0;
  /// MountingPrior: board height over the joint axis and position along the bone, mm.
  std::array<double, 2> mounting_sigma_mm = {4.0, 10.0};
  /// NeutralPrior: spread of the flat-pose joint neutral about the population's splay, deg:
  /// thumb CMC, the other root joints (MCP), the others (PIP, DIP, thumb MCP and IP).
  std::array<double, 3> neutral_sigma_deg = {10.0, 5.0, 3.0};
  /// The pinch step (pinch.h) also shifts the thumb CMC centre, with the regression's spread as
  /// its prior: the contacts see it against the index MCP centre, and the lever arm hardly sees
  /// it (the hand turns slowly). false: the fingertip lengths alone.
  bool pinch_root_centres = true;
  /// Where no recording labels a `contact` phase, the pinch step takes the contacts that
  /// detect_contacts (pinch.h) finds with the model fitted so far. false: no contacts then.
  bool detect_contacts = true;
  /// Prior sd of each joint's pronation per flexion (rad/rad, coupled_axis() in costs.h); 0
  /// fits fixed hinges.
  double coupling_sigma = 0.1;
  /// Prior sd of each joint's soft-tissue azimuth drift per flexion (rad/rad, e of
  /// coupled_axis() in costs.h: the IMUs turning on their segments about x as the joint flexes);
  /// 0 (default) leaves it out (held at 0): fitted with 0.022 it made the simulated study's
  /// rotations worse (docs/calibration.md, "Soft tissue").
  double tissue_drift_sigma = 0.0;
  /// Prior sd of the soft tissue's neighbour terms per axis (rad/rad; RelativeHingeTissueCost:
  /// the child IMU turning with the next joint's flexion, the parent IMU with the previous
  /// joint's), nuisance parameters fitted in the refinement's second pass at the PIP, DIP,
  /// thumb MCP and IP (not the root joints, where they traded against the MCP neutral) where
  /// the recording has those IMUs; 0 leaves them out. Not combined with tissue_drift_sigma > 0.
  /// Measured on the simulated study (seeds 1-15): q_seg_imu median / worst 1.55 / 8.43° →
  /// 1.26 / 5.76°, the other figures within 0.05 mm (docs/calibration.md, "Soft tissue: the
  /// neighbour terms").
  /// Where the joints flex in an exactly fixed ratio the terms trade against the axes at no
  /// data cost and the priors decide the split; natural flexion varies the ratio.
  double neighbour_tissue_sigma = 0.03;
  /// Samples where neither IMU of a joint turns faster than this carry no information (rad/s).
  double min_motion_rad_s = 0.3;
  /// At most this many samples per joint and residual kind (evenly spread over the recording).
  /// The data residuals are correlated over 10-50 grid samples (their integrated autocorrelation
  /// time, which the whitening accounts for): 500 of a 46 s calibration recording keep the
  /// accuracy of 1500 (docs/calibration.md) at a third of the time.
  int max_samples_per_joint = 500;
  /// Cauchy loss scale, in units of the residual's standard deviation.
  double robust_scale_sigma = 3.0;
  /// Joint refinement after the identification steps.
  bool refine = true;
  /// Standard deviations (ceres::Covariance) and verdicts.
  bool uncertainty = true;
  /// Systematic sensor errors the fit does not model, propagated into the reported covariance
  /// as "consider" parameters (docs/calibration.md, step 7): each is a zero-mean error of the
  /// data with the spread below, the same for every subject, never estimated; to first order it
  /// moves the fitted parameters by δθ = -H⁻¹ Jᵀ (∂r/∂κ) δκ, which adds H⁻¹ G Σκ Gᵀ H⁻¹
  /// (G = Jᵀ ∂r/∂κ) to the covariance. false: the covariance of the data noise alone.
  bool systematic_in_covariance = true;
  /// Accelerometer scale factor (fraction) and axis misalignment (rad), 1 sd per matrix entry
  /// of a = (I + E) f + b: the LSM330DLC's figures the glove's presets use (1 %, 0.5°;
  /// docs/simulator.md, configs/sim_sensors.yaml). They enter the flat pose (a tilt of x of up to
  /// 0.5°) and every lever arm.
  double acc_scale_sd = 0.01;
  double acc_misalignment_sd_rad = 0.0087;
  /// The same for the gyroscope (LSM330DLC: 1 %, 0.5°): they enter every relative-rate sample.
  double gyr_scale_sd = 0.01;
  double gyr_misalignment_sd_rad = 0.0087;
  /// Soft-tissue / textile rotation of an IMU on its segment per radian of flexion (rad/rad, 1 sd
  /// per axis): of the joint under the segment, and of the joint at its distal end or, for the
  /// hand IMU, of the MCPs (the glove's figure: 1-3° over a full flexion, half for the distal
  /// joint and the hand; docs/simulator.md). The fit's hinge takes it for the joint's axis.
  /// In the nuisance mode of the accelerometer offset (no full bias model) the bias
  /// acc_bias_sigma_m_s2 also enters, where no offset is fitted: the flat pose (a tilt of x of
  /// acc_bias_sigma_m_s2 / g per axis) and the root joints' lever arms.
  std::array<double, 2> tissue_rotation_sd = {0.02, 0.01};
  int max_iterations = 100;
  /// Posterior / prior standard deviation above which a parameter with a prior counts as not
  /// excited, and as weak (the data said little beyond the prior).
  double not_excited_ratio = 0.8;
  double weak_ratio = 0.4;
  /// Verdict thresholds for rotations without a prior (deg): weak above, not excited above.
  double weak_rotation_deg = 1.0;
  double not_excited_rotation_deg = 5.0;
};

/// Fit from recording folders (recording.yaml + imu.csv[.gz]). Throws io::InputError on bad input
/// (including recordings that disagree on the side, or no flat pose anywhere).
HandModel fit(const std::vector<std::filesystem::path>& recording_dirs, const FitOptions& = {});

/// Fit from recordings already in memory (names are used as the fit block's inputs).
HandModel fit(const std::vector<CalibRecording>& recordings, const FitOptions& = {});

}  // namespace handkin::calib
