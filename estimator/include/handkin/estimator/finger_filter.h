// The relative orientation filter of one finger or the thumb (paper Methods, eq. 3-32, derived
// again; docs/estimator.md has the derivation in full).
//
// Chain and indices. Sensor s = 0 is the hand IMU, s = 1, 2, 3 the IMUs of the finger's segments
// (proximal/medial/distal; thumb metacarpal/proximal/distal). Joint j = 0, 1, 2 connects sensor j
// (parent) to sensor j + 1 (child); q[j] = q_parent_child (j = 0: q_H_P, then q_P_M, q_M_D).
// All inputs are already in SEGMENT axes (the hand's in H axes): the caller (HandEstimator)
// applies q_seg_imu and the sensor intrinsics. Gyroscope biases are therefore estimated in
// segment axes (for a rigid mounting a constant in IMU axes is a constant in segment axes).
//
// Nominal state: q[0..2] (unit quaternions, Hamilton, model/rotation.h), b[0..3] (rad/s).
// Error state (21): dx = [dtheta_0, dtheta_1, dtheta_2, db_0, db_1, db_2, db_3] with
//   q[j] = q_nominal[j] * exp(dtheta_j)   (right perturbation, eq. 6-7, in the child's axes),
//   b[s] = b_nominal[s] + db_s            (eq. 22).
//
// Time update (eq. 3, 5, 17). With w_s = (gyr_s(t-dt) + gyr_s(t)) / 2 - b_s and the coning term
// c_s = dt^2 / 12 (gyr_s(t-dt) x gyr_s(t)), each segment turns by theta_s = w_s dt + c_s
// relative to G over the step, so (exactly, for a body rate that is constant in each body)
//   q[j] <- exp(theta_j)^-1 * q[j] * exp(theta_{j+1}).
// Error propagation, first order in dx and the noise (the discrete form of eq. 19-21; it has
// Phi_theta = exp(-[theta_child]x): eq. 19's -[w_rel]x plus the R_ji [y_i - b_i]x dtheta_ji term of
// eq. 21 is -[w_child]x):
//   dtheta_j' = Rc^T dtheta_j + Rc^T R_j^T Jl(theta_j) dt (db_j + n_j) - Jr(theta_{j+1}) dt
//               (db_{j+1} + n_{j+1}),      Rc = exp(theta_{j+1}),  R_j = R(q[j]) before the step,
//   db_s' = db_s + n_bs,
// with n_s the gyroscope white noise (density gyr_noise) and n_bs the bias random walk (eq. 20);
// the motion noise adds the variance k^2 |theta_s| per axis to n_s dt (scale-factor and
// misalignment errors grow with the angle turned): k = gyr_motion_noise, calibrated_motion_noise
// for a gyroscope the model calibrates, magfree_thumb_motion_noise for the thumb without a
// magnetometer pair.
//
// Measurement updates (eq. 12-15, Joseph form, the error injected and reset after each):
//  - accelerometer pair of joint j (eq. 23, 25, 26): the specific forces of parent and child
//    moved to the joint centre with the lever arms, f_joint = f_imu - (alpha x r + w x (w x r)),
//    so that f_parent = R_j f_child; residual y = f_p - R_j f_c, H_dtheta_j = -R_j [f_c]x.
//    Gates (eq. 27-28): ||f_p| - |f_c|| < acc_gate_m_s2 and |w_p|, |w_c| < acc_gyr_gate_rad_s;
//    the noise variance grows with the gate error and with the removed lever-arm terms d_p, d_c
//    (their norms, m/s^2): R = (2 acc_noise^2 + (k e)^2 + (acc_dynamic_weight (d_p + d_c))^2) I.
//  - magnetometer pair hand-fingertip (eq. 24-26): m_H = R_H_D m_D, R_H_D = R_0 R_1 R_2;
//    H_dtheta_j = -R_H_cj [R_cj_D m_D]x with cj the child segment of joint j.
//    Gates: ||m_H| - |m_D|| < mag_gate_ut; when both accelerometers read about g, the
//    difference of the dip angles (field against the specific force) < mag_dip_gate_deg; the
//    normalised innovation below a chi-square bound.
//  - joint constraints (eq. 29-32) as pseudo-measurements in the neutral-compensated frames of
//    SPEC §2: R = R_neutral^T R_j = Rz(flex) Rx(abd) Ry(pro); MCP (and thumb MCP): pro = 0;
//    PIP, DIP, thumb IP: abd = 0 and pro = 0; thumb CMC: pro = 0 with a loose sigma (off by
//    default). The pronation rows' sigma grows with the joint's flexion (handkin). d(flex, abd,
//    pro)/d dtheta = E^-1 with E the body-rate matrix of the Z-X-Y sequence. Also (handkin) abd = 0
//    at the MCP of a finger and of the thumb, a weak prior with its own sigma when the finger has
//    no magnetometer pair (the abduction row of E^-1).
//  - zero-rate update at rest (handkin): when the hand filter reports rest and every gyroscope
//    of the finger has been still for rest_min_s, y = gyr_s - b_s, H = I on b_s.
//  - the magnetometer pair is also rejected while (and mag_reject_hold_s after) the hand
//    filter finds the hand magnetometer disturbed.
//
// No allocation per sample: fixed-size Eigen throughout.
#pragma once

