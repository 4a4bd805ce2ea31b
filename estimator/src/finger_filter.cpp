#include "handkin/estimator/finger_filter.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace handkin {
namespace {

constexpr double kMmToM = 1e-3;
constexpr double kGravity = 9.81;

/// Index of the bias block of sensor s in the error state (in 3-blocks).
constexpr int bias_block(int s) { return 3 + s; }

/// Below this squared angle (0.25 rad) exp and Jr use their Taylor series (truncation error
/// < 1e-12 relative), which saves the trigonometry at the small rotations of one step.
constexpr double kSeriesAngleSq = 0.0625;

/// exp(theta) as a quaternion (model/rotation.h quat_exp, series at small angles).
Quatd exp_step(const Vec3d& theta) {
  const double a2 = theta.squaredNorm();
  if (a2 >= kSeriesAngleSq) return quat_exp<double>(theta);
  // cos(a/2) and sin(a/2)/a in powers of x = a^2 / 4.
  const double x = 0.25 * a2;
  const double w = 1.0 - x / 2.0 * (1.0 - x / 12.0 * (1.0 - x / 30.0 * (1.0 - x / 56.0)));
  const double sa = 0.5 * (1.0 - x / 6.0 * (1.0 - x / 20.0 * (1.0 - x / 42.0 * (1.0 - x / 72.0))));
  return Quatd(w, sa * theta.x(), sa * theta.y(), sa * theta.z());
}

/// Right Jacobian Jr(theta) = I - (1 - cos a)/a^2 [theta]x + (a - sin a)/a^3 [theta]x^2
/// (model/rotation.h right_jacobian, series at small angles).
Mat3d jr_step(const Vec3d& theta) {
  const double a2 = theta.squaredNorm();
  if (a2 >= kSeriesAngleSq) return right_jacobian<double>(theta);
  const double c1 =
      0.5 * (1.0 - a2 / 12.0 * (1.0 - a2 / 30.0 * (1.0 - a2 / 56.0 * (1.0 - a2 / 90.0))));
  const double c2 =
      (1.0 - a2 / 20.0 * (1.0 - a2 / 42.0 * (1.0 - a2 / 72.0 * (1.0 - a2 / 110.0)))) / 6.0;
  const Mat3d K = skew(theta);
  // [theta]x^2 = theta theta^T - a^2 I.
  Mat3d J = c2 * (theta * theta.transpose());
  J.diagonal().array() += 1.0 - c2 * a2;
  J -= c1 * K;
  return J;
}

/// What one step needs of each sensor's rotation theta_s: exp(theta_s), its matrix and Jr.
struct StepRotations {
  std::array<Quatd, kFingerSensors> e;
  std::array<Mat3d, kFingerSensors> R;
  std::array<Mat3d, kFingerSensors> Jr;
  explicit StepRotations(const std::array<Vec3d, kFingerSensors>& theta) {
    for (int s = 0; s < kFingerSensors; ++s) {
      e[s] = exp_step(theta[s]);
      R[s] = e[s].toRotationMatrix();
      Jr[s] = jr_step(theta[s]);
    }
  }
};

/// The rotation blocks of Phi and G for joint j (see transition()): Phi_jj = Rc^T,
/// Bp = Rc^T R_j^T Jl(theta_j) dt with Jl(theta) = Jr(theta)^T, Bc = -Jr(theta_{j+1}) dt.
void joint_blocks(const StepRotations& r, const Quatd& q_j, int j, double dt, Mat3d* RcT, Mat3d* Bp,
                  Mat3d* Bc) {
  *RcT = r.R[j + 1].transpose();
  const Mat3d RjT = q_j.toRotationMatrix().transpose();
  *Bp = (*RcT * RjT) * (r.Jr[j].transpose() * dt);
  *Bc = -dt * r.Jr[j + 1];
}

}  // namespace

FingerGeometry FingerGeometry::from_model(const HandModel& model, Finger f) {
  const FingerModel& finger = model.finger(f);
  FingerGeometry g;
  g.thumb = f == Finger::kThumb;
  for (int s = 0; s < kFingerSensors; ++s) {
    const auto it = model.intrinsics.find(s == 0 ? kHandSensor : sensor_id(f, s - 1));
    g.gyr_calibrated[s] =
        it != model.intrinsics.end() && it->second.gyr_scale_misalignment.has_value();
  }
  g.root_centre_mm = finger.root_centre_mm;
  g.p_seg_imu_mm[0] = Vec3d::Zero();  // H's origin is the hand IMU's origin (SPEC §2)
  for (int k = 0; k < 3; ++k) {
    g.joint_in_parent_mm[k] =
        k == 0 ? finger.root_centre_mm : finger.segments[k - 1].next_centre_mm;
    g.p_seg_imu_mm[k + 1] = finger.segments[k].p_seg_imu_mm;
    g.q_neutral[k] = finger.joints[k].q_neutral.normalized();
    g.next_centre_mm[k] = finger.segments[k].next_centre_mm;
  }
  return g;
}

