// Sensor intrinsics of the optional model blocks (SPEC §4):
//  - gyroscope bias: the mean rate over rest phases (data.h removes it before the fit), with its
//    standard deviation from the white noise of the rests, the bias random walk over the
//    recording and the spread between rests (gyr_bias_estimate below);
//  - magnetometer hard and soft iron: an ellipsoid fit where the hand rotates enough,
//      corrected = S (raw - h),  |corrected| = B (constant field),
//    S symmetric positive definite (dimensionless), h in µT, B the mean raw deviation norm (so
//    the corrected field keeps the magnetometer's scale);
//  - where the directions do not cover the sphere (the hand's magnetometer turns ±50° at most):
//    the attitude-aided fit. Between rests the IMU's orientation change Δ(t) is known from its
//    bias-corrected gyroscope (strapdown from a rest), so the field in the rest's IMU axes is
//    constant: Δ(t) S (raw(t) - h) = m0. m0 = B_h (cos ψ e1 + sin ψ e2) + B_v u, u the rest's up
//    (accelerometer), e1, e2 ⊥ u: the field's horizontal and vertical parts (the dip) are shared
//    by every piece, the heading ψ is one per piece. The gyroscope's residual bias per piece and
//    its scale/misalignment (once per IMU) enter linearised: Δ → Δ Exp(-K θ), θ = (δb, vec E),
//    with priors; the accelerometer sees the drift's tilt (gravity fixed in the anchor's axes,
//    with the accelerometer's bias as a parameter and the hand's own acceleration as noise);
//  - noise densities and random walks by Allan variance of a `static` recording, with Kalibr's
//    keys in continuous time: σ²(τ) = N²/τ + (2 ln 2/π) Bi² + K² τ/3, N the noise density
//    (rad/s/√Hz, m/s²/√Hz), K the random walk (rad/s²/√Hz, m/s³/√Hz).
#pragma once

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "handkin/calib/calibration.h"
#include "handkin/calib/data.h"