#include <array>
#include <cstdint>

#include "handkin/model/hand_model.h"
#include "handkin/model/rotation.h"

namespace handkin {

constexpr int kFingerSensors = 4;           ///< hand + three segments
constexpr int kFingerErrorDim = 9 + 3 * 4;  ///< 3 rotation errors + 4 bias errors = 21
using FingerVec = Eigen::Matrix<double, kFingerErrorDim, 1>;
using FingerMat = Eigen::Matrix<double, kFingerErrorDim, kFingerErrorDim>;

/// Tunables. Defaults: paper Table 1 where it gives a value (with the unit read as noted), else
/// handkin's choice; configs/estimator.yaml lists each with unit and source.
struct FingerFilterParams {
  // --- process (eq. 4, 20) ---
  double gyr_noise_rad_s_sqrt_hz = 5e-4;     ///< gyroscope white noise density (Table 1 e_omega)
  double gyr_bias_rw_rad_s2_sqrt_hz = 1e-4;  ///< bias random-walk density (Table 1 e_b)
  /// Rotation noise that grows with the angle turned (the gyroscope's scale-factor and
  /// axis-misalignment errors, which white noise does not cover): each step adds the variance
  /// k^2 |theta_s| (rad^2) on every axis of sensor s's rotation, theta_s its rotation over the
  /// step (rad), k in rad/sqrt(rad). 0: off (handkin; the paper has no such term;
  /// docs/estimator.md).
  double gyr_motion_noise_rad_sqrt_rad = 0.005;
  /// The same k for a sensor whose gyroscope the model calibrates (`gyr_scale_misalignment` in
  /// its intrinsics): what is left is the calibration's error and the IMU turning on its
  /// segment with the flexion (soft tissue), rad/sqrt(rad); 0: no motion noise then. Handkin;
  /// chosen among 0 / 0.001 / 0.0025 / 0.005 / 0.0075 on the simulated study with truth.yaml's
  /// matrices (docs/estimator.md "Bench-calibrated chips").
  double calibrated_motion_noise_rad_sqrt_rad = 0.0025;
  /// The same k for the THUMB without a magnetometer pair (use_magnetometer false, or no pair
  /// seen yet; the condition of magfree_abd_sigma_deg), rad/sqrt(rad); 0: no motion noise then.
  /// The thumb's CMC is a free ball joint for the filter (no constraint, no prior), so without
  /// the fingertip magnetometer the rotation about gravity that the gyroscopes' scale and
  /// misalignment errors build up while the hand and thumb turn is corrected only by the
  /// accelerometer pairs as the hand tilts, and only as fast as the covariance lets them: with
  /// 0.005 (tuned with magnetometers) the thumb's distal segment drifted to 10 deg about gravity
  /// in simulated pinch. The errors are the same with a magnetometer; what differs is what
  /// corrects them. The fingers keep gyr_motion_noise: their chains carry the biased
  /// constraints and the MCP abduction prior, which a larger covariance lets move the direction
  /// no pair sees (0.01 on every finger: magnetometer-free mold_repeat +22 % / +27 %). Handkin;
  /// chosen among 0.005 / 0.0075 / 0.01 / 0.015 / 0.02 on the magnetometer-free study
  /// (docs/estimator.md "Magnetometer-free pinch: the thumb's motion noise"): 0.015 then, 0.01
  /// with truth.yaml's functional centres (section "truth.yaml's functional centres").
  double magfree_thumb_motion_noise_rad_sqrt_rad = 0.01;
  // --- accelerometer pairs (eq. 23, 26-28) ---
  double acc_noise_m_s2 = 4e-2;      ///< 1-sigma of one accelerometer sample (Table 1 e_a)
  double acc_gate_m_s2 = 1.0;        ///< eq. 27 epsilon_a: max ||f_p| - |f_c||, m/s^2
  double acc_gyr_gate_rad_s = 20.0;  ///< eq. 28 epsilon_b: max |w| of either body, rad/s
  double acc_gate_weight = 1.0;      ///< k: sigma added per m/s^2 of gate error (-)
  bool acc_lever_arm = true;         ///< move both vectors to the joint centre
  /// Uncertainty of the lever-arm terms: sigma added per m/s^2 of the moved-away dynamic
  /// acceleration |alpha x r + w x (w x r)| of parent plus child (-). It covers the lag of the
  /// angular acceleration (a difference of gyroscope samples), the gyroscope's errors in w^2 r
  /// and the lever arms' errors. 0: off (handkin; the paper has no such term).
  double acc_dynamic_weight = 1.0;
  /// Direction error of each accelerometer, rad (1-sigma per axis): its axis misalignment and
  /// its scale errors tilt the measured specific force against the IMU's (the gyroscope's) axes
  /// by a fixed angle that no average over samples removes. Each pair's noise gets
  /// 2 (sigma |f_c|)^2 per axis, so the pairs do not overrule the joint constraints on a relative
  /// tilt of that size. At rest with the magnetometer pair, that tilt is the one component that
  /// resolves the rotation about the magnetic field (about 23 deg from gravity at 67 deg dip),
  /// which an over-trusted pair turned into degrees of heading error along the finger. 0: off
  /// (handkin; chosen among 0 / 0.0087 / 0.0175 / 0.035 on simulated seeds 1-5,
  /// docs/estimator.md).
  double acc_direction_sigma_rad = 0.0175;
  // --- magnetometer pair (eq. 24, 26, 27) ---
  double mag_noise_ut = 0.5;      ///< 1-sigma of one magnetometer sample, µT
  double mag_gate_ut = 2.0;       ///< eq. 27 for the field: max ||m_H| - |m_D||, µT
  double mag_dip_gate_deg = 5.0;  ///< max difference of the dip angles, deg
  /// The dip gate is applied only when both specific forces are within this of g (nearly
  /// still: the specific force is then gravity), m/s^2.
  double mag_dip_acc_tol_m_s2 = 0.5;
  /// Chi-square gate on the normalised innovation (3 dof; 16.3 = 99.9 %); <= 0: off.
  double mag_innovation_gate = 16.3;
  double mag_gate_weight = 1.0;  ///< sigma added per µT of gate error (-)
  /// Skip the pair while the hand filter finds the hand magnetometer disturbed
  /// (FingerInput::hand_mag_disturbed): a field that is not the reference at the hand is no
  /// reference for the fingertip either (handkin).
  bool mag_reject_with_hand = true;
  /// ... and for this long after the hand filter last found it disturbed, s.
  double mag_reject_hold_s = 1.0;
  bool use_magnetometer = true;
  // --- joint constraints (eq. 29-32), 1-sigma of the pseudo-measurement ---
  double mcp_pro_sigma_deg = 10.0;  ///< MCP (fingers and thumb) pronation
  double ip_abd_sigma_deg = 10.0;   ///< PIP, DIP, thumb IP abduction
  double ip_pro_sigma_deg = 10.0;   ///< PIP, DIP, thumb IP pronation
  double cmc_pro_sigma_deg = 0.0;   ///< thumb CMC pronation (default off); <= 0: off
  /// 1-sigma of a pseudo-measurement abduction = 0 (the neutral) at the MCP of a finger and of
  /// the thumb (not at the thumb's CMC), deg; <= 0: off. With the hand near level that
  /// abduction is a rotation about gravity, which no accelerometer pair sees; the fingertip
  /// magnetometer sees only the sum of the headings. This weak prior (eq. 29-32 style; the
  /// paper leaves MCP abduction free) bounds the drift that motion causes (gyroscope scale and
  /// misalignment errors, biased constraints leaking into that direction). It applies at every
  /// constraint update, also at rest: a finger held abducted for long is pulled toward the
  /// neutral (handkin; docs/estimator.md).
  double mcp_abd_sigma_deg = 10.0;
  /// The same without a magnetometer pair (use_magnetometer false, or none seen yet for this
  /// finger), deg; <= 0: off. 17.5 (20 among 0 / 5 / 10 / 15 / 20 / 40 on the magnetometer-free
  /// study with truth.yaml's scale/misalignment matrices: 10 pulled the index's +-20 deg
  /// circles, +36 % of the figure with magnetometers on seeds 6-10; then 17.5 among 15 / 17.5 /
  /// 20 / 25 with truth.yaml's functional centres; docs/estimator.md).
  double magfree_abd_sigma_deg = 17.5;
  /// Huber threshold of that prior, deg; <= 0: off. Beyond it the prior's variance grows as
  /// sigma^2 |abd| / k (the iteratively reweighted form of a Huber loss), so a finger truly
  /// abducted far from the neutral (the index's +-20 deg circles) is pulled less, while the
  /// drift it is there for (a few degrees) sees the full prior.
  double mcp_abd_huber_deg = 10.0;
  /// Pronation constraint error that grows with the flexion (handkin; the paper's constraints
  /// have a fixed sigma): the pronation rows (MCP, PIP, DIP, thumb MCP and IP; the thumb CMC when
  /// on) get the variance (constraint_sigma_per_flex * flex)^2 added, flex the joint's estimated
  /// flexion (rad), so their sigma grows by this many rad per rad of flexion (-). Real joints
  /// pronate with the flexion (coupled pronation, flexion axes tilted against the model's), so
  /// "pronation = 0" is wrong by an amount that grows with the flexion; applied at 100 Hz that
  /// biased pseudo-measurement overrules the gyroscopes in the direction no accelerometer pair
  /// sees (a rotation about gravity), sets a different flexion split between MCP, PIP and DIP at
  /// each orientation of a flexed hand (mold_repeat) and builds up errors in every flexed pose
  /// that the flat hand must undo (flat_repeat). At the neutral the constraints keep their full
  /// sigma. 0: off. The default 1 (best of 0.5 / 1 / 2; 0.2 / 0.5 / 1 / 2 with the abduction
  /// rows too were worse): with bench-calibrated chips (truth.yaml's matrices) mold_repeat
  /// 1.40 -> 0.95 deg and flat_repeat, flexion, circles and pinch better on simulated seeds 1-5,
  /// rapid -5 points; without the matrices mold_repeat 2.37 -> 2.09 deg, flat_repeat 0.43 ->
  /// 0.30 deg, but the magnetometer-free pinch and flat_repeat are then +23 % / +24 % of the
  /// (improved) figures with magnetometers (docs/estimator.md "Bench-calibrated chips").
  double constraint_sigma_per_flex = 1.0;
  // --- zero-rate update at rest (handkin; the paper estimates the biases from the pairs) ---
  /// Rest of the finger: the hand filter reports rest (FingerInput::hand_at_rest) and every
  /// gyroscope of the finger has read |gyr - b| < rest_gyr_rad_s for rest_min_s. At rest each
  /// gyroscope reads its bias: y = gyr - b, H = I on that bias, noise rest_rate_sigma_rad_s.
  double rest_gyr_rad_s = 0.05;         ///< rad/s; <= 0: no zero-rate update
  double rest_min_s = 0.2;              ///< s
  double rest_rate_sigma_rad_s = 0.02;  ///< 1-sigma of one zero-rate sample, rad/s
  /// true: the constraints at every instant (200 Hz); false: at the accelerometer instants
  /// (100 Hz), half the cost for the same steady state.
  bool constraints_every_instant = false;
  // --- covariance update ---
  /// true: Joseph form (I - KH) P (I - KH)^T + K R K^T; false: P - K S K^T made symmetric
  /// (equal for the optimal gain, a third of the cost). Both keep P symmetric.
  bool joseph_form = false;
  // --- initialisation ---
  double init_angle_sigma_deg = 5.0;    ///< 1-sigma of each initial rotation error, deg
  double init_bias_sigma_rad_s = 0.02;  ///< 1-sigma of each initial bias, rad/s
  // --- gyroscope clipping ---
  /// A sample clips when any axis reaches (1 - clip_margin) of the range.
  double clip_margin = 0.02;
  /// White rate noise assumed for a clipped gyroscope instead of gyr_noise (the unknown rate
  /// beyond the range), rad/s/sqrt(Hz).
  double clip_rate_noise_rad_s_sqrt_hz = 3.0;
  /// Longest step integrated at once, s (a gap in the data is integrated as this step).
  double max_dt_s = 0.1;
};

/// Fixed geometry of one finger (from the HandModel), mm. (Every Vec3d is given a value: `{}`
/// leaves an Eigen vector uninitialised.)
struct FingerGeometry {
  bool thumb = false;
  /// Joint centre j in the parent's frame (j = 0: the root centre in H; else the parent
  /// segment's next_centre_mm), mm.
  std::array<Vec3d, 3> joint_in_parent_mm{Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero()};
  /// IMU origin in its own segment frame (s = 0: the hand IMU, at H's origin), mm.
  std::array<Vec3d, kFingerSensors> p_seg_imu_mm{Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero(),
                                                 Vec3d::Zero()};
  std::array<Quatd, 3> q_neutral{Quatd::Identity(), Quatd::Identity(), Quatd::Identity()};
  /// Segment lengths for forward kinematics.
  Vec3d root_centre_mm = Vec3d::Zero();
  std::array<Vec3d, 3> next_centre_mm{Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero()};
  /// Whether sensor s's gyroscope is calibrated (the model's `gyr_scale_misalignment`): it
  /// then gets calibrated_motion_noise instead of gyr_motion_noise.
  std::array<bool, kFingerSensors> gyr_calibrated{};