FingerFilter::FingerFilter(const FingerGeometry& geometry, const FingerFilterParams& params)
    : g_(geometry), p_(params) {
  for (auto& b : s_.bias_rad_s) b.setZero();
  for (auto& w : s_.gyr_last_rad_s) w.setZero();
  for (auto& a : s_.alpha_rad_s2) a.setZero();
}

Quatd FingerFilter::q_H_seg(int k) const {
  Quatd q = s_.q[0];
  for (int i = 1; i <= k; ++i) q = q * s_.q[i];
  return q;
}

// ---------------------------------------------------------------------------------------------
// Models

void FingerFilter::propagate(std::array<Quatd, 3>& q,
                             const std::array<Vec3d, kFingerSensors>& theta) {
  // q_pc' = exp(theta_p)^-1 q_pc exp(theta_c): each body turns by theta in its own axes.
  const StepRotations r(theta);
  for (int j = 0; j < 3; ++j) q[j] = (r.e[j].conjugate() * q[j] * r.e[j + 1]).normalized();
}

void FingerFilter::transition(const std::array<Quatd, 3>& q,
                              const std::array<Vec3d, kFingerSensors>& theta, double dt,
                              FingerMat* Phi, Eigen::Matrix<double, 9, 12>* G) {
  if (Phi) Phi->setIdentity();
  if (G) G->setZero();
  const StepRotations r(theta);
  for (int j = 0; j < 3; ++j) {
    Mat3d RcT, Bp, Bc;
    joint_blocks(r, q[j], j, dt, &RcT, &Bp, &Bc);
    if (Phi) {
      Phi->block<3, 3>(3 * j, 3 * j) = RcT;
      Phi->block<3, 3>(3 * j, 3 * bias_block(j)) = Bp;
      Phi->block<3, 3>(3 * j, 3 * bias_block(j + 1)) = Bc;
    }
    if (G) {
      G->block<3, 3>(3 * j, 3 * j) = Bp;
      G->block<3, 3>(3 * j, 3 * (j + 1)) = Bc;
    }
  }
}

Vec3d FingerFilter::acc_pair_model(const Quatd& q_j, const Vec3d& f_child, Mat3d* H) {
  const Mat3d R = q_j.toRotationMatrix();
  // R (I + [d]x) f = R f - R [f]x d.
  if (H) *H = -R * skew(f_child);
  return R * f_child;
}

Vec3d FingerFilter::mag_pair_model(const std::array<Quatd, 3>& q, const Vec3d& m_tip,
                                   std::array<Mat3d, 3>* H) {
  // m_H = R0 R1 R2 m_D; perturbing R_j on the right: d/d dtheta_j = -R_H_cj [R_cj_D m_D]x with
  // R_H_cj = R0..Rj (the child of joint j in H) and R_cj_D = R_{j+1}..R2.
  const Mat3d R0 = q[0].toRotationMatrix(), R1 = q[1].toRotationMatrix(),
              R2 = q[2].toRotationMatrix();
  const Vec3d m2 = m_tip, m1 = R2 * m2, m0 = R1 * m1;
  if (H) {
    const Mat3d R01 = R0 * R1;
    (*H)[0] = -R0 * skew(m0);
    (*H)[1] = -R01 * skew(m1);
    (*H)[2] = -R01 * R2 * skew(m2);
  }
  return R0 * m0;
}

Vec3d FingerFilter::joint_angle_model(const Quatd& q_neutral, const Quatd& q_j, Mat3d* H) {
  const Mat3d M = (q_neutral.conjugate() * q_j).toRotationMatrix();
  const CardanZXY<double> c = to_cardan_zxy(M);
  if (H) {
    // Body rate of R = Rz(a) Rx(b) Ry(c) (child axes): w = E [a', b', c']^T with
    //   E = [Ry^T Rx^T e_z, Ry^T e_x, e_y] = [[-sc cb, cc, 0], [sb, 0, 1], [cc cb, sc, 0]];
    // a right perturbation dtheta is such a rate over unit time: d(angles) = E^-1 dtheta.
    const double sb = std::sin(c.abd), cb = std::cos(c.abd), sc = std::sin(c.pro),
                 cc = std::cos(c.pro);
    if (std::abs(cb) < 1e-6) {
      H->setZero();  // gimbal lock: the angles are not differentiable; skip the constraint
    } else {
      // Closed-form inverse (det E = -cb): rows give d flex, d abd, d pro.
      Mat3d Einv;
      Einv << -sc / cb, 0.0, cc / cb,  //
          cc, 0.0, sc,                 //
          sc * sb / cb, 1.0, -cc * sb / cb;
      *H = Einv;
    }
  }
  return Vec3d(c.flex, c.abd, c.pro);
}

