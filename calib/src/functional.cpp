#include "handkin/calib/functional.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "handkin/calib/costs.h"
#include "handkin/calib/pinch.h"
#include "handkin/io/errors.h"
#include "handkin/model/anthropometry.h"

namespace handkin::calib {
namespace {

constexpr std::size_t kMinHingeSamples = 30;
constexpr std::size_t kMinLeverSamples = 30;

/// RMS over the root joints' lever samples of the hand side's |Γ_H| (Frobenius norm, s⁻²): how
/// fast the hand turned where the root joints' lever arms look at it.
double root_lever_gamma_rms(const std::array<JointSamples, kNumJoints>& js) {
  double ss = 0.0;
  std::size_t n = 0;
  for (int i = 0; i < kNumJoints; i += kSegmentsPerFinger)
    for (const LeverSample& l : js[i].lever) {
      ss += l.G_p.squaredNorm();
      ++n;
    }
  return n > 0 ? std::sqrt(ss / n) : 0.0;
}

/// Nominal board height over the joint axis (mm), as anthropometric_model() places it.
double nominal_height_mm(Finger f, int k) {
  return (f == Finger::kThumb && k == 0) ? 12.0 : (k == 2 ? 6.0 : 8.0);
}

Quatd quat_from_R(const Mat3d& R) { return canonical(Quatd(R).normalized()); }

Mat3d hand_R_imu_H(const FunctionalParams& p) {
  return hand_axes_in_imu<double>(p.x[0], p.hand_y());
}

Mat3d parent_R_imu_seg(const FunctionalParams& p, Finger f, int k) {
  if (k == 0) return hand_R_imu_H(p);
  return segment_axes_in_imu<double>(p.x[sensor_id(f, k - 1)], p.j_c[joint_index(f, k - 1)]);
}

std::string fmt(double v, int prec = 2) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(prec);
  os << v;
  return os.str();
}

/// Flat-pose relative orientation R_imup_imuc of joint i (RelativeHingeCost's R0).
Mat3d flat_R0(const FunctionalParams& p, int i) {
  const SensorId par = i % 3 == 0 ? kHandSensor : i, ch = i + 1;
  const Vec3d g0 = coupled_axis<double>(p.x[ch], p.j_c[i], p.pro_per_flex[i], 0.0);
  return triad<double>(p.x[par], p.j_p[i]) * triad<double>(p.x[ch], g0).transpose();
}

/// The flexion of joint i since the flat pose at each relative sample: the rotation vector of
/// M = R0ᵀ Δ_pᵀ R0 Δ_c (the joint's rotation in the child's flat-pose axes) along j_c.
double flexion_angle(const Mat3d& R0, const Vec3d& j, const Mat3d& D_p, const Mat3d& D_c) {
  const Mat3d M = R0.transpose() * D_p.transpose() * R0 * D_c;
  return quat_log<double>(Quatd(M).normalized()).dot(j);
}

void set_flexion_angles(std::vector<RelativeSample>& rs, const FunctionalParams& p, int i) {
  const Mat3d R0 = flat_R0(p, i);
  const Vec3d j = p.j_c[i].normalized();
  for (RelativeSample& s : rs) s.phi = flexion_angle(R0, j, s.D_p, s.D_c);
}

/// The flexion rate of joint i at an instant (rad/s): its relative rate along j_c, from the two
/// IMUs' rates and rotations since the flat pose (w_p, D_p the parent's, w_c, D_c the child's).
double flexion_rate(const FunctionalParams& p, int i, const Vec3d& w_p, const Mat3d& D_p,
                    const Vec3d& w_c, const Mat3d& D_c) {
  const Mat3d R0 = flat_R0(p, i);
  const Vec3d u = w_c - D_c.transpose() * (R0.transpose() * (D_p * w_p));
  return u.dot(p.j_c[i].normalized());
}

/// The neighbouring joints' flexion rates at each relative sample of joint i (joint i + 1 from
/// the child and its next IMU, joint i - 1 from the IMU before the parent and the parent).
void set_neighbour_rates(std::vector<RelativeSample>& rs, const FunctionalParams& p, int i) {
  const bool next = i % 3 < 2;
  const Mat3d R0n = next ? flat_R0(p, i + 1) : Mat3d::Identity();
  const Vec3d jn = next ? Vec3d(p.j_c[i + 1].normalized()) : Vec3d::UnitZ();
  for (RelativeSample& s : rs) {
    s.rate_next = s.has_next ? flexion_rate(p, i + 1, s.w_c, s.D_c, s.w_n, s.D_n) : 0.0;
    s.phi_next = s.has_next ? flexion_angle(R0n, jn, s.D_c, s.D_n) : 0.0;
    s.rate_prev =
        s.has_prev ? flexion_rate(p, i - 1, s.w_pp, s.D_pp, s.D_p.transpose() * s.v_p, s.D_p) : 0.0;
  }
}

/// RelativeHingeCost's u with the soft tissue's neighbour terms of joint i taken out
/// (RelativeHingeTissueCost; the terms are 0 where not fitted).
Vec3d relative_rate(const RelativeSample& h, const Mat3d& R0, const FunctionalParams& p, int i) {
  const Vec3d v = h.v_p - h.rate_prev * (h.D_p * p.tissue_prev[i]);
  return h.w_c - h.rate_next * p.tissue_next[i] - h.D_c.transpose() * (R0.transpose() * v);
}

/// RelativeHingeTissueCost's axis: ĝ turned by the child IMU's tissue with the next joint,
/// ĝ - φ_next τ_n × ĝ (ĝ where the terms are not fitted).
Vec3d relative_axis(const RelativeSample& h, const FunctionalParams& p, int i, const Vec3d& g) {
  return g - h.phi_next * p.tissue_next[i].cross(g);
}

/// Whether sensor s takes part in the functional fit (the hand, or a finger with all its IMUs).
bool in_problem(const FunctionalParams& p, SensorId s) {
  if (!p.has_imu[s]) return false;
  return s == kHandSensor || p.has_finger[static_cast<int>(sensor_finger(s))];
}

/// Whether the refinement fits the accelerometers' scale and misalignment S at all: in the full
/// bias model, where FitOptions::fit_acc_scale asks for it.
bool acc_scale_in_fit(const FitOptions& o, bool full_bias) {
  return full_bias && o.fit_acc_scale && o.acc_scale_sd > 0;
}

/// Whether IMU s's S is fitted (given acc_scale_in_fit): every finger IMU without a bench matrix
/// for its accelerometer.
bool fits_acc_scale(const FunctionalParams& p, const FitOptions& o, SensorId s) {
  if (s == kHandSensor || !in_problem(p, s)) return false;
  const auto it = o.chips.find(s);
  return it == o.chips.end() || !it->second.acc_scale_misalignment;
}

/// I + S for the 6 numbers of S (sym_corrected in costs.h).
Mat3d acc_correction(const Eigen::Matrix<double, 6, 1>& v) {
  Mat3d T;
  T << 1 + v[0], v[3], v[4], v[3], 1 + v[1], v[5], v[4], v[5], 1 + v[2];
  return T;
}

/// Per-joint standard deviations of the two data residual kinds.
struct Sigmas {
  std::array<double, kNumJoints> hinge{}, lever{}, universal{};
};

/// Builds the joint refinement problem over every parameter.
struct Refinement {
  FunctionalParams& p;
  const std::array<JointSamples, kNumJoints>& js;
  const FitOptions& o;
  const Sigmas& sig;
  std::array<Vec3d, kNumSensors> flat_acc;  ///< mean specific force over the flat pose
  /// The accelerometer offsets are the accelerometers' biases everywhere: the flat pose and
  /// every lever arm, the root joints' with the hand IMU's (acc_bias_full_model, or the hand
  /// turned fast enough: full_bias_min_gamma_s2). Else the nuisance mode.
  bool full_bias;
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> hinge_ids[kNumJoints], lever_ids[kNumJoints],
      universal_ids[kNumJoints];
  std::array<ceres::ResidualBlockId, kNumSensors> flat_ids{};
  /// Whether joint i's hinge residuals are RelativeHingeCost (else HingeGyroCost or none).
  std::array<bool, kNumJoints> relative_hinge{};
  /// Constant zero offsets where the accelerometer bias does not enter (two: a residual may not
  /// take one block twice).
  std::array<Vec3d, 2> zero_bias{Vec3d::Zero(), Vec3d::Zero()};
  /// Each finger IMU's accelerometer scale and misalignment S is fitted (fits_acc_scale).
  bool fit_sym = false;
  std::vector<double*> blocks;  ///< every parameter block, for the covariance
  std::vector<int> block_sizes;

  Refinement(FunctionalParams& params, const std::array<JointSamples, kNumJoints>& samples,
             const FitOptions& options, const Sigmas& sigmas,
             const std::array<Vec3d, kNumSensors>& flat, bool full_bias_model)
      : p(params),
        js(samples),
        o(options),
        sig(sigmas),
        flat_acc(flat),
        full_bias(full_bias_model) {
    build();
  }

  void add_block(double* b, int size, ceres::Manifold* manifold = nullptr) {
    if (std::find(blocks.begin(), blocks.end(), b) != blocks.end()) return;
    problem.AddParameterBlock(b, size, manifold);
    blocks.push_back(b);
    block_sizes.push_back(size);
  }

