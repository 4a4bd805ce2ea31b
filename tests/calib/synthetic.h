// Exact synthetic calibration recordings for the calibration's tests: a known hand model moved
// by smooth analytic joint angles and hand motion, every IMU's gyroscope, angular acceleration and
// specific force computed from the kinematics of model/kinematics.h (numerical derivatives of the
// analytic trajectories, accurate to ~1e-6). No sensor noise, ideal joints.
#pragma once

#include <cmath>
#include <random>

#include "handkin/calib/data.h"
#include "handkin/model/anthropometry.h"
#include "handkin/model/kinematics.h"

namespace handkin::calib::testing {

struct SyntheticOptions {
  std::uint64_t seed = 7;
  Side side = Side::kLeft;
  unsigned fingers = 0x1f;
  double flat_s = 3.0, flex_s = 12.0, free_s = 12.0;
  double dt_s = 0.01;
  bool hand_rotates = true;      ///< hand orientation varies during the motion phases
  bool abduction = true;         ///< the free phase abducts the root joints
  unsigned still_fingers = 0;    ///< bit f: that finger never moves
  double mount_offset_mm = 2.0;  ///< spread of the IMU positions about nominal
  /// Accelerometer bias of every IMU, sd per axis (m/s², IMU axes): drawn into the truth's
  /// intrinsics.<sensor>.acc_bias_m_s2 and added to the specific force (0: none).
  double acc_bias_sd_m_s2 = 0.0;
  /// Scale factor (fraction, diagonal) and misalignment (rad, off-diagonal) of every IMU's
  /// accelerometer and gyroscope, 1 sd per entry of C = I + E: a = C_a f + b, ω = C_g ω_true
  /// (and its derivative), drawn per IMU from seed + 300 (0: none). Not in the model.
  double acc_scale_sd = 0.0, acc_misalignment_sd = 0.0;
  double gyr_scale_sd = 0.0, gyr_misalignment_sd = 0.0;
  /// White noise per sample, 1 sd (gyroscope rad/s, accelerometer m/s²; drawn from seed + 400;
  /// 0: none). The glove's: 5.2e-4 rad/s/√Hz and 2.2e-3 m/s²/√Hz, i.e. ~5e-3 and ~0.02 at 100 Hz.
  double gyr_noise_rad_s = 0.0, acc_noise_m_s2 = 0.0;
  /// Soft tissue: every medial IMU (the thumb's proximal) turns on its segment with the DIP
  /// (IP) flexion by exp(t φ_DIP) (t drawn per IMU and axis with this sd from seed + 500,
  /// rad/rad, IMU axes; 0: none). Not in the model (the flat pose is φ = 0).
  double medial_tissue_sd = 0.0;
};

/// C = I + E with E's entries drawn with sd `scale` on the diagonal and `mis` off it.
inline Mat3d draw_scale_misalignment(std::mt19937& rng, double scale, double mis) {
  std::normal_distribution<double> n(0.0, 1.0);
  Mat3d C = Mat3d::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C(i, j) += (i == j ? scale : mis) * n(rng);
  return C;
}

inline Quatd random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Quatd q(n(rng), n(rng), n(rng), n(rng));
  return canonical(q.normalized());
}

/// A subject: anthropometric model with random IMU rotations (any chip orientation), IMU
/// positions off nominal, joint centres off the bone's axis, splay off nominal. H's definition
/// holds exactly (the middle MCP centre has z = 0 in H); a hinge's IMU lies in the plane of its
/// axis through the joint centre (that position along a hinge axis is not observable).
inline HandModel synthetic_truth(const SyntheticOptions& o) {
  std::mt19937 rng(static_cast<std::mt19937::result_type>(o.seed));
  std::normal_distribution<double> n(0.0, 1.0);
  HandDimensions dims{190.0 + 10.0 * n(rng), 85.0 + 5.0 * n(rng)};
  HandModel m = anthropometric_model(o.side, dims, o.fingers);
  m.hand_q_seg_imu = random_rotation(rng);
  for (Finger f : kAllFingers) {
    if (!m.has_finger(f)) continue;
    FingerModel& fm = m.finger(f);
    fm.root_centre_mm += 3.0 * Vec3d(n(rng), n(rng), n(rng));
    if (f == Finger::kMiddle) fm.root_centre_mm.z() = 0.0;
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      SegmentModel& s = fm.segments[k];
      s.q_seg_imu = random_rotation(rng);
      s.p_seg_imu_mm += o.mount_offset_mm * Vec3d(n(rng), n(rng), k == 0 ? n(rng) : 0.0);
      if (k < 2)
        s.next_centre_mm += Vec3d(1.0 * n(rng), 2.0 * n(rng), 1.0 * n(rng));
      else
        s.next_centre_mm.y() += 2.0 * n(rng);
      const double extra = (k == 0 ? 3.0 : 2.0) * kRadPerDeg * n(rng);
      fm.joints[k].q_neutral =
          canonical(Quatd(Eigen::AngleAxisd(extra, Vec3d::UnitX())) * fm.joints[k].q_neutral);
    }
  }
  if (o.acc_bias_sd_m_s2 > 0) {
    std::mt19937 brng(static_cast<std::mt19937::result_type>(o.seed + 200));
    m.intrinsics[kHandSensor].acc_bias_m_s2 = o.acc_bias_sd_m_s2 * Vec3d(n(brng), n(brng), n(brng));
    for (Finger f : kAllFingers)
      if (m.has_finger(f))
        for (int k = 0; k < kSegmentsPerFinger; ++k)
          m.intrinsics[sensor_id(f, k)].acc_bias_m_s2 =
              o.acc_bias_sd_m_s2 * Vec3d(n(brng), n(brng), n(brng));
  }
  return m;
}