// ---------------------------------------------------------------------------------------------
// Filter

void FingerFilter::step(const FingerInput& in) {
  if (s_.initialised && in.t_ns < s_.t_ns) {
    throw std::invalid_argument("FingerFilter::step: time went backwards (" +
                                std::to_string(in.t_ns) + " ns after " + std::to_string(s_.t_ns) +
                                " ns)");
  }
  auto& d = s_.diagnostics;
  d.acc_accepted_step = d.acc_rejected_step = 0;
  d.mag_used_step = d.mag_rejected_step = false;
  d.clipped_step = false;
  for (int s = 0; s < kFingerSensors; ++s) d.clipped_step |= in.has_gyr[s] && in.gyr_clipped[s];
  if (!s_.initialised) {
    initialise_(in);
    return;
  }
  ++d.steps;
  if (d.clipped_step) ++d.clipped_steps;
  time_update_(in);
  rest_update_(in);
  acc_updates_(in);
  mag_update_(in);
  bool any_acc = false;
  for (int s = 0; s < kFingerSensors; ++s) any_acc |= in.has_acc[s];
  if (p_.constraints_every_instant || any_acc) constraint_updates_();
  // The updates' P - U U^T is symmetric but for the last bits of the vectorised sums: mirror
  // the lower triangle once per step (not after every update).
  s_.P.triangularView<Eigen::StrictlyUpper>() = s_.P.transpose();
}

Vec3d FingerFilter::at_joint_(int s, int j, const Vec3d& f_imu, double* dyn) const {
  if (dyn) *dyn = 0.0;
  if (!p_.acc_lever_arm) return f_imu;
  // Lever arm from the joint centre to the IMU in the body's axes, m.
  const Vec3d r =
      (s == j ? (g_.p_seg_imu_mm[s] - g_.joint_in_parent_mm[j]) : g_.p_seg_imu_mm[s]) * kMmToM;
  const Vec3d w = s_.gyr_last_rad_s[s] - s_.bias_rad_s[s];
  const Vec3d& a = s_.alpha_rad_s2[s];
  const Vec3d c = a.cross(r) + w.cross(w.cross(r));
  if (dyn) *dyn = c.norm();
  return f_imu - c;
}