  /// The geometry of `finger`; gyr_calibrated from `model`'s intrinsics (s = 0: the hand IMU).
  static FingerGeometry from_model(const HandModel& model, Finger finger);
};

/// The sensor readings of one instant, in segment axes (s = 0: H axes).
struct FingerInput {
  std::int64_t t_ns = 0;
  std::array<bool, kFingerSensors> has_gyr{};
  std::array<bool, kFingerSensors> has_acc{};
  std::array<bool, kFingerSensors> gyr_clipped{};
  bool has_mag_hand = false;
  bool has_mag_tip = false;
  std::array<Vec3d, kFingerSensors> gyr_rad_s{Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero(),
                                              Vec3d::Zero()};  ///< intrinsic bias removed
  std::array<Vec3d, kFingerSensors> acc_m_s2{Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero(),
                                             Vec3d::Zero()};
  Vec3d mag_hand_ut = Vec3d::Zero();  ///< H axes, hard/soft iron removed
  Vec3d mag_tip_ut = Vec3d::Zero();   ///< distal segment axes
  /// The hand filter's rest detector at this instant (HandFilter diagnostics at_rest).
  bool hand_at_rest = false;
  /// The hand filter found the hand magnetometer disturbed at this instant (HandFilter
  /// diagnostics magnetic_disturbance: its norm or dip off the reference field).
  bool hand_mag_disturbed = false;
};

/// What happened at the last step (flags) and since the start (counters).
struct FingerFilterDiagnostics {
  // last step
  int acc_accepted_step = 0;
  int acc_rejected_step = 0;
  bool mag_used_step = false;  ///< a magnetometer pair was present at the last step
  bool mag_rejected_step = false;
  bool clipped_step = false;
  // totals
  std::int64_t steps = 0;
  std::int64_t acc_accepted = 0;
  std::int64_t acc_rejected_magnitude = 0;  ///< eq. 27
  std::int64_t acc_rejected_rate = 0;       ///< eq. 28
  std::int64_t acc_rejected_clipped = 0;    ///< a gyroscope of the pair clipped
  std::int64_t mag_accepted = 0;
  std::int64_t mag_rejected = 0;
  std::int64_t constraint_updates = 0;
  std::int64_t rest_updates = 0;  ///< zero-rate updates (instants at rest)
  std::int64_t clipped_steps = 0;
  std::int64_t gaps = 0;  ///< steps longer than max_dt_s
  /// updates skipped because their innovation covariance was not positive definite (a
  /// covariance gone bad; none in any run so far)
  std::int64_t updates_skipped = 0;
};

/// Everything that evolves: set_state(state()) resumes a run exactly.
struct FingerFilterState {
  bool initialised = false;
  std::int64_t t_ns = 0;  ///< time of the last step
  std::array<Quatd, 3> q{Quatd::Identity(), Quatd::Identity(), Quatd::Identity()};
  std::array<Vec3d, kFingerSensors> bias_rad_s{Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero(),
                                               Vec3d::Zero()};  ///< segment axes
  FingerMat P = FingerMat::Identity();
  /// Last gyroscope reading per sensor (held while a sensor has no new sample).
  std::array<Vec3d, kFingerSensors> gyr_last_rad_s{Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero(),
                                                   Vec3d::Zero()};
  /// Angular acceleration estimate per sensor (difference of the last two rates), rad/s^2.
  std::array<Vec3d, kFingerSensors> alpha_rad_s2{Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero(),
                                                 Vec3d::Zero()};
  std::array<bool, kFingerSensors> clipped_last{};
  /// A magnetometer pair has been present at some step (the abduction prior is then off).
  bool mag_seen = false;
  /// Last instant at which the hand filter found the hand magnetometer disturbed (-1: never).
  std::int64_t hand_mag_disturbed_ns = -1;
  /// Start of the current run of instants with every finger gyroscope still (-1: moving).
  std::int64_t still_since_ns = -1;
  FingerFilterDiagnostics diagnostics;
};

class FingerFilter {
 public:
  FingerFilter(const FingerGeometry& geometry, const FingerFilterParams& params = {});

