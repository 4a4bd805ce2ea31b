#include "handkin/estimator/hand_filter.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace handkin {
namespace {

constexpr double kNsToS = 1e-9;

double wrap_pi(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

void symmetrise(Mat9d& P) { P = 0.5 * (P + P.transpose()).eval(); }

/// Kalman update with an M-dimensional measurement; returns the error-state correction. The
/// covariance update is the Joseph form (I-KH) P (I-KH)^T + K R K^T expanded as
/// P - K (PH^T)^T - (PH^T) K^T + K S K^T (symmetric by construction, valid for any gain), which
/// costs 9xMx9 products instead of 9x9x9. Fixed sizes only.
template <int M>
Vec9d joseph_update(Mat9d& P, const Eigen::Matrix<double, 9, M>& PHt,
                    const Eigen::Matrix<double, M, M>& S, const Eigen::Matrix<double, M, 1>& r) {
  const Eigen::Matrix<double, 9, M> K = PHt * S.inverse();
  const Eigen::Matrix<double, 9, M> KS = K * S;
  const Mat9d KPHt = K * PHt.transpose();
  P += -KPHt - KPHt.transpose() + KS * K.transpose();
  symmetrise(P);
  return K * r;
}

/// Update of a measurement of three error states directly (H = [0 .. I .. 0], I at `offset`)
/// with isotropic noise variance var.
template <int Offset>
Vec9d direct_update(Mat9d& P, const Vec3d& r, double var) {
  const Eigen::Matrix<double, 9, 3> PHt = P.middleCols<3>(Offset);
  const Mat3d S = P.block<3, 3>(Offset, Offset) + var * Mat3d::Identity();
  return joseph_update<3>(P, PHt, S, r);
}

}  // namespace

HandFilter::HandFilter(const HandFilterParams& params) : p_(params) {}

bool HandFilter::position_valid() const {
  if (!s_.initialised) return false;
  if (s_.at_rest) return true;
  return static_cast<double>(s_.t_ns - s_.motion_since_ns) * kNsToS <= p_.position_valid_s;
}

Mat9d HandFilter::transition(const Vec3d& w_rad_s, double dt_s) {
  const Vec3d theta = w_rad_s * dt_s;
  Mat9d F = Mat9d::Identity();
  F.block<3, 3>(0, 0) = quat_exp(theta).toRotationMatrix().transpose();
  F.block<3, 3>(0, 3) = -right_jacobian(theta) * dt_s;
  return F;
}

Mat9d HandFilter::velocity_transition(const Quatd& q_G_imu, const Vec3d& acc_m_s2, double dt_s,
                                      double alpha) {
  Mat9d F = Mat9d::Identity();
  F.block<3, 3>(6, 0) = -alpha * dt_s * q_G_imu.toRotationMatrix() * skew(acc_m_s2);
  F.block<3, 3>(6, 6) = alpha * Mat3d::Identity();
  return F;
}

Vec3d HandFilter::acc_model(const Quatd& q_G_imu, Mat3d* H_dtheta) {
  const Vec3d h = q_G_imu.conjugate() * Vec3d::UnitZ();
  if (H_dtheta) *H_dtheta = skew(h);
  return h;
}

double HandFilter::heading_model(const Quatd& q_G_imu, const Vec3d& m_imu, Eigen::RowVector3d* H) {
  const Mat3d R = q_G_imu.toRotationMatrix();
  const Vec3d m_G = R * m_imu;
  const double x = m_G.x();
  const double y = m_G.y();
  if (H) {
    const double h2 = x * x + y * y;
    const Eigen::RowVector3d dpsi_dm(y / h2, -x / h2, 0.0);
    *H = dpsi_dm * (-R * skew(m_imu));
  }
  return std::atan2(x, y);
}

void HandFilter::update(const ImuSample& s) {
  if (s.sensor != kHandSensor) return;
  if (s_.diagnostics.samples > 0 && s.t_ns < s_.t_ns) {
    throw std::invalid_argument("HandFilter::update: sample at " + std::to_string(s.t_ns) +
                                " ns is older than the previous one at " + std::to_string(s_.t_ns) +
                                " ns: expected time order");
  }
  ++s_.diagnostics.samples;
  s_.t_ns = s.t_ns;
  if (!s_.initialised) {
    init_step_(s);
    return;
  }

  if (s.has_gyr) {
    if (s_.have_gyr_time) {
      double dt = static_cast<double>(s.t_ns - s_.t_last_gyr_ns) * kNsToS;
      if (dt > p_.max_dt_s) {
        ++s_.diagnostics.gyr_gaps;
        dt = p_.max_dt_s;
      }
      if (dt > 0.0) time_update_(s.gyr_rad_s - s_.bias_rad_s, dt);
    }
    s_.have_gyr_time = true;
    s_.t_last_gyr_ns = s.t_ns;
    s_.last_gyr_rad_s = s.gyr_rad_s;
    s_.have_last_gyr = true;
  }

  rest_update_(s);

  if (s.has_acc) {
    double dt = 0.0;
    if (s_.have_acc_time) {
      dt = std::min(static_cast<double>(s.t_ns - s_.t_last_acc_ns) * kNsToS, p_.max_dt_s);
    }
    s_.have_acc_time = true;
    s_.t_last_acc_ns = s.t_ns;
    strapdown_(s.acc_m_s2, dt);
    velocity_step_(s.acc_m_s2, dt);
    acc_update_(s.acc_m_s2);
  }
  if (s.has_mag) mag_update_(s.mag_ut, s.t_ns);

  if (s_.at_rest) {
    ++s_.diagnostics.rest_samples;
    s_.v_G_m_s.setZero();
    if (s.has_acc) {
      // Zero-velocity update of the filter's velocity: z = 0, h = u, H = [0, 0, I].
      const double var = p_.zupt_sigma_m_s * p_.zupt_sigma_m_s;
      apply_correction_(direct_update<6>(s_.P, Vec3d(-s_.u_G_m_s), var));
    }
    if (s.has_gyr) {
      // The gyroscope at rest reads its bias: z = gyr, h = b, H = [0, I].
      const Vec3d r = s.gyr_rad_s - s_.bias_rad_s;
      const double var = p_.rest_bias_noise_rad_s * p_.rest_bias_noise_rad_s;
      apply_correction_(direct_update<3>(s_.P, r, var));
    }
  }
  s_.diagnostics.at_rest = s_.at_rest;
}

void HandFilter::init_step_(const ImuSample& s) {
  if (s.has_gyr) {
    s_.have_gyr_time = true;
    s_.t_last_gyr_ns = s.t_ns;
    s_.last_gyr_rad_s = s.gyr_rad_s;
    s_.have_last_gyr = true;
    if (s.gyr_rad_s.norm() > p_.rest_gyr_rad_s) s_.init_moved = true;
    if (!s_.init_moved) {
      s_.init_gyr_sum += s.gyr_rad_s;
      ++s_.init_gyr_n;
    }
  }
  if (s.has_acc) {
    if (!s_.init_started) {
      s_.init_started = true;
      s_.init_t0_ns = s.t_ns;
    }
    s_.init_acc_sum += s.acc_m_s2;
    ++s_.init_acc_n;
    s_.have_acc_time = true;
    s_.t_last_acc_ns = s.t_ns;
  }
  if (s.has_mag) {
    s_.init_mag_sum += s.mag_ut;
    ++s_.init_mag_n;
    s_.last_mag_ut = s.mag_ut;
    s_.t_last_mag_ns = s.t_ns;
  }
  if (!s_.init_started) return;
  const double elapsed = static_cast<double>(s.t_ns - s_.init_t0_ns) * kNsToS;
  if (p_.init_window_s > 0.0 && elapsed < p_.init_window_s && !s_.init_moved) return;

  const Vec3d acc = s_.init_acc_sum / static_cast<double>(s_.init_acc_n);
  Vec3d mag;
  const Vec3d* mag_ptr = nullptr;
  if (s_.init_mag_n > 0) {
    mag = s_.init_mag_sum / static_cast<double>(s_.init_mag_n);
    mag_ptr = &mag;
  }
  Vec3d bias;
  const Vec3d* bias_ptr = nullptr;
  if (p_.init_window_s > 0.0 && !s_.init_moved && s_.init_gyr_n > 0) {
    bias = s_.init_gyr_sum / static_cast<double>(s_.init_gyr_n);
    bias_ptr = &bias;
  }
  initialise_(acc, mag_ptr, bias_ptr);
}

void HandFilter::initialise_(const Vec3d& acc, const Vec3d* mag, const Vec3d* bias) {
  const Vec3d up = acc.normalized();  // G's z in IMU axes
  Vec3d north;
  bool heading_from_mag = false;
  if (mag) {
    north = *mag - mag->dot(up) * up;
    if (north.norm() > 1e-9 * std::max(1.0, mag->norm())) heading_from_mag = true;
  }
  if (!heading_from_mag) {
    // No usable field: any heading; take the IMU's y axis (or x) projected on the horizontal.
    north = Vec3d::UnitY() - up.y() * up;
    if (north.norm() < 0.1) north = Vec3d::UnitX() - up.x() * up;
  }
  north.normalize();
  const Vec3d east = north.cross(up);
  Mat3d R_G_imu;
  R_G_imu.row(0) = east.transpose();
  R_G_imu.row(1) = north.transpose();
  R_G_imu.row(2) = up.transpose();
  s_.q_G_imu = canonical(Quatd(R_G_imu).normalized());
  s_.bias_rad_s = bias ? *bias : Vec3d::Zero();
  s_.p_G_m.setZero();
  s_.v_G_m_s.setZero();

  const double tilt2 = p_.init_tilt_sigma_rad * p_.init_tilt_sigma_rad;
  const double head2 = p_.init_heading_sigma_rad * p_.init_heading_sigma_rad;
  s_.P.setZero();
  s_.P.block<3, 3>(0, 0) = tilt2 * Mat3d::Identity() + (head2 - tilt2) * up * up.transpose();
  s_.P.block<3, 3>(3, 3) = p_.init_bias_sigma_rad_s * p_.init_bias_sigma_rad_s * Mat3d::Identity();
  s_.u_G_m_s.setZero();
  s_.P.block<3, 3>(6, 6) = p_.zupt_sigma_m_s * p_.zupt_sigma_m_s * Mat3d::Identity();

  if (heading_from_mag) {
    s_.mag_ref_valid = true;
    s_.mag_ref_norm_ut = mag->norm();
    const double vertical = mag->dot(up);
    s_.mag_ref_dip_rad = std::atan2(-vertical, (*mag - vertical * up).norm());
  }
  s_.acc_lowpass = acc;
  s_.acc_lowpass_valid = true;
  s_.motion_since_ns = s_.t_ns;
  // The orientation is known at this instant: the next gyroscope sample integrates from here.
  s_.have_gyr_time = true;
  s_.t_last_gyr_ns = s_.t_ns;
  s_.initialised = true;
}

void HandFilter::time_update_(const Vec3d& w, double dt) {
  const Vec3d theta = w * dt;
  const Quatd dq = quat_exp(theta);
  s_.q_G_imu = (s_.q_G_imu * dq).normalized();
  // P <- F P F^T + Q with F = I except the dtheta rows [A, B, 0], A = R(w dt)^T,
  // B = -Jr(w dt) dt (transition()), done on the blocks.
  const Mat3d Jr = right_jacobian(theta);
  const Mat3d A = dq.toRotationMatrix().transpose();
  const Mat3d B = -Jr * dt;
  const double qg = p_.gyr_noise_rad_s_sqrt_hz * p_.gyr_noise_rad_s_sqrt_hz * dt;
  const double qb = p_.gyr_bias_rw_rad_s2_sqrt_hz * p_.gyr_bias_rw_rad_s2_sqrt_hz * dt;
  Mat9d& P = s_.P;
  const Eigen::Matrix<double, 3, 9> top = A * P.topRows<3>() + B * P.middleRows<3>(3);  // F_th P
  P.topRows<3>() = top;
  P.block<3, 3>(0, 0) = top.leftCols<3>() * A.transpose() + top.middleCols<3>(3) * B.transpose();
  P.block<6, 3>(3, 0) = top.rightCols<6>().transpose();
  P.block<3, 3>(0, 0) += qg * Jr * Jr.transpose();
  P.block<3, 3>(3, 3) += qb * Mat3d::Identity();
  symmetrise(P);
  ++s_.diagnostics.gyr_updates;
}

void HandFilter::rest_update_(const ImuSample& s) {
  // A gyroscope sample showing motion ends rest at once.
  bool moving = s.has_gyr && (s.gyr_rad_s - s_.bias_rad_s).norm() > p_.rest_gyr_rad_s;
  bool evaluate = moving;
  bool still = false;
  if (!moving && s.has_acc) {
    evaluate = true;
    const double dt =
        s_.have_acc_time ? static_cast<double>(s.t_ns - s_.t_last_acc_ns) * kNsToS : 0.0;
    const double alpha = 1.0 - std::exp(-dt / std::max(p_.rest_acc_lowpass_tau_s, 1e-6));
    if (!s_.acc_lowpass_valid) {
      s_.acc_lowpass = s.acc_m_s2;
      s_.acc_lowpass_valid = true;
    } else {
      s_.acc_lowpass += alpha * (s.acc_m_s2 - s_.acc_lowpass);
    }
    const bool gyr_ok =
        !s_.have_last_gyr || (s_.last_gyr_rad_s - s_.bias_rad_s).norm() <= p_.rest_gyr_rad_s;
    still = gyr_ok && (s.acc_m_s2 - s_.acc_lowpass).norm() <= p_.rest_acc_dev_m_s2 &&
            std::abs(s.acc_m_s2.norm() - p_.gravity_m_s2) <= p_.rest_acc_norm_m_s2;
  } else if (s.has_acc) {
    // keep the lowpass running while moving
    const double dt =
        s_.have_acc_time ? static_cast<double>(s.t_ns - s_.t_last_acc_ns) * kNsToS : 0.0;
    const double alpha = 1.0 - std::exp(-dt / std::max(p_.rest_acc_lowpass_tau_s, 1e-6));
    s_.acc_lowpass += alpha * (s.acc_m_s2 - s_.acc_lowpass);
  }
  if (!evaluate) return;
  if (still) {
    if (!s_.rest_candidate) {
      s_.rest_candidate = true;
      s_.rest_candidate_since_ns = s.t_ns;
    }
    if (!s_.at_rest &&
        static_cast<double>(s.t_ns - s_.rest_candidate_since_ns) * kNsToS >= p_.rest_min_s) {
      s_.at_rest = true;
      ++s_.diagnostics.zero_velocity_resets;
      // At the start of a rest the aiding velocity u still holds what the leaky integration
      // kept of the motion before (u is a high-passed velocity, not zero when the hand stops
      // after a net displacement), not only the tilt error. Feeding that to the tight
      // zero-velocity update would turn it into a tilt correction (a jump of tens of degrees
      // after minutes without rest). So u restarts at zero, uncorrelated, with the ZUPT's
      // variance; during the rest the ZUPT then sees only the drift the tilt error causes.
      s_.u_G_m_s.setZero();
      s_.P.block<3, 6>(6, 0).setZero();
      s_.P.block<6, 3>(0, 6).setZero();
      s_.P.block<3, 3>(6, 6) = p_.zupt_sigma_m_s * p_.zupt_sigma_m_s * Mat3d::Identity();
      // Likewise the orientation-bias correlation: minutes of motion build it from the
      // integrated bias error, but during motion the bias state also absorbs what the gyroscope's
      // scale and misalignment do to the rate, which the rest's bias reading (z = gyr, below) does
      // not undo. Kept, that correlation turned each rest sample's rate noise into a heading step
      // of several degrees (a 7.7 deg spike and a heading that wandered by 2 deg in the first
      // second of rest, docs/hand_filter.md); the rest now corrects the bias alone and the
      // heading is left to the magnetometer.
      s_.P.block<3, 3>(0, 3).setZero();
      s_.P.block<3, 3>(3, 0).setZero();
    }
  } else {
    s_.rest_candidate = false;
    if (s_.at_rest) {
      s_.at_rest = false;
      s_.motion_since_ns = s.t_ns;
    }
  }
}

void HandFilter::strapdown_(const Vec3d& acc, double dt) {
  if (dt <= 0.0) return;
  const Vec3d a_G = s_.q_G_imu * acc - Vec3d(0.0, 0.0, p_.gravity_m_s2);
  s_.p_G_m += s_.v_G_m_s * dt + 0.5 * a_G * dt * dt;
  s_.v_G_m_s += a_G * dt;
}

void HandFilter::velocity_step_(const Vec3d& acc, double dt) {
  if (dt <= 0.0) return;
  const double alpha = p_.vel_aid_tau_s > 0.0 ? std::exp(-dt / p_.vel_aid_tau_s) : 1.0;
  const Mat3d R = s_.q_G_imu.toRotationMatrix();
  s_.u_G_m_s = alpha * (s_.u_G_m_s + (R * acc - Vec3d(0.0, 0.0, p_.gravity_m_s2)) * dt);
  // P <- F P F^T + Q with F = I except the u rows [C, 0, alpha I], C = -alpha dt R [a]x
  // (velocity_transition), done on the blocks.
  const Mat3d C = -alpha * dt * R * skew(acc);
  Mat9d& P = s_.P;
  const Eigen::Matrix<double, 3, 9> top = C * P.topRows<3>() + alpha * P.bottomRows<3>();  // F_u P
  P.bottomRows<3>() = top;
  P.block<3, 3>(6, 6) = top.leftCols<3>() * C.transpose() + alpha * top.rightCols<3>();
  P.block<6, 3>(0, 6) = top.leftCols<6>().transpose();
  P.block<3, 3>(6, 6) += alpha * alpha * p_.acc_noise_m_s2_sqrt_hz * p_.acc_noise_m_s2_sqrt_hz *
                         dt * Mat3d::Identity();
  symmetrise(P);
  if (p_.vel_aid_sigma_m_s > 0.0) {
    // Pseudo-measurement u = 0, rate independent: the variance of one sample is sigma^2 (1 s / dt),
    // i.e. the information of one measurement per second with vel_aid_sigma_m_s.
    const double var = p_.vel_aid_sigma_m_s * p_.vel_aid_sigma_m_s / dt;
    apply_correction_(direct_update<6>(s_.P, Vec3d(-s_.u_G_m_s), var));
  }
}

void HandFilter::acc_update_(const Vec3d& acc) {
  const double base = s_.at_rest ? p_.acc_rest_noise_rad : p_.acc_noise_rad;
  if (base <= 0.0) return;  // switched off (in motion: the tilt comes from the velocity aiding)
  const double norm = acc.norm();
  const double err = std::abs(norm - p_.gravity_m_s2);
  if (norm < 1e-9 || err > p_.acc_gate_m_s2) {
    ++s_.diagnostics.acc_rejected;
    return;
  }
  Mat3d Ha;
  const Vec3d h0 = acc_model(s_.q_G_imu, &Ha);
  const Vec3d r = acc / norm - h0;
  const double infl = p_.acc_norm_inflation * err / p_.gravity_m_s2;
  const double var = base * base + infl * infl;
  // H = [Ha, 0, 0]: only the first three columns of P enter.
  const Eigen::Matrix<double, 9, 3> PHt = s_.P.leftCols<3>() * Ha.transpose();
  const Mat3d S = Ha * PHt.topRows<3>() + var * Mat3d::Identity();
  apply_correction_(joseph_update<3>(s_.P, PHt, S, r));
  ++s_.diagnostics.acc_accepted;
}

void HandFilter::mag_update_(const Vec3d& mag, std::int64_t t_ns) {
  if (p_.mag_skip_held && mag == s_.last_mag_ut) {
    ++s_.diagnostics.mag_held;
    return;
  }
  const double dt_mag = static_cast<double>(t_ns - s_.t_last_mag_ns) * kNsToS;
  s_.last_mag_ut = mag;
  s_.t_last_mag_ns = t_ns;

  const double norm = mag.norm();
  const Vec3d m_G = s_.q_G_imu * mag;
  const double horizontal = std::hypot(m_G.x(), m_G.y());
  const double dip = std::atan2(-m_G.z(), horizontal);
  if (!s_.mag_ref_valid) {
    // First field seen (the initialisation had none): it defines the reference, and the heading
    // is aligned to it at once.
    if (horizontal < p_.mag_min_horizontal_ut) {
      ++s_.diagnostics.mag_rejected;
      s_.diagnostics.magnetic_disturbance = true;
      return;
    }
    const double psi = std::atan2(m_G.x(), m_G.y());
    s_.q_G_imu = (Quatd(Eigen::AngleAxisd(psi, Vec3d::UnitZ())) * s_.q_G_imu).normalized();
    s_.mag_ref_valid = true;
    s_.mag_ref_norm_ut = norm;
    s_.mag_ref_dip_rad = dip;
    ++s_.diagnostics.mag_accepted;
    s_.diagnostics.magnetic_disturbance = false;
    return;
  }

  double norm_err = (norm - s_.mag_ref_norm_ut) / s_.mag_ref_norm_ut;
  double dip_err = dip - s_.mag_ref_dip_rad;
  bool disturbed =
      std::abs(norm_err) > p_.mag_norm_gate_rel || std::abs(dip_err) > p_.mag_dip_gate_rad;
  if (disturbed && p_.mag_new_reference_s > 0.0) {
    // Track a candidate reference; adopt it when it has stayed stable long enough.
    const bool agrees =
        s_.mag_cand_valid &&
        std::abs(norm - s_.mag_cand_norm_ut) / s_.mag_cand_norm_ut <= p_.mag_norm_gate_rel &&
        std::abs(dip - s_.mag_cand_dip_rad) <= p_.mag_dip_gate_rad;
    if (!agrees) {
      s_.mag_cand_valid = true;
      s_.mag_cand_norm_ut = norm;
      s_.mag_cand_dip_rad = dip;
      s_.mag_cand_since_ns = t_ns;
    } else {
      const double alpha =
          1.0 - std::exp(-std::max(dt_mag, 0.0) / std::max(p_.mag_reference_tau_s, 1e-6));
      s_.mag_cand_norm_ut += alpha * (norm - s_.mag_cand_norm_ut);
      s_.mag_cand_dip_rad += alpha * (dip - s_.mag_cand_dip_rad);
      if (static_cast<double>(t_ns - s_.mag_cand_since_ns) * kNsToS >= p_.mag_new_reference_s) {
        s_.mag_ref_norm_ut = s_.mag_cand_norm_ut;
        s_.mag_ref_dip_rad = s_.mag_cand_dip_rad;
        s_.mag_cand_valid = false;
        ++s_.diagnostics.mag_reference_changes;
        norm_err = (norm - s_.mag_ref_norm_ut) / s_.mag_ref_norm_ut;
        dip_err = dip - s_.mag_ref_dip_rad;
        disturbed =
            std::abs(norm_err) > p_.mag_norm_gate_rel || std::abs(dip_err) > p_.mag_dip_gate_rad;
      }
    }
  } else if (!disturbed) {
    s_.mag_cand_valid = false;
  }
  if (disturbed || horizontal < p_.mag_min_horizontal_ut) {
    ++s_.diagnostics.mag_rejected;
    s_.diagnostics.magnetic_disturbance = true;
    return;
  }

  Eigen::RowVector3d Hm;
  const double psi = heading_model(s_.q_G_imu, mag, &Hm);
  const double gn = norm_err / p_.mag_norm_gate_rel;
  const double gd = dip_err / p_.mag_dip_gate_rad;
  const double var = p_.mag_heading_noise_rad * p_.mag_heading_noise_rad *
                     (1.0 + p_.mag_gate_inflation * (gn * gn + gd * gd));
  // H = [Hm, 0, 0]: only the first three columns of P enter.
  const Vec9d PHt = s_.P.leftCols<3>() * Hm.transpose();
  Eigen::Matrix<double, 1, 1> r, S;
  r(0) = wrap_pi(-psi);
  S(0) = Hm.dot(PHt.head<3>()) + var;
  apply_correction_(joseph_update<1>(s_.P, PHt, S, r));
  ++s_.diagnostics.mag_accepted;
  s_.diagnostics.magnetic_disturbance = false;
}

void HandFilter::apply_correction_(const Vec9d& dx) {
  const Vec3d dtheta = dx.head<3>();
  s_.q_G_imu = (s_.q_G_imu * quat_exp(dtheta)).normalized();
  s_.bias_rad_s += dx.segment<3>(3);
  s_.u_G_m_s += dx.segment<3>(6);
  // Reset of the error state: dtheta_new = dtheta - dx, to first order G = I - [dx/2]x.
  const Mat3d G = Mat3d::Identity() - 0.5 * skew(dtheta);  // P <- diag(G, I, I) P diag(G, I, I)^T
  s_.P.topRows<3>() = (G * s_.P.topRows<3>()).eval();
  s_.P.leftCols<3>() = (s_.P.leftCols<3>() * G.transpose()).eval();
  symmetrise(s_.P);
}

}  // namespace handkin