void FingerFilter::initialise_(const FingerInput& in) {
  for (int s = 0; s < kFingerSensors; ++s)
    if (!in.has_gyr[s] || !in.has_acc[s]) return;  // wait for a complete instant
  for (int s = 0; s < kFingerSensors; ++s) {
    s_.gyr_last_rad_s[s] = in.gyr_rad_s[s];
    s_.alpha_rad_s2[s].setZero();
    s_.bias_rad_s[s].setZero();
    s_.clipped_last[s] = in.gyr_clipped[s];
  }
  // Per joint, the free Cardan angles that best turn the child's specific force onto the
  // parent's (both moved to the joint); the constrained angles are 0. A grid search then
  // Gauss-Newton; a small prior on abduction resolves the rotation about gravity.
  for (int j = 0; j < 3; ++j) {
    const Vec3d fp = at_joint_(j, j, in.acc_m_s2[j]);
    const Vec3d fc = at_joint_(j + 1, j, in.acc_m_s2[j + 1]);
    const Vec3d u = g_.q_neutral[j].conjugate() * fp.normalized();
    const Vec3d v = fc.normalized();
    const bool two_dof = (j == 0);
    const double prior = 0.05;
    auto cost = [&](double a, double b) {
      const Vec3d r = rot_z(a) * rot_x(b) * v - u;
      return r.squaredNorm() + prior * b * b;
    };
    double best_a = 0, best_b = 0, best = cost(0, 0);
    for (int ia = -18; ia < 18; ++ia) {
      for (int ib = two_dof ? -4 : 0; ib <= (two_dof ? 4 : 0); ++ib) {
        const double a = ia * 10.0 * kRadPerDeg, b = ib * 10.0 * kRadPerDeg;
        const double c = cost(a, b);
        if (c < best) best = c, best_a = a, best_b = b;
      }
    }
    for (int it = 0; it < 20; ++it) {  // Gauss-Newton on numeric derivatives
      const double h = 1e-6;
      Eigen::Vector4d r0;
      r0 << rot_z(best_a) * rot_x(best_b) * v - u, std::sqrt(prior) * best_b;
      Eigen::Matrix<double, 4, 2> J;
      Eigen::Vector4d ra, rb;
      ra << rot_z(best_a + h) * rot_x(best_b) * v - u, std::sqrt(prior) * best_b;
      rb << rot_z(best_a) * rot_x(best_b + h) * v - u, std::sqrt(prior) * (best_b + h);
      J.col(0) = (ra - r0) / h;
      J.col(1) = (rb - r0) / h;
      Eigen::Vector2d step;
      if (two_dof) {
        step = -(J.transpose() * J + 1e-9 * Eigen::Matrix2d::Identity())
                    .ldlt()
                    .solve(J.transpose() * r0);
      } else {
        step << -J.col(0).dot(r0) / (J.col(0).squaredNorm() + 1e-12), 0.0;
      }
      best_a += step(0);
      best_b += step(1);
      if (step.norm() < 1e-10) break;
    }
    CardanZXY<double> c;
    c.flex = best_a;
    c.abd = best_b;
    s_.q[j] = (g_.q_neutral[j] * Quatd(from_cardan_zxy(c))).normalized();
  }
  s_.P.setZero();
  const double sa = p_.init_angle_sigma_deg * kRadPerDeg;
  const double sb = p_.init_bias_sigma_rad_s;
  s_.P.topLeftCorner<9, 9>().diagonal().setConstant(sa * sa);
  s_.P.bottomRightCorner<12, 12>().diagonal().setConstant(sb * sb);
  s_.t_ns = in.t_ns;
  s_.initialised = true;
}