/// Motion: flat (all still, angles 0, H's x up), flex (flexion of every joint with the hand
/// turning, no abduction), free (flexion, abduction of the root joints, hand turning and moving).
struct SyntheticMotion {
  SyntheticOptions o;
  std::array<double, kNumFingers> phase{};
  std::array<Vec3d, kNumSensors> tissue{};  ///< o.medial_tissue_sd's draw per IMU
  explicit SyntheticMotion(const SyntheticOptions& opt) : o(opt) {
    std::mt19937 rng(static_cast<std::mt19937::result_type>(opt.seed + 100));
    std::uniform_real_distribution<double> u(0.0, 2 * kPi);
    for (double& p : phase) p = u(rng);
    std::mt19937 trng(static_cast<std::mt19937::result_type>(opt.seed + 500));
    std::normal_distribution<double> n(0.0, opt.medial_tissue_sd);
    for (Vec3d& t : tissue)
      t = opt.medial_tissue_sd > 0 ? Vec3d(n(trng), n(trng), n(trng)) : Vec3d::Zero();
  }
  /// Smooth start (C², so that accelerations are continuous) from 0 at the end of the flat
  /// phase.
  static double smooth_step(double s) {
    s = std::clamp(s, 0.0, 1.0);
    return s * s * s * (10 - 15 * s + 6 * s * s);
  }
  double ramp(double t) const { return smooth_step((t - o.flat_s) / 1.0); }
  CardanZXY<double> angles(Finger f, int k, double t) const {
    CardanZXY<double> a;
    const int fi = static_cast<int>(f);
    if (o.still_fingers & (1u << fi)) return a;
    const double r = ramp(t), ph = phase[fi] + 0.7 * k;
    const double fr = 0.9 + 0.1 * fi;
    a.flex = r * (0.6 + 0.1 * k) * (1.0 - std::cos(2 * kPi * fr * (t - o.flat_s) - 0.3 * k));
    if (k == 0 && o.abduction && t > o.flat_s + o.flex_s) {
      const double s = smooth_step((t - o.flat_s - o.flex_s) / 1.0);
      a.abd = s * 0.25 * std::sin(2 * kPi * 0.7 * (t - o.flat_s - o.flex_s) + ph);
    }
    return a;
  }
  Quatd q_G_H(double t) const {
    // Flat: x_H up (G's z), y_H along G's y.
    const Quatd flat(Eigen::AngleAxisd(-kPi / 2, Vec3d::UnitY()));  // maps x to z
    if (!o.hand_rotates) return flat;
    const double r = ramp(t), tt = t - o.flat_s;
    const Vec3d rv =
        r * Vec3d(0.5 * std::sin(2 * kPi * 0.31 * tt), 0.6 * std::sin(2 * kPi * 0.23 * tt + 1),
                  0.4 * std::sin(2 * kPi * 0.41 * tt + 2));
    return flat * quat_exp<double>(rv);
  }
  Vec3d p_G_H_m(double t) const {
    const double r = ramp(t), tt = t - o.flat_s;
    return r * Vec3d(0.05 * std::sin(2 * kPi * 0.5 * tt), 0.04 * std::sin(2 * kPi * 0.37 * tt),
                     0.06 * std::sin(2 * kPi * 0.29 * tt + 0.5));
  }
};

/// Orientation and position (m) in G of every IMU at time t.
inline void imu_poses(const HandModel& m, const SyntheticMotion& mo, double t,
                      std::array<Quatd, kNumSensors>& q, std::array<Vec3d, kNumSensors>& p) {
  const Quatd qGH = mo.q_G_H(t);
  const Vec3d pGH = mo.p_G_H_m(t);
  q[kHandSensor] = qGH * m.hand_q_seg_imu;
  p[kHandSensor] = pGH;
  for (Finger f : kAllFingers) {
    if (!m.has_finger(f)) continue;
    const FingerModel& fm = m.finger(f);
    std::array<Quatd, kSegmentsPerFinger> rel;
    for (int k = 0; k < kSegmentsPerFinger; ++k)
      rel[k] = joint_rotation<double>(fm.joints[k].q_neutral, mo.angles(f, k, t));
    const FingerPose<double> pose = forward_kinematics(fm, rel);
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const SensorId s = sensor_id(f, k);
      q[s] = qGH * pose.q_H_seg[k] * fm.segments[k].q_seg_imu;
      if (k == 1) q[s] = q[s] * quat_exp<double>(mo.tissue[s] * mo.angles(f, 2, t).flex);
      p[s] = pGH + qGH * (1e-3 * imu_position_H_mm(fm, pose, k));
    }
  }
}