namespace handkin::calib {

/* Ellipsoid residual of one raw magnetometer sample m (µT), with S from its 6 upper-triangle
 * entries s = (S00, S01, S02, S11, S12, S22) and the hard iron h:
 *
 *   r = ( |S (m - h)| - B ) / σ          (σ in µT)
 */
struct MagEllipsoidCost {
  MagEllipsoidCost(const Vec3d& m, double field_ut, double sigma_ut)
      : m_(m), B_(field_ut), s_(sigma_ut) {}
  template <typename T>
  bool operator()(const T* s, const T* h, T* r) const {
    Mat3<T> S;
    S << s[0], s[1], s[2], s[1], s[3], s[4], s[2], s[4], s[5];
    const Vec3<T> d = m_.cast<T>() - Eigen::Map<const Vec3<T>>(h);
    r[0] = ((S * d).norm() - T(B_)) / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(const Vec3d& m, double field_ut, double sigma_ut) {
    return new ceres::AutoDiffCostFunction<MagEllipsoidCost, 1, 6, 3>(
        new MagEllipsoidCost(m, field_ut, sigma_ut));
  }
  Vec3d m_;
  double B_, s_;
};

struct MagCalibration {
  Vec3d hard_iron_ut = Vec3d::Zero();
  Mat3d soft_iron = Mat3d::Identity();
  double field_ut = 0.0;
  double residual_rms_ut = 0.0;
  /// Smallest eigenvalue of the scatter of unit directions (1/3 for a full sphere).
  double coverage = 0.0;
  /// Posterior sd per axis of h (µT) and per entry of S (the scale of S fixed by B, the field
  /// convention), from the Gauss-Newton covariance of the refinement (see fit_magnetometer).
  Vec3d hard_iron_sd_ut = Vec3d::Constant(1e9);
  Mat3d soft_iron_sd = Mat3d::Constant(1e9);
  double sigma_ut = 0.0;          ///< residual sd used: 1.4826 MAD of the final residuals, µT
  double correlation_time = 1.0;  ///< inflation of the variance for correlated residuals (≥ 1)
  /// Bias of the least-squares fit found by the bootstrap and removed from h, µT.
  Vec3d hard_iron_bias_ut = Vec3d::Zero();
};

/* Ellipsoid fit (algebraic start, then Ceres with a Cauchy loss against disturbances).
 * nullopt when the directions do not cover the sphere (coverage below min_coverage).
 *
 * Covariance of (s, h), the 9 parameters: with e_i = |S (m̂_i - h)| - B the unwhitened residual,
 * J_i = ∂e_i/∂(s, h) taken at the reading projected onto the fitted ellipsoid
 * (m̂_i = h + S⁻¹ B n_i, n_i the direction of S (m_i - h): at the measured readings the noise
 * itself would look like information), over the inliers (|e_i| < 3 σ):
 *
 *   Cov = σ² τ (Σ J_iᵀ J_i)⁻¹,   ∂e/∂h = -nᵀ S,  ∂e/∂S_jk = n_j d_k (+ n_k d_j off-diagonal),
 *
 * d = m̂ - h, σ = 1.4826 MAD(e) and τ the residuals' integrated autocorrelation time (batch
 * means of 20 samples, ≥ 1) for time-correlated errors (field gradients, slow disturbances).
 *
 * Bias: where the directions cover only part of the sphere the least-squares fit is biased by
 * the noise itself (second order in σ, but divided by the weak direction's information: 0.7 sd
 * along a cap's axis at 70° tilt and 0.2 µT noise, up to 0.6 µT on the simulated thumb tip),
 * which no covariance shows. A parametric bootstrap measures it: `bias_replicates` copies of the
 * readings projected onto the fitted ellipsoid plus isotropic noise of sd σ / rms|S n| (the raw
 * noise giving the residuals' σ), fixed seed, each refitted from the fit; the mean shift of
 * (s, h) is subtracted, and the sd multiplied by √(1 + 1/B) for the mean's own noise.
 */
std::optional<MagCalibration> fit_magnetometer(const std::vector<Vec3d>& raw_ut,
                                               double min_coverage = 0.03, int bias_replicates = 8);

// ---- Attitude-aided magnetometer calibration ----------------------------------------------------

/// Sensitivity of the strapdown orientation to the gyroscope's residual errors θ = (δb, vec E)
/// (δb rad/s, E dimensionless, row-major), rate used = (I + E) ω_true + δb:
///   Δ_true(t) = Δ(t) Exp(-K(t) θ),  K(t) = ∫_anchor^t Δ(t)ᵀ Δ(τ) [I | W(ω(τ))] dτ,
/// W(ω) θ_E = E ω (right perturbation in the IMU axes at t; K(anchor) = 0).
using StrapdownJacobian = Eigen::Matrix<double, 3, 12>;

/// One magnetometer sample seen from its piece's anchor rest.
struct MagAttitudeSample {
  Mat3d R_anchor_imu = Mat3d::Identity();  ///< Δ(t): IMU axes at t → IMU axes at the anchor
  StrapdownJacobian K = StrapdownJacobian::Zero();
  Vec3d raw_ut = Vec3d::Zero();    ///< raw magnetometer reading, µT
  Vec3d acc_m_s2 = Vec3d::Zero();  ///< accelerometer at the same instant, m/s²
  std::size_t piece = 0;           ///< index into the pieces
  double t_s = 0.0;                ///< time on the recording's grid, s
};

/// A stretch of the recording integrated from one rest (the anchor).
struct MagPiece {
  Vec3d up = Vec3d::UnitX();  ///< unit up (mean accelerometer direction) at the anchor, IMU axes
  /// Mean accelerometer over the anchor rest, each sample turned into the anchor's axes, m/s².
  Vec3d rest_acc_m_s2 = Vec3d::Zero();
  double duration_s = 0.0;
};

/* Residual of one magnetometer sample (µT / σ), 3 rows:
 *
 *   r = ( Δ Exp(-(K_b δb + K_E e)) S (m - h) - m0 ) / σ,
 *   m0 = B_h (cos ψ e1 + sin ψ e2) + B_v u,
 *
 * S from s = (S00, S01, S02, S11, S12, S22), h the hard iron (µT), f = (B_h, B_v) the field's
 * horizontal and vertical parts (µT, shared by all pieces), ψ the piece's heading (rad), δb the
 * piece's residual gyroscope bias (rad/s), e = vec E the gyroscope's scale/misalignment
 * (row-major); u, e1, e2 the piece's up and two horizontal unit vectors (e1 × e2 = u).
 */
struct MagAttitudeCost {
  MagAttitudeCost(const MagAttitudeSample& s, const Vec3d& u, const Vec3d& e1, const Vec3d& e2,
                  double sigma_ut)
      : R_(s.R_anchor_imu), K_(s.K), m_(s.raw_ut), u_(u), e1_(e1), e2_(e2), sigma_(sigma_ut) {}
  template <typename T>
  bool operator()(const T* s, const T* h, const T* f, const T* psi, const T* db, const T* e,
                  T* r) const {
    Mat3<T> S;
    S << s[0], s[1], s[2], s[1], s[3], s[4], s[2], s[4], s[5];
    const Vec3<T> v = S * (m_.cast<T>() - Eigen::Map<const Vec3<T>>(h));
    Eigen::Matrix<T, 12, 1> th;
    for (int i = 0; i < 3; ++i) th[i] = db[i];
    for (int i = 0; i < 9; ++i) th[3 + i] = e[i];
    const Vec3<T> eps = -(K_.cast<T>() * th);
    Vec3<T> w;
    ceres::AngleAxisRotatePoint(eps.data(), v.data(), w.data());
    const Vec3<T> m0 =
        f[0] * (cos(psi[0]) * e1_.cast<T>() + sin(psi[0]) * e2_.cast<T>()) + f[1] * u_.cast<T>();
    Eigen::Map<Vec3<T>> res(r);
    res = (R_.cast<T>() * w - m0) / T(sigma_);
    return true;
  }
  static ceres::CostFunction* Create(const MagAttitudeSample& s, const Vec3d& u, const Vec3d& e1,
                                     const Vec3d& e2, double sigma_ut) {
    return new ceres::AutoDiffCostFunction<MagAttitudeCost, 3, 6, 3, 2, 1, 3, 9>(
        new MagAttitudeCost(s, u, e1, e2, sigma_ut));
  }
  Mat3d R_;
  StrapdownJacobian K_;
  Vec3d m_, u_, e1_, e2_;
  double sigma_;
};

/* Gravity seen by the accelerometer over a window of n samples (m/s² / σ, 3 rows), the
 * drift's tilt part:
 *
 *   r = ( (1/n) Σ_i Δ_i Exp(-(K_b,i δb + K_E,i e)) (a_i - b_a) - (ā - b_a) ) / σ
 *
 * a_i the samples' specific force, ā the mean over the piece's anchor rest (both IMU axes, the
 * rest's turned into the anchor's), b_a the accelerometer bias (m/s², once per IMU). The hand's
 * own acceleration averages over the window to its velocity change / window length (a hand
 * sways, it does not fly off), which is the noise here (σ from the windows' spread).
 */
struct AccAttitudeCost {
  AccAttitudeCost(std::vector<Mat3d> R, std::vector<StrapdownJacobian> K, std::vector<Vec3d> acc,
                  const Vec3d& rest_acc, double sigma)
      : R_(std::move(R)), K_(std::move(K)), a_(std::move(acc)), a0_(rest_acc), sigma_(sigma) {}
  template <typename T>
  bool operator()(const T* db, const T* e, const T* ba, T* r) const {
    Eigen::Matrix<T, 12, 1> th;
    for (int i = 0; i < 3; ++i) th[i] = db[i];
    for (int i = 0; i < 9; ++i) th[3 + i] = e[i];
    const Vec3<T> b = Eigen::Map<const Vec3<T>>(ba);
    Vec3<T> sum = Vec3<T>::Zero();
    for (std::size_t i = 0; i < R_.size(); ++i) {
      const Vec3<T> eps = -(K_[i].cast<T>() * th);
      const Vec3<T> v = a_[i].cast<T>() - b;
      Vec3<T> w;
      ceres::AngleAxisRotatePoint(eps.data(), v.data(), w.data());
      sum += R_[i].cast<T>() * w;
    }
    Eigen::Map<Vec3<T>> res(r);
    res = (sum / T(static_cast<double>(R_.size())) - (a0_.cast<T>() - b)) / T(sigma_);
    return true;
  }
  static ceres::CostFunction* Create(std::vector<Mat3d> R, std::vector<StrapdownJacobian> K,
                                     std::vector<Vec3d> acc, const Vec3d& rest_acc, double sigma) {
    return new ceres::AutoDiffCostFunction<AccAttitudeCost, 3, 3, 9, 3>(
        new AccAttitudeCost(std::move(R), std::move(K), std::move(acc), rest_acc, sigma));
  }
  std::vector<Mat3d> R_;
  std::vector<StrapdownJacobian> K_;
  std::vector<Vec3d> a_;
  Vec3d a0_;
  double sigma_;
};

/* Gaussian prior on a parameter block of size N:  r_i = (x_i - x0_i) / σ_i. */
template <int N>
struct BlockPrior {
  BlockPrior(const Eigen::Matrix<double, N, 1>& x0, const Eigen::Matrix<double, N, 1>& sigma)
      : x0_(x0), sigma_(sigma) {}
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int i = 0; i < N; ++i) r[i] = (x[i] - T(x0_[i])) / T(sigma_[i]);
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Matrix<double, N, 1>& x0,
                                     const Eigen::Matrix<double, N, 1>& sigma) {
    return new ceres::AutoDiffCostFunction<BlockPrior, N, N>(new BlockPrior(x0, sigma));
  }
  Eigen::Matrix<double, N, 1> x0_, sigma_;
};