  void build() {
    const HandDimensions& d0 = o.prior_dims;
    for (Vec3d& z : zero_bias) {
      problem.AddParameterBlock(z.data(), 3);
      problem.SetParameterBlockConstant(z.data());
    }
    fit_sym = acc_scale_in_fit(o, full_bias);
    add_block(&p.L, 1);
    add_block(&p.B, 1);
    problem.AddResidualBlock(
        HandDimensionsPrior::Create(d0.hand_length_mm, o.prior_spread.hand_length_sd_mm,
                                    d0.hand_breadth_mm, o.prior_spread.hand_breadth_sd_mm),
        nullptr, &p.L, &p.B);
    for (SensorId s = 0; s < kNumSensors; ++s) {
      if (!in_problem(p, s)) continue;
      add_block(p.x[s].data(), 3, new ceres::SphereManifold<3>());
      add_block(p.acc_bias[s].data(), 3);
      // The flat direction was measured once; its residual holds x near it (less the bias in
      // the full model).
      flat_ids[s] = problem.AddResidualBlock(
          FlatUpCost::Create(flat_acc[s], o.flat_sigma_rad), nullptr, p.x[s].data(),
          full_bias ? p.acc_bias[s].data() : zero_bias[0].data());
      // In the nuisance mode no residual sees the hand's offset: held at 0.
      if (o.acc_bias_sigma_m_s2 > 0 && (full_bias || s != kHandSensor))
        problem.AddResidualBlock(AccBiasPrior::Create(o.acc_bias_sigma_m_s2), nullptr,
                                 p.acc_bias[s].data());
      else
        problem.SetParameterBlockConstant(p.acc_bias[s].data());
      if (fit_sym) {
        add_block(p.acc_sym[s].data(), 6);
        if (!fits_acc_scale(p, o, s)) {
          problem.SetParameterBlockConstant(p.acc_sym[s].data());
          continue;
        }
        problem.AddResidualBlock(
            AccScalePrior::Create(o.acc_scale_sd, o.acc_misalignment_sd_rad / std::sqrt(2.0)),
            nullptr, p.acc_sym[s].data());
      }
    }
    if (!p.middle_defines_y) {
      add_block(p.y_ref.data(), 3);
      problem.SetParameterBlockConstant(p.y_ref.data());
    }
    // Per-length / per-breadth coefficients of the root-centre regression (it is linear).
    for (Finger f : kAllFingers) {
      const int fi = static_cast<int>(f);
      if (!p.has_finger[fi]) continue;
      const Vec3d per_L = root_centre_mm(f, p.side, {1.0, 0.0});
      const Vec3d per_B = root_centre_mm(f, p.side, {0.0, 1.0});
      const Vec3d root_sd = root_centre_sd_mm(f, d0);
      for (int k = 0; k < kSegmentsPerFinger; ++k) {
        const int i = joint_index(f, k);
        const SensorId par = parent_sensor(f, k), ch = sensor_id(f, k);
        add_block(p.j_p[i].data(), 3, new ceres::SphereManifold<3>());
        add_block(p.j_c[i].data(), 3, new ceres::SphereManifold<3>());
        add_block(p.c_p[i].data(), 3);
        add_block(p.c_c[i].data(), 3);
        const JointSamples& J = js[i];
        add_block(&p.pro_per_flex[i], 1);
        if (J.relative.size() >= kMinHingeSamples && o.coupling_sigma > 0) {
          problem.AddResidualBlock(CouplingPrior::Create(o.coupling_sigma), nullptr,
                                   &p.pro_per_flex[i]);
        } else {
          problem.SetParameterBlockConstant(&p.pro_per_flex[i]);
        }
        // The tissue drift e only where it is fitted; elsewhere it is 0 and the residual goes
        // without its block (a smaller Jet: RelativeHingeNoDriftCost::Create).
        const bool drift = J.relative.size() >= kMinHingeSamples && o.tissue_drift_sigma > 0;
        if (drift) {
          add_block(&p.tissue_drift[i], 1);
          problem.AddResidualBlock(CouplingPrior::Create(o.tissue_drift_sigma), nullptr,
                                   &p.tissue_drift[i]);
        } else {
          p.tissue_drift[i] = 0.0;
        }
        // The neighbour terms where the neighbouring IMUs are in the samples (else constant 0),
        // not at the root joints: there the parent is the hand, whose heading against the
        // proximal IMU in the flat pose (R0) only the hand's slow sway in the flex phase shows,
        // and the terms traded against it, i.e. against the MCP neutral (docs/calibration.md,
        // "Soft tissue: the neighbour terms").
        bool any_next = false, any_prev = false;
        for (const RelativeSample& h : J.relative) {
          any_next = any_next || h.has_next;
          any_prev = any_prev || h.has_prev;
        }
        const bool tissue = J.relative.size() >= kMinHingeSamples && !drift && k > 0 &&
                            o.neighbour_tissue_sigma > 0 && (any_next || any_prev);
        if (tissue) {
          for (auto [t, any] :
               {std::pair{&p.tissue_next[i], any_next}, std::pair{&p.tissue_prev[i], any_prev}}) {
            add_block(t->data(), 3);
            if (any) {
              // Same form as the bias prior: r = τ / σ.
              problem.AddResidualBlock(AccBiasPrior::Create(o.neighbour_tissue_sigma), nullptr,
                                       t->data());
            } else {
              t->setZero();
              problem.SetParameterBlockConstant(t->data());
            }
          }
        } else {
          p.tissue_next[i].setZero();
          p.tissue_prev[i].setZero();
        }
        if (J.relative.size() >= kMinHingeSamples) {
          relative_hinge[i] = true;
          for (const RelativeSample& h : J.relative)
            hinge_ids[i].push_back(
                tissue  ? problem.AddResidualBlock(RelativeHingeTissueCost::Create(
                                                       h.w_c, h.v_p, h.D_p, h.D_c, h.phi, h.phi_next,
                                                       h.rate_next, h.rate_prev, sig.hinge[i]),
                                                   new ceres::CauchyLoss(o.robust_scale_sigma),
                                                   p.x[par].data(), p.x[ch].data(), p.j_p[i].data(),
                                                   p.j_c[i].data(), &p.pro_per_flex[i],
                                                   p.tissue_next[i].data(), p.tissue_prev[i].data())
                : drift ? problem.AddResidualBlock(
                              RelativeHingeCost::Create(h.w_c, h.v_p, h.D_c, h.phi, sig.hinge[i]),
                              new ceres::CauchyLoss(o.robust_scale_sigma), p.x[par].data(),
                              p.x[ch].data(), p.j_p[i].data(), p.j_c[i].data(), &p.pro_per_flex[i],
                              &p.tissue_drift[i])
                        : problem.AddResidualBlock(RelativeHingeNoDriftCost::Create(
                                                       h.w_c, h.v_p, h.D_c, h.phi, sig.hinge[i]),
                                                   new ceres::CauchyLoss(o.robust_scale_sigma),
                                                   p.x[par].data(), p.x[ch].data(), p.j_p[i].data(),
                                                   p.j_c[i].data(), &p.pro_per_flex[i]));
          problem.AddResidualBlock(HingeElevationCost::Create(1e-3), nullptr, p.x[par].data(),
                                   p.x[ch].data(), p.j_p[i].data(), p.j_c[i].data(),
                                   &p.pro_per_flex[i]);
          if (k == 0 && J.universal.size() >= kMinHingeSamples) {
            add_block(p.a_c[i].data(), 3, new ceres::SphereManifold<3>());
            for (const OrientationSample& u : J.universal)
              universal_ids[i].push_back(problem.AddResidualBlock(
                  UniversalJointCost::Create(u.D_p, u.D_c, sig.universal[i]),
                  new ceres::CauchyLoss(o.robust_scale_sigma), p.x[par].data(), p.x[ch].data(),
                  p.j_p[i].data(), p.j_c[i].data(), &p.pro_per_flex[i], p.a_c[i].data()));
          }
        } else if (J.hinge.size() >= kMinHingeSamples) {
          for (const HingeSample& h : J.hinge)
            hinge_ids[i].push_back(problem.AddResidualBlock(
                HingeGyroCost::Create(h.w_p, h.w_c, sig.hinge[i]),
                new ceres::CauchyLoss(o.robust_scale_sigma), p.j_p[i].data(), p.j_c[i].data()));
        } else {
          problem.SetParameterBlockConstant(p.j_p[i].data());
          problem.SetParameterBlockConstant(p.j_c[i].data());
        }
        // Nuisance mode: the root joints' lever arms go without the offsets (their hand side
        // turns too slowly to tell an offset from the root centre).
        const bool root_no_bias = k == 0 && !full_bias;
        for (const LeverSample& l : J.lever)
          lever_ids[i].push_back(
              fit_sym && !root_no_bias
                  ? problem.AddResidualBlock(
                        LeverArmScaledCost::Create(l.a_p, l.G_p, l.a_c, l.G_c, sig.lever[i]),
                        new ceres::CauchyLoss(o.robust_scale_sigma), p.c_p[i].data(),
                        p.c_c[i].data(), p.acc_bias[par].data(), p.acc_bias[ch].data(),
                        p.acc_sym[par].data(), p.acc_sym[ch].data())
                  : problem.AddResidualBlock(
                        LeverArmCost::Create(l.a_p, l.G_p, l.a_c, l.G_c, sig.lever[i]),
                        new ceres::CauchyLoss(o.robust_scale_sigma), p.c_p[i].data(),
                        p.c_c[i].data(),
                        root_no_bias ? zero_bias[0].data() : p.acc_bias[par].data(),
                        root_no_bias ? zero_bias[1].data() : p.acc_bias[ch].data()));
        (void)par;
        (void)ch;
        {
          const double sd_deg =
              k > 0 ? o.neutral_sigma_deg[2]
                    : (f == Finger::kThumb ? o.neutral_sigma_deg[0] : o.neutral_sigma_deg[1]);
          const double a0 = k == 0 ? flat_pose_splay_rad(f, p.side) : 0.0;
          double* v =
              k == 0 ? const_cast<double*>(p.hand_y().data()) : p.j_c[joint_index(f, k - 1)].data();
          problem.AddResidualBlock(NeutralPrior::Create(k == 0, a0, sd_deg * kRadPerDeg), nullptr,
                                   p.x[par].data(), v, p.j_p[i].data(), p.x[ch].data(),
                                   p.j_c[i].data(), &p.pro_per_flex[i]);
        }
        const double coef = segment_length_coefficient(f, k);
        problem.AddResidualBlock(
            MountingPrior::Create(
                nominal_height_mm(f, k), 0.5, coef,
                Vec3d(o.mounting_sigma_mm[0], o.mounting_sigma_mm[1], o.axis_offset_sigma_mm)),
            nullptr, p.c_c[i].data(), p.j_c[i].data(), p.x[sensor_id(f, k)].data(), &p.L);
        const double len_sd = segment_length_sd_mm(f, k, d0);
        if (k < 2) {
          problem.AddResidualBlock(SegmentLengthPrior::Create(coef, len_sd), nullptr,
                                   p.c_p[i + 1].data(), p.c_c[i].data(), &p.L);
          if (o.next_centre_lateral_sigma_mm > 0.0)
            problem.AddResidualBlock(NextCentreLateralPrior::Create(o.next_centre_lateral_sigma_mm),
                                     nullptr, p.c_p[i + 1].data(), p.c_c[i].data(), p.j_c[i].data(),
                                     p.x[sensor_id(f, k)].data());
        } else {
          add_block(&p.tip_mm[fi], 1);
          problem.AddResidualBlock(TipLengthPrior::Create(coef, len_sd), nullptr, &p.tip_mm[fi],
                                   &p.L);
        }
        if (k == 0) {
          if (f == Finger::kMiddle && p.middle_defines_y)
            problem.AddResidualBlock(MiddleRootCentrePrior::Create(per_L, per_B, root_sd), nullptr,
                                     p.x[0].data(), p.c_p[i].data(), &p.L, &p.B);
          else
            problem.AddResidualBlock(RootCentrePrior::Create(per_L, per_B, root_sd), nullptr,
                                     p.x[0].data(), const_cast<double*>(p.hand_y().data()),
                                     p.c_p[i].data(), &p.L, &p.B);
        }
      }
    }
  }
};

/// Robust standard deviation (1.4826 MAD about 0) of a residual sequence and its correlation in
/// time, returned as the ρ of an AR(1) sequence with the same integrated autocorrelation time τ
/// ((1 + ρ)/(1 - ρ) = τ, the factor by which correlation shrinks the number of independent
/// samples). τ by batch means: τ = b var(batch means) / var(e) with batches of b = 50 samples
/// (at most 50), lag-1 correlation where there are fewer than 8 batches.
void residual_stats(const std::vector<double>& e, double& sd, double& rho) {
  sd = 0.0;
  rho = 0.0;
  if (e.size() < 10) return;
  std::vector<double> a(e.size());
  for (std::size_t i = 0; i < e.size(); ++i) a[i] = std::abs(e[i]);
  std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
  sd = 1.4826 * a[a.size() / 2];
  double mean = 0.0;
  for (double v : e) mean += v;
  mean /= static_cast<double>(e.size());
  double var = 0.0;
  for (double v : e) var += (v - mean) * (v - mean);
  var /= static_cast<double>(e.size());
  if (!(var > 0)) return;
  constexpr std::size_t b = 50;
  const std::size_t nb = e.size() / b;
  double tau = 1.0;
  if (nb >= 8) {
    double vb = 0.0;
    for (std::size_t k = 0; k < nb; ++k) {
      double m = 0.0;
      for (std::size_t i = k * b; i < (k + 1) * b; ++i) m += e[i];
      m /= static_cast<double>(b);
      vb += (m - mean) * (m - mean);
    }
    vb /= static_cast<double>(nb);
    tau = std::clamp(static_cast<double>(b) * vb / var, 1.0, static_cast<double>(b));
  } else {
    double num = 0.0;
    for (std::size_t i = 1; i < e.size(); ++i) num += (e[i] - mean) * (e[i - 1] - mean);
    const double r1 = std::clamp(num / (var * static_cast<double>(e.size())), 0.0, 0.95);
    tau = (1 + r1) / (1 - r1);
  }
  rho = (tau - 1.0) / (tau + 1.0);
}

/// (E v) as a linear function of vec E (row-major, column 3i + j is E_ij): 3 × 9.
Eigen::Matrix<double, 3, 9> vec_times(const Vec3d& v) {
  Eigen::Matrix<double, 3, 9> W = Eigen::Matrix<double, 3, 9>::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) W(i, 3 * i + j) = v[j];
  return W;
}