  /// One instant. Initialises at the first instant with all four gyroscopes and accelerometers;
  /// afterwards: time update to in.t_ns, then accelerometer, magnetometer and constraint updates.
  /// Time must not go backwards (std::invalid_argument).
  void step(const FingerInput& in);

  bool initialised() const { return s_.initialised; }
  const std::array<Quatd, 3>& q_parent_child() const { return s_.q; }
  /// q_H_segment of segment k (0..2).
  Quatd q_H_seg(int k) const;
  const FingerFilterState& state() const { return s_; }
  void set_state(const FingerFilterState& s) { s_ = s; }
  const FingerFilterDiagnostics& diagnostics() const { return s_.diagnostics; }
  const FingerGeometry& geometry() const { return g_; }
  const FingerFilterParams& params() const { return p_; }

  // ---- the models, public for the Jacobian tests ----
  /// Nominal propagation over dt with segment rotations theta_s (rad, body axes).
  static void propagate(std::array<Quatd, 3>& q, const std::array<Vec3d, kFingerSensors>& theta);
  /// Error-state transition (21x21) and the noise input matrix G (9x12: dtheta per gyroscope
  /// rate noise) of one step. theta_s: segment rotations of the step (bias removed), q: the
  /// nominal state BEFORE the step.
  static void transition(const std::array<Quatd, 3>& q,
                         const std::array<Vec3d, kFingerSensors>& theta, double dt, FingerMat* Phi,
                         Eigen::Matrix<double, 9, 12>* G);
  /// Accelerometer-pair prediction of joint j: h = R_j f_child, with H = dh/d dtheta_j.
  static Vec3d acc_pair_model(const Quatd& q_j, const Vec3d& f_child, Mat3d* H);
  /// Magnetometer prediction m_H = R_H_D m_D and its Jacobians w.r.t. dtheta_0..2.
  static Vec3d mag_pair_model(const std::array<Quatd, 3>& q, const Vec3d& m_tip,
                              std::array<Mat3d, 3>* H);
  /// Joint angles (flex, abd, pro), rad, of R_neutral^T R_j and their Jacobian w.r.t. dtheta_j.
  static Vec3d joint_angle_model(const Quatd& q_neutral, const Quatd& q_j, Mat3d* H);

 private:
  void initialise_(const FingerInput& in);
  void time_update_(const FingerInput& in);
  void acc_updates_(const FingerInput& in);
  void mag_update_(const FingerInput& in);
  void constraint_updates_();
  void rest_update_(const FingerInput& in);
  /// Kalman update with a measurement Jacobian that is zero outside the columns [c0, c0 + W).
  template <int M, int W>
  void update_(const Eigen::Matrix<double, M, 1>& y, const Eigen::Matrix<double, M, W>& Hb, int c0,
               const Eigen::Matrix<double, M, M>& R);
  /// The specific force of sensor s moved to the centre of joint j; `dyn` (if given) receives
  /// the norm of the removed dynamic term, m/s^2.
  Vec3d at_joint_(int s, int j, const Vec3d& f_imu, double* dyn = nullptr) const;

  FingerGeometry g_;
  FingerFilterParams p_;
  FingerFilterState s_;
};

}  // namespace handkin