/* Scale tie of the attitude-aided fit's soft iron (1 row):
 *
 *   r = (S00 + S11 + S22 - 3) / σ
 *
 * The magnetometer residual is unchanged when S and the field m0 are scaled together, so the
 * scale is fixed here (σ small: a constraint, not a prior) and set afterwards by the magnitude
 * convention of the ellipsoid fit.
 */
struct SoftIronTraceCost {
  explicit SoftIronTraceCost(double sigma) : sigma_(sigma) {}
  template <typename T>
  bool operator()(const T* s, T* r) const {
    r[0] = (s[0] + s[3] + s[5] - T(3.0)) / T(sigma_);
    return true;
  }
  static ceres::CostFunction* Create(double sigma) {
    return new ceres::AutoDiffCostFunction<SoftIronTraceCost, 1, 6>(new SoftIronTraceCost(sigma));
  }
  double sigma_;
};
inline constexpr double kSoftIronTraceSigma = 1e-4;

struct AttitudeMagOptions {
  double sigma_ut = 0.5;               ///< first-pass residual sd, µT (re-estimated: 1.4826 MAD)
  double robust_scale_sigma = 3.0;     ///< Cauchy scale in residual sd
  double hard_iron_prior_ut = 50.0;    ///< weak prior on h about 0, µT (keeps it regular)
  double soft_iron_prior = 0.05;       ///< prior sd of each entry of S about I
  double gyr_bias_prior_rad_s = 2e-3;  ///< prior sd of a piece's residual gyroscope bias
  double gyr_scale_prior = 0.02;       ///< prior sd of each entry of E (scale, misalignment)
  bool fit_gyr_scale = true;           ///< false: E held at 0
  double acc_sigma_m_s2 = 0.1;         ///< first-pass accelerometer window sd (re-estimated)
  double acc_window_s = 2.0;           ///< accelerometer averaging window, s
  double acc_bias_prior_m_s2 = 0.3;    ///< prior sd of the accelerometer bias per axis
  bool use_accelerometer = true;       ///< false: the magnetometer alone sees the drift
  std::size_t max_samples = 1500;      ///< magnetometer samples used per sensor (evenly spread)
  double min_piece_s = 1.0;            ///< shorter pieces are left out
  /// Verdicts: hard iron by the largest posterior sd (µT), the soft iron's shape (S without its
  /// scale, which only the prior sets) by the largest posterior / prior sd.
  double identified_sd_ut = 0.5;
  double weak_sd_ut = 2.0;
  double weak_ratio = 0.4;
  double not_excited_ratio = 0.8;
  /// The hard iron's covariance with the own-acceleration term (AttitudeMagCalibration); false:
  /// the model's (Gauss-Newton) covariance alone.
  bool own_acceleration_covariance = true;
};