/// Consider parameters per IMU, in this order (columns of G): accelerometer bias (3, m/s²),
/// accelerometer E (9), gyroscope E (9), tissue rotation per flexion of the proximal joint (3;
/// the MCPs for the hand IMU) and of the distal joint (3), each in units of its sd.
constexpr int kConsiderPerImu = 27;
constexpr int kCAccBias = 0, kCAccE = 3, kCGyrE = 12, kCTissueProx = 21, kCTissueDist = 24;

/// The response of the fitted parameters to the systematic sensor errors the fit does not model
/// (FitOptions::systematic_in_covariance): Y (ambient coordinates of `cblocks` × consider
/// parameters in units of their sd) with δθ = Y δκ to first order, δθ = -H⁻¹ Jᵀ (∂r/∂κ) δκ
/// (Gauss-Newton at the solution: H = JᵀJ of the whitened, robustified residuals, tangent space,
/// mapped to the ambient one by each manifold's plus Jacobian). The covariance of the model's
/// quantities gains Jd Y Yᵀ Jdᵀ. ∂r/∂κ is written out per residual kind:
///   FlatUpCost        r = (x - â)/σ, â = (ā - b)/|ā - b|:  ∂r/∂ā = -(I - â âᵀ)/(|ā - b| σ);
///                     ā gains b_true (nuisance mode) + E ā.
///   LeverArmCost      r = (|e_p| - |e_c|)/σ:  ∂r/∂a_p = ê_pᵀ/σ, ∂r/∂a_c = -ê_cᵀ/σ;
///                     a gains E a, and b_true at the root joints in the nuisance mode.
///   RelativeHingeCost r = (u × ĝ)/σ, u = ω_c - Δ_cᵀ R0ᵀ v_p:  ∂r/∂ω_c = -[ĝ]×/σ,
///                     ∂r/∂v_p = [ĝ]× Δ_cᵀ R0ᵀ/σ; ω gains E_g ω (v_p: Δ_p E_g Δ_pᵀ v_p); the
///                     child's tissue rotation t φ (its proximal joint: this one) turns its rate
///                     and its strapdown, δu = (φ̇ I + φ [u]×) t; the parent's (driven by its
///                     distal joint: this one) gives δv_p = Δ_p t φ̇ (φ̇ = u·ĝ). The hand IMU's is
///                     driven by the mean MCP flexion, taken as each root joint's own.
/// Each residual is weighted by the Cauchy loss's √ρ' as in the solver (Ceres's corrector for a
/// loss with ρ'' < 0). Not included: the gyroscope errors' effect on the strapdown Δ and on the
/// lever arms' Γ, the tissue rotation of an IMU driven by the joint at its other end, the tissue
/// displacement (0.6 mm/rad), the universal-joint samples.
Eigen::MatrixXd systematic_response(Refinement& ref, const std::vector<const double*>& cblocks,
                                    int n_ambient) {
  const FunctionalParams& p = ref.p;
  const FitOptions& o = ref.o;
  ceres::Problem& problem = ref.problem;
  std::vector<ceres::ResidualBlockId> all;
  problem.GetResidualBlocks(&all);
  std::unordered_map<ceres::ResidualBlockId, int> row0;
  int rows = 0;
  for (ceres::ResidualBlockId id : all) {
    row0[id] = rows;
    rows += problem.GetCostFunctionForResidualBlock(id)->num_residuals();
  }
  ceres::Problem::EvaluateOptions eo;
  for (const double* b : cblocks) eo.parameter_blocks.push_back(const_cast<double*>(b));
  eo.residual_blocks = all;
  eo.apply_loss_function = true;
  eo.num_threads = 1;
  ceres::CRSMatrix crs;
  problem.Evaluate(eo, nullptr, nullptr, nullptr, &crs);
  const int nt = crs.num_cols;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nt, nt);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int a = crs.rows[r]; a < crs.rows[r + 1]; ++a)
      for (int b = crs.rows[r]; b < crs.rows[r + 1]; ++b)
        H(crs.cols[a], crs.cols[b]) += crs.values[a] * crs.values[b];
  const int m = kConsiderPerImu * kNumSensors;
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(nt, m);
  // G[:, col0 + c] += J_blockᵀ D[:, c] for the rows of one residual block.
  auto add = [&](ceres::ResidualBlockId id, const Eigen::MatrixXd& D, int col0) {
    const int r0 = row0.at(id);
    for (int rr = 0; rr < D.rows(); ++rr)
      for (int a = crs.rows[r0 + rr]; a < crs.rows[r0 + rr + 1]; ++a)
        G.row(crs.cols[a]).segment(col0, D.cols()) += crs.values[a] * D.row(rr);
  };
  // Scales of the E columns: scale on the diagonal, misalignment off it.
  auto e_scale = [](double scale, double mis) {
    Eigen::Matrix<double, 9, 1> v;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) v[3 * i + j] = i == j ? scale : mis;
    return v;
  };
  const Eigen::Matrix<double, 9, 1> acc_e = e_scale(o.acc_scale_sd, o.acc_misalignment_sd_rad);
  const Eigen::Matrix<double, 9, 1> gyr_e = e_scale(o.gyr_scale_sd, o.gyr_misalignment_sd_rad);
  const bool bias_unmodelled = !ref.full_bias && o.acc_bias_sigma_m_s2 > 0;
  const double cauchy2 = o.robust_scale_sigma * o.robust_scale_sigma;
  for (SensorId s = 0; s < kNumSensors; ++s) {
    if (!in_problem(p, s) || ref.flat_ids[s] == nullptr) continue;
    const Vec3d b = ref.full_bias ? p.acc_bias[s] : Vec3d::Zero();
    const Vec3d a = ref.flat_acc[s] - b;
    const Vec3d u = a.normalized();
    const Mat3d A = -(Mat3d::Identity() - u * u.transpose()) / (a.norm() * o.flat_sigma_rad);
    const int c0 = kConsiderPerImu * s;
    if (bias_unmodelled) add(ref.flat_ids[s], A * o.acc_bias_sigma_m_s2, c0 + kCAccBias);
    add(ref.flat_ids[s], A * vec_times(ref.flat_acc[s]) * acc_e.asDiagonal(), c0 + kCAccE);
  }
  for (int i = 0; i < kNumJoints; ++i) {
    if (!p.has_finger[i / 3]) continue;
    const JointSamples& J = ref.js[i];
    const SensorId par = J.parent, ch = J.child;
    const int cp = kConsiderPerImu * par, cc = kConsiderPerImu * ch;
    const bool root = i % 3 == 0;
    if (ref.relative_hinge[i] && ref.hinge_ids[i].size() == J.relative.size()) {
      const Mat3d R0 = flat_R0(p, i);
      const double sg = ref.sig.hinge[i];
      const double t_par = o.tissue_rotation_sd[1];
      const int t_par_col = root ? kCTissueProx : kCTissueDist;
      for (std::size_t n = 0; n < J.relative.size(); ++n) {
        const RelativeSample& h = J.relative[n];
        const Vec3d g = relative_axis(
            h, p, i,
            coupled_axis<double>(p.x[ch], p.j_c[i], p.pro_per_flex[i], h.phi, p.tissue_drift[i])
                .normalized());
        const Vec3d u = relative_rate(h, R0, p, i);
        const double w = 1.0 / std::sqrt(1.0 + u.cross(g).squaredNorm() / (sg * sg) / cauchy2);
        const Mat3d A_w = -w * skew(g) / sg;
        const Mat3d A_v = w * skew(g) * h.D_c.transpose() * R0.transpose() / sg;
        const double phidot = u.dot(g);
        const ceres::ResidualBlockId id = ref.hinge_ids[i][n];
        add(id, A_w * vec_times(h.w_c) * gyr_e.asDiagonal(), cc + kCGyrE);
        add(id, A_v * h.D_p * vec_times(h.D_p.transpose() * h.v_p) * gyr_e.asDiagonal(),
            cp + kCGyrE);
        add(id, A_w * (phidot * Mat3d::Identity() + h.phi * skew(u)) * o.tissue_rotation_sd[0],
            cc + kCTissueProx);
        add(id, A_v * h.D_p * (phidot * t_par), cp + t_par_col);
      }
    }
    if (ref.lever_ids[i].size() == J.lever.size()) {
      const bool none = root && !ref.full_bias;
      const Vec3d bp = none ? Vec3d::Zero() : p.acc_bias[par];
      const Vec3d bc = none ? Vec3d::Zero() : p.acc_bias[ch];
      const double sl = ref.sig.lever[i];
      for (std::size_t n = 0; n < J.lever.size(); ++n) {
        const LeverSample& l = J.lever[n];
        const Vec3d ep = l.a_p - bp + l.G_p * (1e-3 * p.c_p[i]);
        const Vec3d ec = l.a_c - bc + l.G_c * (1e-3 * p.c_c[i]);
        const double r = (ep.norm() - ec.norm()) / sl;
        const double w = 1.0 / std::sqrt(1.0 + r * r / cauchy2);
        const Eigen::RowVector3d dp = w * ep.normalized().transpose() / sl;
        const Eigen::RowVector3d dc = -w * ec.normalized().transpose() / sl;
        const ceres::ResidualBlockId id = ref.lever_ids[i][n];
        add(id, dp * vec_times(l.a_p) * acc_e.asDiagonal(), cp + kCAccE);
        add(id, dc * vec_times(l.a_c) * acc_e.asDiagonal(), cc + kCAccE);
        if (none && bias_unmodelled) {
          add(id, dp * o.acc_bias_sigma_m_s2, cp + kCAccBias);
          add(id, dc * o.acc_bias_sigma_m_s2, cc + kCAccBias);
        }
      }
    }
  }
  // Tangent response, then ambient: δθ_amb = P δθ_t block by block.
  const Eigen::MatrixXd Yt = H.ldlt().solve(G);
  Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(n_ambient, m);
  int at_t = 0, at_a = 0;
  for (const double* b : cblocks) {
    const int na = problem.ParameterBlockSize(b), nta = problem.ParameterBlockTangentSize(b);
    const ceres::Manifold* man = problem.GetManifold(b);
    if (man == nullptr) {
      Y.middleRows(at_a, na) = Yt.middleRows(at_t, na);
    } else {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> P(na, nta);
      man->PlusJacobian(b, P.data());
      Y.middleRows(at_a, na) = P * Yt.middleRows(at_t, nta);
    }
    at_a += na;
    at_t += nta;
  }
  return Y;
}