void FingerFilter::time_update_(const FingerInput& in) {
  double dt = static_cast<double>(in.t_ns - s_.t_ns) * 1e-9;
  s_.t_ns = in.t_ns;
  // Same instant as the last step (e.g. an accelerometer row after the gyroscope row): nothing
  // to integrate. An instant without any gyroscope integrates the held rates.
  if (dt <= 0.0) return;
  if (dt > p_.max_dt_s) {
    dt = p_.max_dt_s;
    ++s_.diagnostics.gaps;
  }
  // Motion noise k per sensor: its own value for the thumb without a magnetometer pair (the
  // condition of the magnetometer-free abduction prior in constraint_updates_), else by whether
  // the model calibrates the sensor's gyroscope.
  const bool thumb_free = g_.thumb && (!p_.use_magnetometer || !s_.mag_seen);
  std::array<Vec3d, kFingerSensors> theta;
  std::array<double, kFingerSensors> noise_var;  // rate noise variance of one step, (rad/s)^2
  for (int s = 0; s < kFingerSensors; ++s) {
    const Vec3d& w0 = s_.gyr_last_rad_s[s];
    const Vec3d w1 = in.has_gyr[s] ? in.gyr_rad_s[s] : w0;
    theta[s] = (0.5 * (w0 + w1) - s_.bias_rad_s[s]) * dt + (dt * dt / 12.0) * w0.cross(w1);
    if (in.has_gyr[s]) {
      s_.alpha_rad_s2[s] = (w1 - w0) / dt;
      s_.gyr_last_rad_s[s] = w1;
    }
    const bool clipped = (in.has_gyr[s] && in.gyr_clipped[s]) || s_.clipped_last[s];
    const double n = clipped ? p_.clip_rate_noise_rad_s_sqrt_hz : p_.gyr_noise_rad_s_sqrt_hz;
    noise_var[s] = n * n / dt;
    // Scale-factor / misalignment errors: angle variance k^2 |theta| per step, as a rate
    // variance (G carries dt).
    const double k_motion = thumb_free             ? p_.magfree_thumb_motion_noise_rad_sqrt_rad
                            : g_.gyr_calibrated[s] ? p_.calibrated_motion_noise_rad_sqrt_rad
                                                   : p_.gyr_motion_noise_rad_sqrt_rad;
    if (k_motion > 0.0) noise_var[s] += k_motion * k_motion * theta[s].norm() / (dt * dt);
    if (in.has_gyr[s]) s_.clipped_last[s] = in.gyr_clipped[s];
  }

  // The blocks of Phi and G from the state before the step, then the nominal propagation
  // (each sensor's exp and Jr computed once for both of its joints).
  const StepRotations r(theta);
  std::array<Mat3d, 3> RcT, Bp, Bc;
  for (int j = 0; j < 3; ++j) joint_blocks(r, s_.q[j], j, dt, &RcT[j], &Bp[j], &Bc[j]);
  for (int j = 0; j < 3; ++j) s_.q[j] = (r.e[j].conjugate() * s_.q[j] * r.e[j + 1]).normalized();

  // P' = Phi P Phi^T + Q with the block structure of Phi: the bias rows are the identity, so
  // A = (Phi P) restricted to the rotation rows (9 x 21) gives P'_tb = A_b directly and
  // P'_tt = A Phi_t^T (9 x 9); P'_bb is unchanged.
  FingerMat& P = s_.P;
  Eigen::Matrix<double, 9, kFingerErrorDim> A;
  for (int j = 0; j < 3; ++j) {
    auto rows = A.middleRows<3>(3 * j);
    rows = RcT[j].lazyProduct(P.middleRows<3>(3 * j));
    rows += Bp[j].lazyProduct(P.middleRows<3>(3 * bias_block(j)));
    rows += Bc[j].lazyProduct(P.middleRows<3>(3 * bias_block(j + 1)));
  }
  Eigen::Matrix<double, 9, 9> Ptt;
  for (int j = 0; j < 3; ++j) {
    auto cols = Ptt.middleCols<3>(3 * j);
    cols = A.middleCols<3>(3 * j).lazyProduct(RcT[j].transpose());
    cols += A.middleCols<3>(3 * bias_block(j)).lazyProduct(Bp[j].transpose());
    cols += A.middleCols<3>(3 * bias_block(j + 1)).lazyProduct(Bc[j].transpose());
  }
  // Q: rate noise through G (G_j,s: Bp for s = j, Bc for s = j + 1; correlated between
  // neighbouring joints), bias random walk.
  for (int s = 0; s < kFingerSensors; ++s) {
    // Sensor s drives the rows of joint s - 1 (as its child, Bc) and of joint s (as its parent,
    // Bp): G_s G_s^T has the blocks Bc Bc^T, Bc Bp^T, Bp Bc^T, Bp Bp^T there and zeros elsewhere.
    const double n = noise_var[s];
    if (s >= 1)
      Ptt.block<3, 3>(3 * (s - 1), 3 * (s - 1)).noalias() +=
          n * Bc[s - 1].lazyProduct(Bc[s - 1].transpose());
    if (s <= 2) Ptt.block<3, 3>(3 * s, 3 * s).noalias() += n * Bp[s].lazyProduct(Bp[s].transpose());
    if (s >= 1 && s <= 2) {
      const Mat3d X = n * Bc[s - 1].lazyProduct(Bp[s].transpose());
      Ptt.block<3, 3>(3 * (s - 1), 3 * s) += X;
      Ptt.block<3, 3>(3 * s, 3 * (s - 1)) += X.transpose();
    }
  }
  P.topLeftCorner<9, 9>() = 0.5 * (Ptt + Ptt.transpose());
  P.topRightCorner<9, 12>() = A.rightCols<12>();
  P.bottomLeftCorner<12, 9>() = A.rightCols<12>().transpose();
  const double qb = p_.gyr_bias_rw_rad_s2_sqrt_hz * p_.gyr_bias_rw_rad_s2_sqrt_hz * dt;
  P.bottomRightCorner<12, 12>().diagonal().array() += qb;
}

/// The inverse of the lower Cholesky factor of a small symmetric positive definite S (S = L L^T,
/// returns L^-1, lower triangular). Plain loops: Eigen's solvers take their blocked, dynamic
/// paths for a matrix right-hand side even at fixed sizes, which costs more than the update.
/// false when S is not positive definite.
template <int M>
bool inverse_cholesky_factor(const Eigen::Matrix<double, M, M>& S,
                             Eigen::Matrix<double, M, M>* Li) {
  Eigen::Matrix<double, M, M> L = Eigen::Matrix<double, M, M>::Zero();
  for (int c = 0; c < M; ++c) {
    double d = S(c, c);
    for (int k = 0; k < c; ++k) d -= L(c, k) * L(c, k);
    if (!(d > 0.0)) return false;
    L(c, c) = std::sqrt(d);
    for (int r = c + 1; r < M; ++r) {
      double v = S(r, c);
      for (int k = 0; k < c; ++k) v -= L(r, k) * L(c, k);
      L(r, c) = v / L(c, c);
    }
  }
  Li->setZero();
  for (int c = 0; c < M; ++c) {
    (*Li)(c, c) = 1.0 / L(c, c);
    for (int r = c + 1; r < M; ++r) {
      double v = 0.0;
      for (int k = c; k < r; ++k) v -= L(r, k) * (*Li)(k, c);
      (*Li)(r, c) = v / L(r, r);
    }
  }
  return true;
}