struct AttitudeMagCalibration {
  Vec3d hard_iron_ut = Vec3d::Zero();
  Mat3d soft_iron = Mat3d::Identity();
  double field_horizontal_ut = 0.0, field_vertical_ut = 0.0;  ///< B_h, B_v (up positive)
  /* sd per axis of h (µT), as written to the uncertainty block: the model's covariance plus the
   * hand's own acceleration in the accelerometer windows,
   *
   *   Cov_h = [H⁻¹ + H⁻¹ (Σ_w (q_w / σ_a²) J_wᵀ J_w) H⁻¹]_hh,
   *
   * H the information (below), J_w the whitened 3 rows of window w, σ_a the windows' sd. The
   * window's residual error is the mean of the own acceleration a_own over the window, which the
   * model takes as white with the windows' spread σ_a. But a sensor turning off its rotation
   * axis accelerates with the turn (centripetal and tangential), so part of a_own is common to
   * the windows and correlated with the turns: the fit absorbs it into the gyroscope's bias and
   * scale and the accelerometer's bias, where neither σ_a nor the residuals show it. Its size is
   * in the data: per sample d_i = |a_i - b_a| - g (g = |ā - b_a| at the anchor rest) is a_own's
   * component along gravity; q_w = max(0, mean d_i² - ½ mean (d_i+1 - d_i)²), the mean square
   * less the accelerometer's white noise (successive differences), is taken as a per-axis
   * variance of the window's mean without averaging down over the window (|mean a| ≤ rms a)
   * and independent between windows. The gyroscope's scale/misalignment E is a parameter of the
   * model (prior 0.02), so its uncertainty is already in H⁻¹. On clean data (no own
   * acceleration) q_w ≈ 0 and the sd is the model's.
   */
  Vec3d hard_iron_sd_ut = Vec3d::Constant(1e9);
  Vec3d hard_iron_model_sd_ut = Vec3d::Constant(1e9);  ///< sd per axis from H⁻¹ alone, µT
  double own_acc_rms_m_s2 = 0.0;  ///< √(mean q_w) over the windows, m/s² (0 without them)
  Mat3d soft_iron_sd = Mat3d::Constant(1e9);  ///< posterior sd per entry
  /// Smallest eigenvalue of the information about h (all other parameters marginalised), 1/µT²;
  /// 1/λ is the variance of the worst-determined direction.
  double hard_iron_min_information = 0.0;
  Vec3d hard_iron_worst_direction = Vec3d::UnitX();
  /// Largest posterior / prior sd over the 5 shape directions of S (1: nothing learnt).
  double soft_iron_shape_ratio = 1.0;
  double sigma_ut = 0.0;        ///< residual sd used (1.4826 MAD, inflated for correlation)
  double acc_sigma_m_s2 = 0.0;  ///< the accelerometer's, likewise
  Vec3d acc_bias_m_s2 = Vec3d::Zero();
  double residual_rms_ut = 0.0;  ///< unwhitened RMS of the final residuals
  double rotation_deg = 0.0;     ///< largest rotation away from the anchor over all pieces
  std::size_t pieces = 0, samples = 0;
  Verdict hard_iron_verdict = Verdict::kNotExcited;
  Verdict soft_iron_verdict = Verdict::kNotExcited;
  std::string hard_iron_reason, soft_iron_reason;
};