/// Where the middle-finger MCP centre lies, in the hand IMU's axes, when the middle finger
/// carries no sensor: the anthropometric layout of the MCP centres (root_centre_mm) fitted to the
/// centres that are known, in the plane perpendicular to H's x (a rotation about x, and a shift
/// when two or more centres are known: the hand IMU's place on the dorsum is not the layout's),
/// then the layout's middle MCP centre moved with it. H's y is the direction toward it (SPEC §2).
/// `known[f]` says which fingers' root centres c_p holds. The long fingers are used when any is
/// known, else the thumb's CMC. Empty when no centre is known.
std::optional<Vec3d> middle_centre_from_layout(const FunctionalParams& p,
                                               const std::array<bool, kNumFingers>& known) {
  const Vec3d x = p.x[kHandSensor].normalized();
  const Vec3d e1 = x.unitOrthogonal(), e2 = x.cross(e1);
  const HandDimensions dims{p.L, p.B};
  // Plane coordinates as complex numbers: H's (y, z) for the layout, (e1, e2) in the IMU; both
  // bases turn positively about x, so a proper rotation maps one onto the other.
  using C = std::complex<double>;
  std::vector<C> a, b;
  auto take = [&](Finger f) {
    const Vec3d n = root_centre_mm(f, p.side, dims);
    const Vec3d c = p.c_p[joint_index(f, 0)];
    a.emplace_back(n.y(), n.z());
    b.emplace_back(c.dot(e1), c.dot(e2));
  };
  for (Finger f : {Finger::kIndex, Finger::kRing, Finger::kLittle})
    if (known[static_cast<int>(f)]) take(f);
  if (a.empty() && known[static_cast<int>(Finger::kThumb)]) take(Finger::kThumb);
  if (a.empty()) return std::nullopt;
  C a_mean = 0.0, b_mean = 0.0;
  if (a.size() >= 2) {
    for (std::size_t i = 0; i < a.size(); ++i) a_mean += a[i], b_mean += b[i];
    a_mean /= static_cast<double>(a.size());
    b_mean /= static_cast<double>(b.size());
  }
  C cross = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) cross += std::conj(a[i] - a_mean) * (b[i] - b_mean);
  if (std::abs(cross) < 1e-9) return std::nullopt;
  const C turn = cross / std::abs(cross);
  const Vec3d n_mid = root_centre_mm(Finger::kMiddle, p.side, dims);
  const C m = b_mean + turn * (C(n_mid.y(), n_mid.z()) - a_mean);
  return Vec3d(m.real() * e1 + m.imag() * e2 + n_mid.x() * x);
}

/// The sd (rad) of H's y about x placed by middle_centre_from_layout: the layout's radial
/// spread of the middle MCP centre (root_centre_sd_mm's z) over its distance from the hand IMU.
double layout_heading_sd_rad(const FunctionalParams& p) {
  const HandDimensions dims{p.L, p.B};
  const Vec3d n_mid = root_centre_mm(Finger::kMiddle, p.side, dims);
  const double r = std::hypot(n_mid.y(), n_mid.z());
  return r > 1.0 ? root_centre_sd_mm(Finger::kMiddle, dims).z() / r : 0.0;
}
}  // namespace

HandModel assemble_model(const FunctionalParams& p) {
  HandModel m;
  m.side = p.side;
  const Mat3d R_imu_H = hand_R_imu_H(p);
  m.hand_q_seg_imu = quat_from_R(R_imu_H.transpose());
  for (Finger f : kAllFingers) {
    const int fi = static_cast<int>(f);
    if (!p.has_finger[fi]) continue;
    FingerModel fm;
    fm.root_centre_mm = R_imu_H.transpose() * p.c_p[joint_index(f, 0)];
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const int i = joint_index(f, k);
      const Mat3d R_imu_seg = segment_axes_in_imu<double>(p.x[sensor_id(f, k)], p.j_c[i]);
      SegmentModel& s = fm.segments[k];
      s.q_seg_imu = quat_from_R(R_imu_seg.transpose());
      s.p_seg_imu_mm = -(R_imu_seg.transpose() * p.c_c[i]);
      s.next_centre_mm = k < 2 ? Vec3d(R_imu_seg.transpose() * (p.c_p[i + 1] - p.c_c[i]))
                               : Vec3d(0.0, p.tip_mm[fi], 0.0);
      // Neutral: the rotation about x that takes the child's z onto the axis seen from the
      // parent segment (both x point up in the flat pose).
      const Vec3d j_par =
          parent_R_imu_seg(p, f, k).transpose() * (flat_R0(p, i) * R_imu_seg.col(2));
      const double alpha = std::atan2(-j_par.y(), j_par.z());
      fm.joints[k].q_neutral = canonical(Quatd(Eigen::AngleAxisd(alpha, Vec3d::UnitX())));
    }
    m.fingers[fi] = fm;
  }
  return m;
}