template <int M, int W>
void FingerFilter::update_(const Eigen::Matrix<double, M, 1>& y,
                           const Eigen::Matrix<double, M, W>& Hb, int c0,
                           const Eigen::Matrix<double, M, M>& R) {
  // H is zero outside the columns [c0, c0 + W): H = [0 .. Hb .. 0]. Every product here is
  // small and of fixed size: lazyProduct keeps Eigen off its general (packing) matrix product.
  FingerMat& P = s_.P;
  const Eigen::Matrix<double, kFingerErrorDim, M> PHt =
      P.middleCols<W>(c0).lazyProduct(Hb.transpose());
  Eigen::Matrix<double, M, M> S = Hb.lazyProduct(PHt.template middleRows<W>(c0));
  S += R;
  // S = L L^T; U = P H^T L^-T, so K = P H^T S^-1 = U L^-1 and K S K^T = U U^T.
  Eigen::Matrix<double, M, M> Li;
  if (!inverse_cholesky_factor<M>(S, &Li)) {
    ++s_.diagnostics.updates_skipped;
    return;
  }
  const Eigen::Matrix<double, kFingerErrorDim, M> U = PHt.lazyProduct(Li.transpose());
  const Eigen::Matrix<double, kFingerErrorDim, M> K = U.lazyProduct(Li);
  const FingerVec dx = K.lazyProduct(y);
  if (p_.joseph_form) {
    // Joseph form (eq. 13 made symmetric and positive): P = (I - KH) P (I - KH)^T + K R K^T,
    // evaluated as A = (I - KH) P = P - K (PH^T)^T, then A (I - KH)^T = A - (A H^T) K^T.
    FingerMat A = P;
    A.noalias() -= K.lazyProduct(PHt.transpose());
    const Eigen::Matrix<double, kFingerErrorDim, M> AHt =
        A.middleCols<W>(c0).lazyProduct(Hb.transpose());
    const Eigen::Matrix<double, kFingerErrorDim, M> KR = K.lazyProduct(R);
    P = A;
    P.noalias() -= AHt.lazyProduct(K.transpose());
    P.noalias() += KR.lazyProduct(K.transpose());
    P = 0.5 * (P + P.transpose()).eval();
  } else {
    // Symmetric form P - K S K^T = P - U U^T (the same as Joseph's for the optimal K; a third
    // of its cost); step() mirrors its lower triangle once all updates are done.
    P.noalias() -= U.lazyProduct(U.transpose());
  }
  // Inject (eq. 15) and reset the error state.
  for (int j = 0; j < 3; ++j)
    s_.q[j] = (s_.q[j] * exp_step(Vec3d(dx.segment<3>(3 * j)))).normalized();
  for (int s = 0; s < kFingerSensors; ++s) s_.bias_rad_s[s] += dx.segment<3>(3 * bias_block(s));
}

void FingerFilter::acc_updates_(const FingerInput& in) {
  auto& d = s_.diagnostics;
  const double var0 = 2.0 * p_.acc_noise_m_s2 * p_.acc_noise_m_s2;
  for (int j = 0; j < 3; ++j) {
    const int sp = j, sc = j + 1;
    if (!in.has_acc[sp] || !in.has_acc[sc]) continue;
    if (s_.clipped_last[sp] || s_.clipped_last[sc] || (in.has_gyr[sp] && in.gyr_clipped[sp]) ||
        (in.has_gyr[sc] && in.gyr_clipped[sc])) {
      ++d.acc_rejected_clipped;
      ++d.acc_rejected_step;
      continue;
    }
    const double wp = (s_.gyr_last_rad_s[sp] - s_.bias_rad_s[sp]).norm();
    const double wc = (s_.gyr_last_rad_s[sc] - s_.bias_rad_s[sc]).norm();
    if (wp >= p_.acc_gyr_gate_rad_s || wc >= p_.acc_gyr_gate_rad_s) {  // eq. 28
      ++d.acc_rejected_rate;
      ++d.acc_rejected_step;
      continue;
    }
    double dyn_p, dyn_c;
    const Vec3d fp = at_joint_(sp, j, in.acc_m_s2[sp], &dyn_p);
    const Vec3d fc = at_joint_(sc, j, in.acc_m_s2[sc], &dyn_c);
    const double e = std::abs(fp.norm() - fc.norm());
    if (e >= p_.acc_gate_m_s2) {  // eq. 27
      ++d.acc_rejected_magnitude;
      ++d.acc_rejected_step;
      continue;
    }
    Mat3d Hj;
    const Vec3d h = acc_pair_model(s_.q[j], fc, &Hj);
    const double ke = p_.acc_gate_weight * e;
    const double kd = p_.acc_dynamic_weight * (dyn_p + dyn_c);
    const double kt = p_.acc_direction_sigma_rad * fc.norm();
    const Mat3d R = (var0 + ke * ke + kd * kd + 2.0 * kt * kt) * Mat3d::Identity();
    update_<3, 3>(fp - h, Hj, 3 * j, R);
    ++d.acc_accepted;
    ++d.acc_accepted_step;
  }
}