/// The pieces of one recording for sensor s: one per rest (the labelled `flat` and `rest`
/// phases and detect_rest's, merged), integrated forward to
/// the next rest (or the end); the motion before the first rest backward from it. Appends to
/// pieces/samples (sample.piece indexes the whole list), at most `stride`-th sample.
void collect_mag_pieces(const CalibRecording& rec, SensorId s, const DataOptions& data,
                        std::size_t stride, std::vector<MagPiece>& pieces,
                        std::vector<MagAttitudeSample>& samples);

/// Attitude-aided fit over the collected samples. nullopt without a piece or a sample.
std::optional<AttitudeMagCalibration> fit_magnetometer_attitude(
    const std::vector<MagPiece>& pieces, const std::vector<MagAttitudeSample>& samples,
    const AttitudeMagOptions& options = {});

/// Both steps for sensor s over several recordings.
std::optional<AttitudeMagCalibration> fit_magnetometer_attitude(
    const std::vector<CalibRecording>& recs, SensorId s, const DataOptions& data,
    const AttitudeMagOptions& options = {});

/// Overlapping Allan deviation of a uniformly sampled series at τ = m τ0 for the given cluster
/// sizes; returns pairs (τ s, σ).
std::vector<std::pair<double, double>> allan_deviation(const std::vector<double>& x, double dt_s,
                                                       const std::vector<std::size_t>& cluster);

struct AllanFit {
  double noise_density = 0.0;  ///< N, unit/√Hz
  double random_walk = 0.0;    ///< K, unit/s/√Hz
};
/// Fits σ²(τ) = N²/τ + C + K²τ/3 (N, C, K ≥ 0) to a series sampled every dt_s.
AllanFit fit_allan(const std::vector<double>& x, double dt_s);