FunctionalParams initialise_functional(const std::vector<CalibRecording>& recs, const FitOptions& o,
                                       FunctionalDiagnostics* diag) {
  FunctionalParams p;
  p.side = recs.front().meta.side;
  p.L = o.prior_dims.hand_length_mm;
  p.B = o.prior_dims.hand_breadth_mm;
  for (SensorId s = 0; s < kNumSensors; ++s)
    for (const CalibRecording& r : recs) p.has_imu[s] = p.has_imu[s] || r.has_sensor(s);
  for (Finger f : kAllFingers) {
    bool all = p.has_imu[kHandSensor];
    for (int k = 0; k < kSegmentsPerFinger; ++k) all = all && p.has_imu[sensor_id(f, k)];
    p.has_finger[static_cast<int>(f)] = all;
  }
  // 1. Flat pose: every IMU's up.
  for (SensorId s = 0; s < kNumSensors; ++s) {
    if (!p.has_imu[s]) continue;
    const auto up = flat_up_direction(recs, s);
    if (!up) {
      io::throw_input_error(
          recs.front().name, 0,
          "no flat phase with sensor '" + sensor_name(s) +
              "': found no 'flat' phase in recording.yaml and no rest of at least " +
              fmt(o.data.min_flat_s, 1) +
              " s, expected the flat hand pose that starts the calibration protocol");
    }
    p.x[s] = *up;
  }
  // 2. Axes and 3. centres, joint by joint.
  std::array<JointSamples, kNumJoints> js;
  std::array<bool, kNumFingers> unexcited_root{};
  for (Finger f : kAllFingers) {
    if (!p.has_finger[static_cast<int>(f)]) continue;
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const int i = joint_index(f, k);
      const SensorId par = parent_sensor(f, k), ch = sensor_id(f, k);
      js[i] = collect_joint_samples(recs, f, k, o);
      if (diag) {
        diag->hinge_samples[i] = js[i].hinge.size();
        diag->lever_samples[i] = js[i].lever.size();
        diag->parent_peak_rad_s[i] = js[i].parent_peak_rad_s;
      }
      if (js[i].relative.size() >= kMinHingeSamples) {
        const AxisFit af = fit_relative_axes(js[i].relative, p.x[par], p.x[ch]);
        p.j_p[i] = af.j_p;
        p.j_c[i] = af.j_c;
      } else if (js[i].hinge.size() >= kMinHingeSamples) {
        const AxisFit af = fit_hinge_axes(js[i].hinge, p.x[par], p.x[ch], o);
        p.j_p[i] = af.j_p;
        p.j_c[i] = af.j_c;
      } else {
        // Not excited: horizontal axes (the verdict says so).
        p.j_c[i] = p.x[ch].unitOrthogonal();
        p.j_p[i] = p.x[par].unitOrthogonal();
      }
      // Centres: from the IMU origins, and from a nominal placement either way along the bone.
      const Vec3d y_c = p.x[ch].cross(p.j_c[i]).normalized();
      const double len = segment_length_coefficient(f, k) * p.L;
      if (js[i].lever.size() < kMinHingeSamples) {
        // Not excited (the joint hardly moved in the motion phases): the anthropometric
        // placement the refinement's priors hold, so that no centre starts at an IMU origin
        // (a zero next_centre, or a zero middle MCP centre as H's y, has no direction). The
        // root centres in the hand IMU follow below, once H's y is known.
        p.c_c[i] = -nominal_height_mm(f, k) * p.x[ch] - 0.5 * len * y_c;
        if (k > 0) {
          const SensorId ps = sensor_id(f, k - 1);
          const Vec3d y_p = p.x[ps].cross(p.j_c[i - 1]).normalized();
          const double len_p = segment_length_coefficient(f, k - 1) * p.L;
          p.c_p[i] = -nominal_height_mm(f, k - 1) * p.x[ps] + 0.5 * len_p * y_p;
        }
        if (k == 0) unexcited_root[static_cast<int>(f)] = true;
        continue;
      }
      const std::array<Vec3d, 3> starts{Vec3d::Zero(), -8.0 * p.x[ch] - 0.5 * len * y_c,
                                        -8.0 * p.x[ch] + 0.5 * len * y_c};
      CentreFit best;
      double best_rms = 1e300;
      for (const Vec3d& c0 : starts) {
        const double axis_sd = k == 0 ? 50.0 : o.axis_offset_sigma_mm;
        const CentreFit cf =
            fit_joint_centre(js[i].lever, p.j_c[i], p.x[ch], Vec3d::Zero(), c0, axis_sd, o);
        if (cf.rms_m_s2 < best_rms) {
          best_rms = cf.rms_m_s2;
          best = cf;
        }
      }
      p.c_p[i] = best.c_p;
      p.c_c[i] = best.c_c;
    }
  }
  // 3b. Root centres of root joints that did not move: the anthropometric MCP/CMC centre in H,
  // in the hand IMU's axes as far as they are known (x from the flat pose; y toward the middle
  // MCP centre where that moved, else toward where the layout of the moving ones puts it, else
  // any horizontal).
  {
    Vec3d y_known = Vec3d::Zero();
    const int mid = static_cast<int>(Finger::kMiddle);
    if (p.has_finger[mid] && !unexcited_root[mid]) {
      y_known = p.c_p[joint_index(Finger::kMiddle, 0)];
    } else {
      std::array<bool, kNumFingers> moved{};
      for (Finger f : kAllFingers)
        moved[static_cast<int>(f)] =
            p.has_finger[static_cast<int>(f)] && !unexcited_root[static_cast<int>(f)];
      if (const auto m = middle_centre_from_layout(p, moved)) y_known = *m;
    }
    const Vec3d x_h = p.x[kHandSensor];
    const Vec3d y_h =
        (y_known - y_known.dot(x_h) * x_h).norm() > 1.0 ? y_known : x_h.unitOrthogonal();
    const Mat3d R_imu_H = hand_axes_in_imu<double>(x_h, y_h);
    for (Finger f : kAllFingers)
      if (p.has_finger[static_cast<int>(f)] && unexcited_root[static_cast<int>(f)])
        p.c_p[joint_index(f, 0)] = R_imu_H * root_centre_mm(f, p.side, HandDimensions{p.L, p.B});
  }
  // 4. Hand frame: y toward the middle MCP centre; without a middle finger, toward where the
  // anthropometric layout of the other MCP centres puts it (an assumption, not a measurement:
  // the verdict and the uncertainty say so).
  p.middle_defines_y = p.has_finger[static_cast<int>(Finger::kMiddle)];
  if (!p.middle_defines_y) {
    const auto m = middle_centre_from_layout(p, p.has_finger);
    p.y_ref = m ? *m : Vec3d(p.x[kHandSensor].unitOrthogonal());
  }
  // 5. Signs. Flexion is positive (SPEC §2) and a flex phase flexes every joint: where the axes
  // come from the relative rate, the joint's largest excursion from the flat pose (strapdown)
  // must be positive about j_c, which flips both axes of the pair together (R0 does not change).
  // Otherwise the child's y points distal (from its proximal centre toward its distal centre, or
  // toward the IMU on a distal segment) and the parent's axis agrees with the parent's z (joint
  // axes of a finger are close to parallel).
  for (Finger f : kAllFingers) {
    if (!p.has_finger[static_cast<int>(f)]) continue;
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const int i = joint_index(f, k);
      if (js[i].relative.size() >= kMinHingeSamples) {
        std::vector<RelativeSample> rs = js[i].relative;
        set_flexion_angles(rs, p, i);
        double peak = 0.0;
        for (const RelativeSample& r : rs)
          if (std::abs(r.phi) > std::abs(peak)) peak = r.phi;
        if (peak < 0) {
          p.j_c[i] = -p.j_c[i];
          p.j_p[i] = -p.j_p[i];
        }
        continue;
      }
      const Vec3d d = k < 2 ? Vec3d(p.c_p[i + 1] - p.c_c[i]) : Vec3d(-p.c_c[i]);
      const Vec3d y = segment_axes_in_imu<double>(p.x[sensor_id(f, k)], p.j_c[i]).col(1);
      if (y.dot(d) < 0) p.j_c[i] = -p.j_c[i];
    }
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const int i = joint_index(f, k);
      if (js[i].relative.size() >= kMinHingeSamples) continue;
      if (p.j_p[i].dot(parent_R_imu_seg(p, f, k).col(2)) < 0) p.j_p[i] = -p.j_p[i];
    }
    p.tip_mm[static_cast<int>(f)] = segment_length_coefficient(f, 2) * p.L;
    p.a_c[joint_index(f, 0)] = p.x[sensor_id(f, 0)];
  }
  return p;
}

namespace {

struct Derived {
  std::vector<double> values;
};

/// The model quantities that get a standard deviation, as one vector: hand rotation (3), then
/// per finger: root centre (3) and per segment q_seg_imu (3), p_seg_imu (3), next_centre (3),
/// q_neutral (3), then the accelerometer bias of every IMU in the fit (3, m/s²), then its
/// accelerometer's S (6, dimensionless; 0 where not fitted). Rotations are
/// right-perturbation rotation vectors relative to `ref`, degrees.
std::vector<double> derived_vector(const FunctionalParams& p, const HandModel& ref) {
  const HandModel m = assemble_model(p);
  std::vector<double> v;
  auto push_rot = [&](const Quatd& q0, const Quatd& q) {
    const Vec3d d = quat_log<double>(q0.conjugate() * q) * kDegPerRad;
    for (int i = 0; i < 3; ++i) v.push_back(d[i]);
  };
  auto push_vec = [&](const Vec3d& a) {
    for (int i = 0; i < 3; ++i) v.push_back(a[i]);
  };
  push_rot(ref.hand_q_seg_imu, m.hand_q_seg_imu);
  for (Finger f : kAllFingers) {
    if (!m.has_finger(f)) continue;
    push_vec(m.finger(f).root_centre_mm);
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const SegmentModel& s = m.finger(f).segments[k];
      const SegmentModel& s0 = ref.finger(f).segments[k];
      push_rot(s0.q_seg_imu, s.q_seg_imu);
      push_vec(s.p_seg_imu_mm);
      push_vec(s.next_centre_mm);
      push_rot(ref.finger(f).joints[k].q_neutral, m.finger(f).joints[k].q_neutral);
    }
  }
  for (SensorId s = 0; s < kNumSensors; ++s)
    if (in_problem(p, s)) push_vec(p.acc_bias[s]);
  for (SensorId s = 0; s < kNumSensors; ++s)
    if (in_problem(p, s))
      for (int i = 0; i < 6; ++i) v.push_back(p.acc_sym[s][i]);
  return v;
}

Vec3d triple(const Eigen::VectorXd& sd, int& at) {
  const Vec3d v(sd[at], sd[at + 1], sd[at + 2]);
  at += 3;
  return v;
}

}  // namespace