void FingerFilter::rest_update_(const FingerInput& in) {
  if (p_.rest_gyr_rad_s <= 0.0) return;
  bool still = true;
  for (int s = 0; s < kFingerSensors; ++s) {
    if (!in.has_gyr[s]) continue;  // the held rate was checked at its own instant
    still &= !in.gyr_clipped[s] && (in.gyr_rad_s[s] - s_.bias_rad_s[s]).norm() < p_.rest_gyr_rad_s;
  }
  if (!still) {
    s_.still_since_ns = -1;
    return;
  }
  if (s_.still_since_ns < 0) s_.still_since_ns = in.t_ns;
  if (!in.hand_at_rest || static_cast<double>(in.t_ns - s_.still_since_ns) * 1e-9 < p_.rest_min_s)
    return;
  // At rest every gyroscope reads its bias: y = gyr - b = db + n (four independent 3-row
  // updates, the same as one stacked update with a block-diagonal R).
  const Mat3d R = p_.rest_rate_sigma_rad_s * p_.rest_rate_sigma_rad_s * Mat3d::Identity();
  bool any = false;
  for (int s = 0; s < kFingerSensors; ++s) {
    if (!in.has_gyr[s]) continue;
    update_<3, 3>(Vec3d(in.gyr_rad_s[s] - s_.bias_rad_s[s]), Mat3d::Identity(), 3 * bias_block(s),
                  R);
    any = true;
  }
  if (any) ++s_.diagnostics.rest_updates;
}

void FingerFilter::mag_update_(const FingerInput& in) {
  if (p_.use_magnetometer && in.has_mag_hand && in.has_mag_tip) s_.mag_seen = true;
  if (!p_.use_magnetometer || !in.has_mag_hand || !in.has_mag_tip) return;
  auto& d = s_.diagnostics;
  d.mag_used_step = true;
  const Vec3d& mh = in.mag_hand_ut;
  const Vec3d& md = in.mag_tip_ut;
  const double e = std::abs(mh.norm() - md.norm());
  if (in.hand_mag_disturbed) s_.hand_mag_disturbed_ns = in.t_ns;
  const bool hand_disturbed =
      p_.mag_reject_with_hand && s_.hand_mag_disturbed_ns >= 0 &&
      static_cast<double>(in.t_ns - s_.hand_mag_disturbed_ns) * 1e-9 <= p_.mag_reject_hold_s;
  bool ok = e < p_.mag_gate_ut && mh.norm() > 1e-6 && md.norm() > 1e-6 && !hand_disturbed;
  if (ok && in.has_acc[0] && in.has_acc[3] &&
      std::abs(in.acc_m_s2[0].norm() - kGravity) < p_.mag_dip_acc_tol_m_s2 &&
      std::abs(in.acc_m_s2[3].norm() - kGravity) < p_.mag_dip_acc_tol_m_s2) {
    // Dip: the angle between the field and the specific force (gravity when still) must be the
    // same at both ends of a homogeneous field.
    auto angle = [](const Vec3d& a, const Vec3d& b) {
      return std::atan2(a.cross(b).norm(), a.dot(b));
    };
    const double dip_h = angle(mh, in.acc_m_s2[0]);
    const double dip_d = angle(md, in.acc_m_s2[3]);
    ok = std::abs(dip_h - dip_d) * kDegPerRad < p_.mag_dip_gate_deg;
  }
  if (!ok) {
    ++d.mag_rejected;
    d.mag_rejected_step = true;
    return;
  }
  std::array<Mat3d, 3> Hb;
  const Vec3d h = mag_pair_model(s_.q, md, &Hb);
  Eigen::Matrix<double, 3, 9> H;
  for (int j = 0; j < 3; ++j) H.middleCols<3>(3 * j) = Hb[j];
  const double ke = p_.mag_gate_weight * e;
  const Mat3d R = (2.0 * p_.mag_noise_ut * p_.mag_noise_ut + ke * ke) * Mat3d::Identity();
  if (p_.mag_innovation_gate > 0.0) {
    // Innovation (Mahalanobis) gate: a field that is not the same at hand and fingertip in
    // direction (a disturbance the magnitude gate missed) does not fit the predicted heading.
    const Mat3d S = H.lazyProduct(s_.P.topLeftCorner<9, 9>()).lazyProduct(H.transpose()) + R;
    const Vec3d nu = mh - h;
    if (nu.dot(S.ldlt().solve(nu)) > p_.mag_innovation_gate) {
      ++d.mag_rejected;
      d.mag_rejected_step = true;
      return;
    }
  }
  update_<3, 9>(mh - h, H, 0, R);
  ++d.mag_accepted;
}