// ---- Gyroscope bias and its standard deviation -------------------------------------------------

/* The gyroscope bias of one IMU is the weighted mean of its grid rate over the rest phases,
 * b̂ = Σ_n w_n x_n, w_n = c_n / Σ c (c_n: how many `rest`/`flat` spans hold sample n, as
 * make_recording() computes it). Model of the rate at rest, per axis:
 *
 *   x_n = b(t_n) + e_n,   b(t) = b(0) + W(t),
 *
 * e white with variance σ² and integrated autocorrelation time τ (both pooled over the rests:
 * spread of the samples about their rest's mean, τ by batch means of 20 samples, ≥ 1), W a
 * Wiener process of density K (the bias random walk, rad/s²/√Hz). The bias the model carries is
 * a constant for the whole recording, so its error is taken at an instant t drawn uniformly from
 * [0, T] (T the recording's length): with A = Σ_n Σ_m w_n w_m min(t_n, t_m),
 *
 *   E_t[(b̂ - b(t))²] = σ² τ Σ_n w_n²                                 (white noise over the rests)
 *                    + K² (A - 2 Σ_n w_n (t_n - t_n² / 2T) + T/2)     (random walk, = K² Q)
 *
 * (E[(W̄ - W(t))²] = A - 2 Σ_n w_n min(t_n, t) + t, averaged over t; Q does not depend on the
 * origin of time). For one rest of length L at the start of a recording of length T,
 * Q = T/2 - 2L/3 + L²/3T; for a recording that is all rest, Q = T/6.
 *
 * Several rests k (weights W_k = Σ_{n∈k} w_n, means m_k): their scatter
 * Σ_k W_k (m_k - b̂)² has the expectation Σ_k W_k Var(m_k) - Var(b̂) under the model; the ratio
 * of the observed scatter to it, pooled over the three axes (3 (k - 1) degrees of freedom for k
 * rests), is `spread_ratio`, and the variance is multiplied by it where it is significant (95 %
 * quantile of χ²(d)/d, d the degrees of freedom; max(1, ratio) always would inflate a correct sd
 * by 14 % on average with two rests): an error the model lacks, e.g. a temperature drift or a
 * rest that is not quite still, shows here. Several
 * recordings: b̂ the plain mean of theirs (as add_intrinsics writes it), variance Σ V_r / R², and
 * the same test on the recordings' spread.
 */
struct GyrBiasEstimate {
  Vec3d bias_rad_s = Vec3d::Zero();
  Vec3d sd_rad_s = Vec3d::Zero();        ///< total, as written to the uncertainty block
  Vec3d white_sd_rad_s = Vec3d::Zero();  ///< white-noise part
  Vec3d walk_sd_rad_s = Vec3d::Zero();   ///< random-walk part, K √Q
  double spread_ratio = 1.0;  ///< observed / expected scatter between rests (1 with one rest)
  double inflation = 1.0;     ///< variance factor applied for the spread (1: none)
  int rests = 0;              ///< rests (contiguous runs of rest samples) used
  int recordings = 0;
  double rest_s = 0.0;  ///< total rest duration, s
};

/// Typical bias random walk of a consumer MEMS gyroscope (bias instability ~10 deg/h), used when
/// no `static` recording gives one (imu_noise), rad/s²/√Hz.
inline constexpr double kDefaultGyrRandomWalk = 4e-5;

/// The bias of sensor s over one recording's rests with its sd (model above), K the bias random
/// walk (rad/s²/√Hz). nullopt when make_recording found less than 0.5 s of rest (no bias).
std::optional<GyrBiasEstimate> gyr_bias_estimate(const CalibRecording& rec, SensorId s,
                                                 double random_walk);
/// Over several recordings (the plain mean of each recording's bias). nullopt without any.
std::optional<GyrBiasEstimate> gyr_bias_estimate(const std::vector<CalibRecording>& recs,
                                                 SensorId s, double random_walk);

/// Adds the intrinsics blocks (gyroscope bias, magnetometer, imu_noise) and their verdicts to
/// a fitted model.
void add_intrinsics(const std::vector<CalibRecording>& recs, const FitOptions& options,
                    HandModel& model);

}  // namespace handkin::calib