HandModel fit_functional(const std::vector<CalibRecording>& recs, const FitOptions& o) {
  FunctionalDiagnostics diag;
  FunctionalParams p = initialise_functional(recs, o, &diag);
  std::array<JointSamples, kNumJoints> js;
  for (Finger f : kAllFingers)
    if (p.has_finger[static_cast<int>(f)])
      for (int k = 0; k < kSegmentsPerFinger; ++k)
        js[joint_index(f, k)] = collect_joint_samples(recs, f, k, o);

  if (o.refine) {
    // H's y about x: the lever arm hardly sees the middle MCP centre's position along the MCP
    // axis, the relative rate sees that axis well; start from the y for which the middle MCP
    // neutral is the population's splay (NeutralPrior then weighs both in the refinement).
    const int im = joint_index(Finger::kMiddle, 0);
    if (p.middle_defines_y && js[im].relative.size() >= kMinHingeSamples) {
      const Vec3d x0 = p.x[0].normalized();
      const Vec3d z = (p.j_p[im] - p.j_p[im].dot(x0) * x0).normalized();
      // z_H = Rx(-α0) applied to the axis direction in H; y = z × x.
      const double a0 = flat_pose_splay_rad(Finger::kMiddle, p.side);
      const Vec3d zH = Eigen::AngleAxisd(-a0, x0) * z;
      const Vec3d y = zH.cross(x0).normalized();
      Vec3d& c = p.c_p[im];
      const Vec3d c_perp = c - c.dot(x0) * x0;
      if (c_perp.norm() > 5.0 && c_perp.dot(y) > 0) {
        c = c.dot(x0) * x0 + c_perp.norm() * y;
      } else {
        // The lever arm did not see the centre (the hand did not turn): the regression's.
        const Vec3d c0 = root_centre_mm(Finger::kMiddle, p.side, o.prior_dims);
        c = c0.x() * x0 + c0.y() * y;
      }
    }
  }
  // The hand's accelerometer bias against the root centres: separable only where the hand
  // turned fast (docs/calibration.md, "Root centres: the hand shake").
  const double gamma_rms = root_lever_gamma_rms(js);
  const bool full_bias =
      o.acc_bias_full_model || (o.acc_bias_sigma_m_s2 > 0 && o.full_bias_min_gamma_s2 >= 0 &&
                                gamma_rms >= o.full_bias_min_gamma_s2);
  Sigmas sig;
  sig.hinge.fill(o.hinge_sigma_rad_s);
  sig.lever.fill(o.lever_sigma_m_s2);
  sig.universal.fill(0.01);
  std::array<Vec3d, kNumSensors> flat{};
  for (SensorId s = 0; s < kNumSensors; ++s)
    if (in_problem(p, s)) flat[s] = flat_mean_acc(recs, s).value_or(p.x[s] * o.data.gravity_m_s2);

  ceres::Solver::Options so = solver_options(o);
  // Every residual touches at most six small blocks: the normal equations are sparse.
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  // Stop when a step lowers the cost by less than 1e-8 of it (the identification steps use
  // 1e-12). Measured on a simulated full hand (docs/calibration.md, fit time): 63 → 39
  // iterations, 11.2 → 7.4 s, and the written model moves by ≤ 0.001° (q_seg_imu) and
  // ≤ 0.0001 mm (centres); the cost still falling then is in nuisance directions.
  so.function_tolerance = 1e-8;

  HandModel model = assemble_model(p);
  std::string summary_text = "identification steps only (refinement off)";
  double residual_rms = 0.0;
  bool have_cov = false;
  // derived_sd: what the uncertainty block carries (data noise and, with
  // systematic_in_covariance, the unmodelled sensor errors); noise_sd: the data noise alone, for
  // the verdicts (whether the recording excited a parameter).
  Eigen::VectorXd derived_sd, noise_sd;
  if (o.refine) {
    ceres::Solver::Summary summary;
    // Two passes: the first with the configured standard deviations, the second with those
    // measured from its residuals (robust, inflated for their correlation in time), so that the
    // weights against the priors and the covariance are honest.
    for (int pass = 0; pass < 2; ++pass) {
      // Without a middle finger, the second pass places H's y from the first pass's centres
      // (better than the initial ones the layout started from).
      if (pass == 1 && !p.middle_defines_y)
        if (const auto m = middle_centre_from_layout(p, p.has_finger)) p.y_ref = *m;
      for (int i = 0; i < kNumJoints; ++i)
        if (!js[i].relative.empty()) {
          set_flexion_angles(js[i].relative, p, i);
          set_neighbour_rates(js[i].relative, p, i);
        }
      // The soft tissue's neighbour terms only in the second pass (from the first's solution).
      FitOptions o_pass = o;
      if (pass == 0) o_pass.neighbour_tissue_sigma = 0.0;
      Refinement ref(p, js, o_pass, sig, flat, full_bias);
      // The first pass only measures the residuals' spread for the second, which starts where
      // it stops: half the iterations (a slowly converging subject took all 100 in it).
      ceres::Solver::Options so_pass = so;
      if (pass == 0) so_pass.max_num_iterations = std::max(1, so.max_num_iterations / 2);
      ceres::Solve(so_pass, &ref.problem, &summary);
      // Measured residual spread per joint.
      for (int i = 0; i < kNumJoints; ++i) {
        std::vector<double> eh, el;
        if (js[i].relative.size() >= kMinHingeSamples) {
          // Both components perpendicular to the axis, one sequence after the other.
          const Mat3d R0 = flat_R0(p, i);
          std::vector<double> second;
          for (const RelativeSample& h : js[i].relative) {
            const Vec3d g =
                relative_axis(h, p, i,
                              coupled_axis<double>(p.x[i + 1], p.j_c[i], p.pro_per_flex[i], h.phi,
                                                   p.tissue_drift[i])
                                  .normalized());
            const Vec3d e1 = g.unitOrthogonal(), e2 = g.cross(e1);
            const Vec3d u = relative_rate(h, R0, p, i);
            eh.push_back(u.dot(e1));
            second.push_back(u.dot(e2));
          }
          eh.insert(eh.end(), second.begin(), second.end());
        } else {
          for (const HingeSample& h : js[i].hinge)
            eh.push_back(h.w_p.cross(p.j_p[i]).norm() - h.w_c.cross(p.j_c[i]).norm());
        }
        {
          const bool none = i % 3 == 0 && !full_bias;
          const Vec3d bp = none ? Vec3d::Zero() : p.acc_bias[js[i].parent];
          const Vec3d bc = none ? Vec3d::Zero() : p.acc_bias[js[i].child];
          for (const LeverSample& l : js[i].lever)
            el.push_back((l.a_p - bp + l.G_p * (1e-3 * p.c_p[i])).norm() -
                         (l.a_c - bc + l.G_c * (1e-3 * p.c_c[i])).norm());
        }
        double sd, rho;
        residual_stats(eh, sd, rho);
        if (sd > 0) sig.hinge[i] = std::max(1e-6, sd * std::sqrt((1 + rho) / (1 - rho)));
        residual_stats(el, sd, rho);
        if (sd > 0) sig.lever[i] = std::max(1e-6, sd * std::sqrt((1 + rho) / (1 - rho)));
        if (js[i].universal.size() >= kMinHingeSamples) {
          const Mat3d R0 = flat_R0(p, i);
          const Vec3d a = p.a_c[i].normalized(), j = p.j_p[i].normalized();
          std::vector<double> eu;
          for (const OrientationSample& u : js[i].universal)
            eu.push_back(j.dot(u.D_p.transpose() * (R0 * (u.D_c * a))) - j.dot(R0 * a));
          residual_stats(eu, sd, rho);
          if (sd > 0) sig.universal[i] = std::max(1e-6, sd * std::sqrt((1 + rho) / (1 - rho)));
        }
      }
      if (pass == 1) {
        if (!p.middle_defines_y)
          if (const auto m = middle_centre_from_layout(p, p.has_finger)) p.y_ref = *m;
        summary_text = summary.BriefReport();
        const int nres = summary.num_residuals;
        residual_rms = nres > 0 ? std::sqrt(2.0 * summary.final_cost / nres) : 0.0;
        model = assemble_model(p);
        if (o.uncertainty) {
          ceres::Covariance::Options co;
          co.algorithm_type = ceres::SPARSE_QR;
          co.num_threads = 1;
          ceres::Covariance cov(co);
          std::vector<const double*> cblocks;
          int n = 0;
          for (std::size_t b = 0; b < ref.blocks.size(); ++b) {
            if (ref.problem.IsParameterBlockConstant(ref.blocks[b])) continue;
            cblocks.push_back(ref.blocks[b]);
            n += ref.block_sizes[b];
          }
          std::vector<std::pair<const double*, const double*>> pairs;
          for (std::size_t a = 0; a < cblocks.size(); ++a)
            for (std::size_t b = a; b < cblocks.size(); ++b)
              pairs.emplace_back(cblocks[a], cblocks[b]);
          const bool computed = cov.Compute(pairs, &ref.problem);
          if (computed) {
            Eigen::MatrixXd S(n, n);
            if (cov.GetCovarianceMatrix(cblocks, S.data())) {
              // Jacobian of the model quantities w.r.t. every ambient parameter coordinate.
              const std::vector<double> v0 = derived_vector(p, model);
              Eigen::MatrixXd Jd(v0.size(), n);
              int col = 0;
              for (const double* cb : cblocks) {
                const int sz = ref.block_sizes[std::find(ref.blocks.begin(), ref.blocks.end(), cb) -
                                               ref.blocks.begin()];
                for (int c = 0; c < sz; ++c, ++col) {
                  double* x = const_cast<double*>(cb) + c;
                  const double x0 = *x;
                  const double h = 1e-6 * std::max(1.0, std::abs(x0));
                  *x = x0 + h;
                  const std::vector<double> vp = derived_vector(p, model);
                  *x = x0 - h;
                  const std::vector<double> vm = derived_vector(p, model);
                  *x = x0;
                  for (std::size_t r = 0; r < v0.size(); ++r)
                    Jd(r, col) = (vp[r] - vm[r]) / (2 * h);
                }
              }
              // GetCovarianceMatrix is row-major; S is symmetric so the layout does not matter.
              Eigen::MatrixXd Sd = Jd * S * Jd.transpose();
              noise_sd = Sd.diagonal().cwiseMax(0.0).cwiseSqrt();
              if (o.systematic_in_covariance) {
                const Eigen::MatrixXd JY = Jd * systematic_response(ref, cblocks, n);
                Sd += JY * JY.transpose();
              }
              derived_sd = Sd.diagonal().cwiseMax(0.0).cwiseSqrt();
              have_cov = true;
            }
          }
        }
      }
    }
  }
  // Fingertips of the thumb and the index from the pinches (pinch.h), the rest of the model held.
  std::optional<PinchFit> pinch;
  std::string contacts_what = " pinch contacts";  // in the verdicts
  {
    const HandDimensions dims{p.L, p.B};
    const std::array<double, 2> prior{segment_length_coefficient(Finger::kThumb, 2) * p.L,
                                      segment_length_coefficient(Finger::kIndex, 2) * p.L};
    const std::array<double, 2> prior_sd{segment_length_sd_mm(Finger::kThumb, 2, dims),
                                         segment_length_sd_mm(Finger::kIndex, 2, dims)};
    std::optional<Vec3d> cmc_sd;
    if (o.pinch_root_centres) cmc_sd = root_centre_sd_mm(Finger::kThumb, o.prior_dims);
    // Where no recording labels a contact, the pinches are found by the model so far (pinch.h,
    // detect_contacts).
    const bool any_contact = std::any_of(recs.begin(), recs.end(), [](const CalibRecording& r) {
      return !r.spans("contact").empty();
    });
    const bool detect = !any_contact && o.detect_contacts;
    std::vector<std::vector<PhaseSpan>> detected;
    if (detect) {
      for (const CalibRecording& r : recs) detected.push_back(detect_contacts(r, model, prior));
      contacts_what = " detected pinch contacts";
    }
    pinch = fit_pinch_tips(recs, model, prior, prior_sd, 3.0, cmc_sd, detect ? &detected : nullptr);
    if (pinch && pinch->consistent) {
      p.tip_mm[static_cast<int>(Finger::kThumb)] = pinch->tip_mm[0];
      p.tip_mm[static_cast<int>(Finger::kIndex)] = pinch->tip_mm[1];
      if (pinch->cmc_fitted)  // root_centre_mm = R_H_imu c_p of the root joint (assemble_model)
        p.c_p[joint_index(Finger::kThumb, 0)] += hand_R_imu_H(p) * pinch->cmc_shift_mm;
      model = assemble_model(p);
    }
  }
  for (int i = 0; i < kNumJoints; ++i) {
    if (!p.has_finger[i / 3]) continue;
    auto rms_hinge = [&](const std::vector<HingeSample>& hs) {
      double ss = 0;
      for (const HingeSample& h : hs) {
        const double e = h.w_p.cross(p.j_p[i]).norm() - h.w_c.cross(p.j_c[i]).norm();
        ss += e * e;
      }
      return hs.empty() ? 0.0 : std::sqrt(ss / hs.size());
    };
    diag.on_hinge_rms_rad_s[i] = rms_hinge(js[i].hinge);
    // Either sign of the parent axis: a joint that did not bend fits some axis pair related by
    // its fixed rotation, whose relative sign the sign rules need not have kept.
    double ss_minus = 0.0, ss_plus = 0.0;
    for (const HingeSample& h : js[i].hinge) {
      const double a = p.j_c[i].dot(h.w_c), b = p.j_p[i].dot(h.w_p);
      ss_minus += (a - b) * (a - b);
      ss_plus += (a + b) * (a + b);
    }
    diag.flex_rate_rms_rad_s[i] =
        js[i].hinge.empty() ? 0.0 : std::sqrt(std::min(ss_minus, ss_plus) / js[i].hinge.size());
    diag.off_hinge_rms_rad_s[i] = rms_hinge(js[i].hinge_other);
  }
  diag.residual_rms = residual_rms;
  diag.solver_summary = summary_text;

  // Uncertainty block and verdicts.
  FitReport report;
  report.method = "functional";
  for (const CalibRecording& r : recs) report.inputs.push_back(r.name);
  report.residual_rms = residual_rms;
  report.solver_summary = summary_text;
  ModelUncertainty unc;
  auto verdict = [&](const std::string& path, Verdict v, const std::string& why) {
    report.verdicts.push_back({path, v, why});
  };
  auto rot_verdict = [&](const std::string& path, const Vec3d& sd_deg, const std::string& what) {
    const double worst = sd_deg.maxCoeff();
    if (worst > o.not_excited_rotation_deg)
      verdict(path, Verdict::kNotExcited, what + ": sd " + fmt(worst) + " deg");
    else if (worst > o.weak_rotation_deg)
      verdict(path, Verdict::kWeak, what + ": sd " + fmt(worst) + " deg");
    else
      verdict(path, Verdict::kIdentified, "sd " + fmt(worst) + " deg");
  };
  // `source`, when given, opens every text: where the value came from.
  auto prior_verdict = [&](const std::string& path, double post, double prior,
                           const std::string& why_not, const std::string& source = "") {
    const double ratio = prior > 0 ? post / prior : 0.0;
    const std::string lead = source.empty() ? "" : source + ": ";
    const std::string sds = "sd " + fmt(post) + " mm, prior " + fmt(prior) + " mm";
    if (ratio > o.not_excited_ratio)
      verdict(path, Verdict::kNotExcited, lead + why_not + ": " + sds);
    else if (ratio > o.weak_ratio)
      verdict(path, Verdict::kWeak, lead + "little beyond the prior: " + sds);
    else
      verdict(path, Verdict::kIdentified, source.empty() ? "sd " + fmt(post) + " mm" : lead + sds);
  };
  int at = 0;
  // The data-noise sd of the triple that starts at a0 (verdicts).
  auto noise3 = [&](int a0) { return Vec3d(noise_sd.segment<3>(a0)); };
  // Without a middle finger H's y about x is the layout's assumption (section 4 above): its
  // spread joins the uncertainty, and the verdict cannot be "identified".
  const double layout_sd_deg = layout_heading_sd_rad(p) * kDegPerRad;
  const std::string no_middle =
      "no middle finger: H's y placed by the anthropometric layout of the other MCP centres, "
      "not measured: sd " +
      fmt(layout_sd_deg) + " deg about H's x";
  if (have_cov) {
    const int a0 = at;
    Vec3d sd = triple(derived_sd, at);
    if (!p.middle_defines_y) {
      // The layout is fitted to the other root centres: when the recording excited none of them
      // (their sd near the prior's), H's heading is the priors' own and not determined at all
      // (a recording that ends before the hand shake put it 104 deg off). Then the sd about x
      // is that of a uniform angle, 180/√3 deg. derived_vector's order: the hand's 3, then per
      // present finger its root centre's 3 and 12 per segment.
      bool any_root_seen = false;
      int at_finger = 3;
      for (Finger f : kAllFingers) {
        if (!p.has_finger[static_cast<int>(f)]) continue;
        const bool used =
            f != Finger::kThumb || !(p.has_finger[1] || p.has_finger[3] || p.has_finger[4]);
        const Vec3d ratio = noise3(at_finger).cwiseQuotient(root_centre_sd_mm(f, o.prior_dims));
        if (used && ratio.maxCoeff() <= o.not_excited_ratio) any_root_seen = true;
        at_finger += 3 + 12 * kSegmentsPerFinger;
      }
      const double heading_sd_deg = any_root_seen ? layout_sd_deg : 180.0 / std::sqrt(3.0);
      const Vec3d x = p.x[kHandSensor].normalized();
      for (int c = 0; c < 3; ++c) sd[c] = std::hypot(sd[c], heading_sd_deg * x[c]);
      if (any_root_seen)
        verdict("hand.q_seg_imu", Verdict::kWeak, no_middle);
      else
        verdict("hand.q_seg_imu", Verdict::kNotExcited,
                "no middle finger, and the recording excited none of the other MCP centres: H's "
                "y about x is not determined (sd " +
                    fmt(heading_sd_deg) + " deg, a uniform angle)");
    } else {
      rot_verdict("hand.q_seg_imu", noise3(a0), "hand frame poorly determined");
    }
    unc.hand_q_seg_imu_deg = sd;
  } else if (!p.middle_defines_y) {
    verdict("hand.q_seg_imu", Verdict::kWeak, no_middle);
  }
  for (Finger f : kAllFingers) {
    const int fi = static_cast<int>(f);
    if (!p.has_finger[fi]) continue;
    const std::string base = "fingers." + std::string(finger_name(f));
    FingerUncertainty fu;
    const HandDimensions& d0 = o.prior_dims;
    const std::string root_j = std::string(joint_part_name(f, 0));
    if (have_cov) {
      const int a0 = at;
      fu.root_centre_mm = triple(derived_sd, at);
      const Vec3d rsd = root_centre_sd_mm(f, d0);
      const Vec3d vr = noise3(a0);
      int ax = 0;
      vr.cwiseQuotient(rsd).maxCoeff(&ax);
      const int i0 = joint_index(f, 0);
      const std::string why =
          diag.parent_peak_rad_s[i0] < 1.0
              ? "the hand did not rotate: " + root_j + " centre from the prior"
              : "lever arm weakly excited: " + root_j + " centre near the prior";
      if (f == Finger::kThumb && pinch && pinch->consistent && pinch->cmc_fitted) {
        // The pinch fit's posterior (its prior the regression's spread) replaces the sd; the
        // contacts place the CMC against the index MCP centre, which the pinch fit holds, so
        // that centre's own sd adds (derived_vector's order: the thumb's 3 + 12 per segment,
        // then the index's root centre).
        int at_index = a0 + 3 + 12 * kSegmentsPerFinger;
        const Vec3d index_sd = triple(derived_sd, at_index);
        const Vec3d cmc_sd = (pinch->cmc_sd_mm.array().square() + index_sd.array().square()).sqrt();
        fu.root_centre_mm = cmc_sd;
        cmc_sd.cwiseQuotient(rsd).maxCoeff(&ax);
        prior_verdict(base + ".root_centre_mm", cmc_sd[ax], rsd[ax], "cmc centre near the prior",
                      "from " + std::to_string(pinch->contacts) + contacts_what +
                          ", against the index mcp centre");
      } else {
        prior_verdict(base + ".root_centre_mm", vr[ax], rsd[ax], why);
      }
    }
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const int i = joint_index(f, k);
      const std::string seg = base + ".segments." + std::string(segment_part_name(f, k));
      const std::string jn = base + ".joints." + std::string(joint_part_name(f, k));
      const std::string jname =
          std::string(finger_name(f)) + " " + std::string(joint_part_name(f, k));
      const bool moved =
          diag.hinge_samples[i] >= kMinHingeSamples && diag.flex_rate_rms_rad_s[i] >= 0.2;
      if (have_cov) {
        SegmentUncertainty& su = fu.segments[k];
        const int a0 = at;
        su.q_seg_imu_deg = triple(derived_sd, at);
        su.p_seg_imu_mm = triple(derived_sd, at);
        su.next_centre_mm = triple(derived_sd, at);
        fu.joints_q_neutral_deg[k] = triple(derived_sd, at);
        if (!moved)
          verdict(seg + ".q_seg_imu", Verdict::kNotExcited,
                  "no flexion of " + jname + " in the recording: flexion axis not identified");
        else
          rot_verdict(seg + ".q_seg_imu", noise3(a0), "flexion axis poorly determined");
        prior_verdict(
            seg + ".p_seg_imu_mm", noise3(a0 + 3).norm(),
            Vec3d(o.mounting_sigma_mm[0], o.mounting_sigma_mm[1], o.axis_offset_sigma_mm).norm(),
            "no lever-arm excitation of " + jname + ": IMU position from the prior");
        const double len_prior = segment_length_sd_mm(f, k, d0);
        const Vec3d nc = model.finger(f).segments[k].next_centre_mm;
        const double len_sd = std::abs(nc.normalized().dot(noise3(a0 + 6)));
        const int pf = f == Finger::kThumb ? 0 : (f == Finger::kIndex ? 1 : -1);
        if (k == 2 && pinch && !pinch->consistent && pf >= 0) {
          verdict(seg + ".next_centre_mm", Verdict::kNotExcited,
                  "the " + std::to_string(pinch->contacts) + contacts_what +
                      " disagree with the fitted chain (tip-to-tip RMS " +
                      fmt(pinch->residual_rms_mm) +
                      " mm, lengths beyond 3 regression sd): fingertip length from the regression "
                      "prior");
        } else if (k == 2 && pinch && pf >= 0) {
          // The pinch fit's own standard deviation replaces the prior's along the bone.
          (*su.next_centre_mm)[1] = pinch->sd_mm[pf];
          const std::string seen = "from " + std::to_string(pinch->contacts) + contacts_what +
                                   " (tip-to-tip RMS " + fmt(pinch->residual_rms_mm) + " mm)";
          const double ratio = pinch->sd_mm[pf] / len_prior;
          if (ratio > o.not_excited_ratio)
            verdict(seg + ".next_centre_mm", Verdict::kNotExcited,
                    "fingertip length " + seen + ", no better than the regression prior: sd " +
                        fmt(pinch->sd_mm[pf]) + " mm, prior " + fmt(len_prior) + " mm");
          else if (ratio > o.weak_ratio)
            verdict(seg + ".next_centre_mm", Verdict::kWeak,
                    "fingertip length " + seen + ", little beyond the prior: sd " +
                        fmt(pinch->sd_mm[pf]) + " mm, prior " + fmt(len_prior) + " mm");
          else
            verdict(seg + ".next_centre_mm", Verdict::kIdentified,
                    "fingertip length " + seen + ": sd " + fmt(pinch->sd_mm[pf]) + " mm");
        } else if (k == 2)
          verdict(seg + ".next_centre_mm", Verdict::kNotExcited,
                  pf >= 0 ? "no pinch in the recording: fingertip length from the regression prior"
                          : "fingertip length from the regression prior (a pinch fits only the "
                            "thumb and the index)");
        else
          prior_verdict(seg + ".next_centre_mm", len_sd, len_prior,
                        "segment length from the regression prior");
        if (!moved)
          verdict(jn + ".q_neutral", Verdict::kNotExcited,
                  "no flexion of " + jname + ": neutral not identified");
        else
          rot_verdict(jn + ".q_neutral", noise3(a0 + 9),
                      k == 0 ? "the hand did not rotate during flexion" : "axis poorly determined");
      } else {
        // No covariance (rank-deficient: some direction is fixed neither by the data nor by a
        // prior): verdicts from the excitation alone.
        const std::string nocov = "no sd: the covariance is rank-deficient";
        if (!moved)
          verdict(seg + ".q_seg_imu", Verdict::kNotExcited,
                  "no flexion of " + jname + " in the recording: flexion axis not identified");
        else
          verdict(seg + ".q_seg_imu", Verdict::kIdentified,
                  "flexion of " + jname + " seen (RMS rate " + fmt(diag.flex_rate_rms_rad_s[i]) +
                      " rad/s); " + nocov);
        const bool lever = diag.lever_samples[i] >= kMinLeverSamples;
        verdict(seg + ".p_seg_imu_mm", lever ? Verdict::kWeak : Verdict::kNotExcited,
                lever ? nocov
                      : "no lever-arm excitation of " + jname + ": IMU position from the prior");
        if (k == 0) {
          const bool hand_turned = diag.parent_peak_rad_s[i] >= 1.0;
          verdict(base + ".root_centre_mm", hand_turned ? Verdict::kWeak : Verdict::kNotExcited,
                  hand_turned ? nocov
                              : "the hand did not rotate: " + root_j + " centre from the prior");
        }
      }
      if (k == 0) {
        // The root joint's abduction axis is the child's x (SPEC §2); abduction shows as motion
        // off the hinge outside the flex phases.
        const double off = diag.off_hinge_rms_rad_s[i], on = diag.on_hinge_rms_rad_s[i];
        if (js[i].hinge_other.size() < kMinHingeSamples || off < 3.0 * std::max(on, 0.02))
          verdict(jn + ".abduction_axis", Verdict::kNotExcited,
                  "no abduction in the recording: " + jname +
                      " abduction axis not identified (taken as the segment's dorsal axis)");
        else
          verdict(jn + ".abduction_axis", Verdict::kIdentified,
                  "abduction seen (off-hinge rate " + fmt(off, 3) +
                      " rad/s); axis is the "
                      "segment's dorsal axis by SPEC §2");
      }
    }
    if (have_cov) unc.fingers[fi] = fu;
  }
  // Accelerometer biases: written where fitted as such (full_bias), with their sd in the
  // uncertainty block (intrinsics.<sensor>.acc_bias_m_s2) and in the verdict.
  if (o.refine && o.acc_bias_sigma_m_s2 > 0) {
    double nuisance_sd_max = 0.0;
    for (SensorId s = 0; s < kNumSensors; ++s) {
      if (!in_problem(p, s)) continue;
      const std::string path = "intrinsics." + sensor_name(s) + ".acc_bias_m_s2";
      // The verdict on the data-noise sd; the text also gives the sd with the unmodelled sensor
      // errors where they differ.
      const int a0 = at;
      const Vec3d total = have_cov ? triple(derived_sd, at) : Vec3d::Zero();
      const Vec3d sd = have_cov ? noise3(a0) : Vec3d::Zero();
      std::string sds = "sd [" + fmt(sd[0], 3) + ", " + fmt(sd[1], 3) + ", " + fmt(sd[2], 3) +
                        "] m/s^2, prior " + fmt(o.acc_bias_sigma_m_s2, 3) + " m/s^2";
      if (have_cov && o.systematic_in_covariance)
        sds += "; with the unmodelled sensor errors [" + fmt(total[0], 3) + ", " +
               fmt(total[1], 3) + ", " + fmt(total[2], 3) + "] m/s^2";
      if (!full_bias) {
        // One verdict for all IMUs below: the offsets are not model parameters.
        if (s != kHandSensor) nuisance_sd_max = std::max(nuisance_sd_max, sd.maxCoeff());
        continue;
      }
      model.intrinsics[s].acc_bias_m_s2 = p.acc_bias[s];
      if (have_cov) unc.intrinsics[s].acc_bias_m_s2 = total;
      if (!have_cov) {
        verdict(path, Verdict::kWeak, "no sd: the covariance is rank-deficient");
        continue;
      }
      const double ratio = sd.maxCoeff() / o.acc_bias_sigma_m_s2;
      bool lever = false;
      for (int i = 0; i < kNumJoints; ++i)
        if (p.has_finger[i / 3] && (js[i].parent == s || js[i].child == s) &&
            js[i].lever.size() >= kMinLeverSamples)
          lever = true;
      if (ratio > o.not_excited_ratio)
        verdict(path, Verdict::kNotExcited,
                std::string(lever ? "the IMU did not turn enough against gravity and its "
                                    "neighbours"
                                  : "no lever-arm samples of the IMU") +
                    ": bias from the prior (0): " + sds);
      else if (ratio > o.weak_ratio)
        verdict(path, Verdict::kWeak, "little beyond the prior in some axis: " + sds);
      else
        verdict(path, Verdict::kIdentified, sds);
    }
    if (!full_bias)
      verdict("intrinsics.acc_bias_m_s2", Verdict::kNotExcited,
              "not written: fitted only as an offset per finger IMU in the finger joints' lever "
              "arms (sd up to " +
                  (have_cov ? fmt(nuisance_sd_max, 3) + " m/s^2" : std::string("unknown")) +
                  ", prior " + fmt(o.acc_bias_sigma_m_s2, 3) +
                  " m/s^2), which their norms cannot tell from the accelerometers' scale and "
                  "misalignment errors; the hand IMU's is not fitted: the hand turned too "
                  "slowly to tell it from the root centres (RMS |Gamma_H| " +
                  fmt(gamma_rms, 1) + " s^-2, " +
                  (o.full_bias_min_gamma_s2 >= 0
                       ? "below " + fmt(o.full_bias_min_gamma_s2, 1) +
                             "; a hand shake in the calibration gives it"
                       : std::string("FitOptions::full_bias_min_gamma_s2 < 0: never")) +
                  "). FitOptions::acc_bias_full_model fits the biases regardless");
    else
      verdict("intrinsics.acc_bias_m_s2", Verdict::kIdentified,
              std::string(o.acc_bias_full_model
                              ? "the biases fitted as such (FitOptions::acc_bias_full_model)"
                              : "the biases fitted as such, the hand turned fast enough to tell "
                                "the hand IMU's from the root centres (RMS |Gamma_H| " +
                                    fmt(gamma_rms, 1) + " s^-2)") +
                  "; each IMU's verdict under intrinsics.<sensor>.acc_bias_m_s2");
    // Accelerometer scale and misalignment (fits_acc_scale): T = I + S into the model and the
    // bias into the raw axes (corrected = T (raw - bias), so bias = T⁻¹ b).
    const bool sym = acc_scale_in_fit(o, full_bias);
    const double mis_prior = o.acc_misalignment_sd_rad / std::sqrt(2.0);
    for (SensorId s = 0; s < kNumSensors; ++s) {
      if (!in_problem(p, s)) continue;
      const int a0 = at;
      if (have_cov) at += 6;
      if (!sym || !fits_acc_scale(p, o, s)) continue;
      const std::string path = "intrinsics." + sensor_name(s) + ".acc_scale_misalignment";
      const Mat3d T = acc_correction(p.acc_sym[s]);
      const Mat3d Tinv = T.inverse();
      model.intrinsics[s].acc_scale_misalignment = T;
      model.intrinsics[s].acc_bias_m_s2 = Vec3d(Tinv * p.acc_bias[s]);
      if (!have_cov) {
        verdict(path, Verdict::kWeak, "no sd: the covariance is rank-deficient");
        continue;
      }
      const auto it = unc.intrinsics.find(s);
      if (it != unc.intrinsics.end() && it->second.acc_bias_m_s2) {
        const Vec3d sd = *it->second.acc_bias_m_s2;
        const Mat3d c = Tinv * sd.cwiseAbs2().asDiagonal() * Tinv.transpose();
        it->second.acc_bias_m_s2 = Vec3d(c.diagonal().cwiseSqrt());
      }
      const Vec3d sd_scale = noise_sd.segment<3>(a0), sd_mis = noise_sd.segment<3>(a0 + 3);
      const double ratio =
          std::max(sd_scale.maxCoeff() / o.acc_scale_sd, sd_mis.maxCoeff() / mis_prior);
      const std::string sds = "sd of the scale factors [" + fmt(sd_scale[0], 4) + ", " +
                              fmt(sd_scale[1], 4) + ", " + fmt(sd_scale[2], 4) + "] (prior " +
                              fmt(o.acc_scale_sd, 4) + "), off the diagonal [" + fmt(sd_mis[0], 4) +
                              ", " + fmt(sd_mis[1], 4) + ", " + fmt(sd_mis[2], 4) + "] (prior " +
                              fmt(mis_prior, 4) +
                              "); the symmetric part only (the norms of the lever arms do not see "
                              "a rotation of the axes)";
      if (ratio > o.not_excited_ratio)
        verdict(path, Verdict::kNotExcited,
                "the IMU did not turn enough against gravity and its neighbours: " + sds);
      else if (ratio > o.weak_ratio)
        verdict(path, Verdict::kWeak, "little beyond the prior in some entry: " + sds);
      else
        verdict(path, Verdict::kIdentified, sds);
    }
  }
  if (have_cov) model.uncertainty = unc;
  model.fit = report;
  if (!recs.front().meta.subject.empty()) model.subject = recs.front().meta.subject;
  return model;
}

}  // namespace handkin::calib