void FingerFilter::constraint_updates_() {
  // All constraints of the finger stacked into one update (eq. 29-32): rows (joint, angle,
  // sigma). MCP-like joints (finger MCP, thumb MCP) and the thumb CMC: pronation only; the
  // interphalangeal joints (PIP, DIP, thumb IP): abduction and pronation.
  // Abduction = 0 at the MCP of a finger and of the thumb (a weak prior; not at the thumb's
  // CMC, whose abduction is far from the neutral in every opposition), with its own sigma when
  // the finger has no magnetometer pair.
  const double abd_sigma_deg =
      (!p_.use_magnetometer || !s_.mag_seen) ? p_.magfree_abd_sigma_deg : p_.mcp_abd_sigma_deg;
  const bool abd_prior = abd_sigma_deg > 0.0;
  Eigen::Matrix<double, 6, 9> H = Eigen::Matrix<double, 6, 9>::Zero();
  Eigen::Matrix<double, 6, 1> y;
  Eigen::Matrix<double, 6, 1> var;
  int m = 0;
  for (int j = 0; j < 3; ++j) {
    Mat3d Ha;
    const Vec3d ang = joint_angle_model(g_.q_neutral[j], s_.q[j], &Ha);
    // The pronation constraints' error grows with the flexion (pronation coupled to it).
    const double flex_var = std::pow(p_.constraint_sigma_per_flex * ang(0), 2);
    const bool ip = (j == 2) || (j == 1 && !g_.thumb);
    if (!ip) {
      if (abd_prior && ((j == 0) != g_.thumb)) {  // finger MCP, thumb MCP (not the CMC)
        H.block<1, 3>(m, 3 * j) = Ha.row(1);
        y(m) = -ang(1);
        var(m) = std::pow(abd_sigma_deg * kRadPerDeg, 2);
        const double k = p_.mcp_abd_huber_deg * kRadPerDeg;
        if (k > 0.0 && std::abs(ang(1)) > k) var(m) *= std::abs(ang(1)) / k;
        ++m;
      }
      const double sigma_deg = (j == 0 && g_.thumb) ? p_.cmc_pro_sigma_deg : p_.mcp_pro_sigma_deg;
      if (sigma_deg <= 0.0) continue;
      H.block<1, 3>(m, 3 * j) = Ha.row(2);
      y(m) = -ang(2);
      var(m++) = std::pow(sigma_deg * kRadPerDeg, 2) + flex_var;
    } else {
      H.block<2, 3>(m, 3 * j) = Ha.bottomRows<2>();
      y(m) = -ang(1);
      var(m++) = std::pow(p_.ip_abd_sigma_deg * kRadPerDeg, 2);
      y(m) = -ang(2);
      var(m++) = std::pow(p_.ip_pro_sigma_deg * kRadPerDeg, 2) + flex_var;
    }
  }
  auto run = [&](auto tag) {
    constexpr int M = decltype(tag)::value;
    update_<M, 9>(y.head<M>(), H.topRows<M>(), 0,
                  Eigen::Matrix<double, M, M>(var.head<M>().asDiagonal()));
  };
  switch (m) {
    case 6:
      run(std::integral_constant<int, 6>{});
      break;
    case 5:
      run(std::integral_constant<int, 5>{});
      break;
    case 4:
      run(std::integral_constant<int, 4>{});
      break;
    case 3:
      run(std::integral_constant<int, 3>{});
      break;
    case 2:
      run(std::integral_constant<int, 2>{});
      break;
    default:
      return;
  }
  ++s_.diagnostics.constraint_updates;
}

}  // namespace handkin