/// The recording on its grid, with phases flat / flex / free labelled.
inline CalibRecording synthetic_recording(const HandModel& truth, const SyntheticOptions& o) {
  const SyntheticMotion mo(o);
  CalibRecording rec;
  rec.name = "synthetic";
  rec.meta.side = o.side;
  rec.meta.protocol = "calibration";
  rec.dt_s = o.dt_s;
  const double T = o.flat_s + o.flex_s + o.free_s;
  rec.size = static_cast<std::size_t>(T / o.dt_s);
  std::array<bool, kNumSensors> present{};
  present[kHandSensor] = true;
  for (Finger f : kAllFingers)
    if (truth.has_finger(f))
      for (int k = 0; k < kSegmentsPerFinger; ++k) present[sensor_id(f, k)] = true;
  for (SensorId s = 0; s < kNumSensors; ++s) {
    if (!present[s]) continue;
    rec.sensors[s].gyr_rad_s.resize(rec.size);
    rec.sensors[s].dgyr_rad_s2.resize(rec.size);
    rec.sensors[s].acc_m_s2.resize(rec.size);
  }
  auto omega = [&](double t, std::array<Vec3d, kNumSensors>& w) {
    const double h = 1e-5;
    std::array<Quatd, kNumSensors> q0, q1;
    std::array<Vec3d, kNumSensors> p;
    imu_poses(truth, mo, t - h, q0, p);
    imu_poses(truth, mo, t + h, q1, p);
    for (SensorId s = 0; s < kNumSensors; ++s)
      if (present[s]) w[s] = quat_log<double>(q0[s].conjugate() * q1[s]) / (2 * h);
  };
  const Vec3d g_G(0, 0, -9.81);
  std::array<Vec3d, kNumSensors> bias;
  bias.fill(Vec3d::Zero());
  for (const auto& [s, in] : truth.intrinsics)
    if (in.acc_bias_m_s2) bias[s] = *in.acc_bias_m_s2;
  std::array<Mat3d, kNumSensors> C_acc, C_gyr;
  {
    std::mt19937 crng(static_cast<std::mt19937::result_type>(o.seed + 300));
    for (SensorId s = 0; s < kNumSensors; ++s) {
      C_acc[s] = draw_scale_misalignment(crng, o.acc_scale_sd, o.acc_misalignment_sd);
      C_gyr[s] = draw_scale_misalignment(crng, o.gyr_scale_sd, o.gyr_misalignment_sd);
    }
  }
  std::mt19937 nrng(static_cast<std::mt19937::result_type>(o.seed + 400));
  std::normal_distribution<double> white(0.0, 1.0);
  auto noise = [&](double sd) {
    return sd > 0 ? Vec3d(sd * Vec3d(white(nrng), white(nrng), white(nrng))) : Vec3d::Zero();
  };
  for (std::size_t n = 0; n < rec.size; ++n) {
    const double t = n * o.dt_s;
    std::array<Vec3d, kNumSensors> w, wp, wm, pp, pm, p0;
    std::array<Quatd, kNumSensors> q, qq;
    omega(t, w);
    const double hd = 1e-4;
    omega(t + hd, wp);
    omega(t - hd, wm);
    const double ha = 5e-4;
    imu_poses(truth, mo, t, q, p0);
    imu_poses(truth, mo, t + ha, qq, pp);
    imu_poses(truth, mo, t - ha, qq, pm);
    for (SensorId s = 0; s < kNumSensors; ++s) {
      if (!present[s]) continue;
      rec.sensors[s].gyr_rad_s[n] = C_gyr[s] * w[s] + noise(o.gyr_noise_rad_s);
      rec.sensors[s].dgyr_rad_s2[n] = C_gyr[s] * ((wp[s] - wm[s]) / (2 * hd));
      const Vec3d acc_G = (pp[s] - 2 * p0[s] + pm[s]) / (ha * ha);
      rec.sensors[s].acc_m_s2[n] =
          C_acc[s] * (q[s].conjugate() * (acc_G - g_G)) + bias[s] + noise(o.acc_noise_m_s2);
    }
  }
  auto idx = [&](double t) { return static_cast<std::size_t>(t / o.dt_s); };
  rec.phases = {{"flat", 0, idx(o.flat_s)},
                {"flex", idx(o.flat_s), idx(o.flat_s + o.flex_s)},
                {"free", idx(o.flat_s + o.flex_s), rec.size}};
  rec.phases_from_file = true;
  return rec;
}

}  // namespace handkin::calib::testing
