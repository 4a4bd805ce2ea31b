// Noise-free synthetic recordings for the estimator tests, built from model/kinematics.h alone:
// a smooth motion of the hand in G and of every joint (ideal joints: MCP flexion and abduction,
// interphalangeal flexion only, thumb CMC flexion and abduction), with exact gyroscope (200 Hz),
// accelerometer and magnetometer (100 Hz, on every other gyroscope instant) readings at each IMU.
// run_all(): every estimate of an estimator fed a list of samples.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "handkin/estimator/hand_estimator.h"
#include "handkin/io/imu_sample.h"
#include "handkin/model/anthropometry.h"
#include "handkin/model/hand_model.h"
#include "handkin/model/kinematics.h"

namespace handkin::test {

struct SynthOptions {
  double duration_s = 4.0;
  double rate_scale = 1.0;  ///< scales the joint motion frequency
  bool magnetometers = true;
  double hand_motion = 1.0;  ///< 0: the hand still
};

struct SynthTruth {
  std::vector<std::int64_t> t_ns;  ///< gyroscope instants (estimate rows)
  std::vector<std::array<Vec3d, kNumFingers>> tip_mm;
  std::vector<std::array<std::array<Quatd, 3>, kNumFingers>> q_pc;
};

/// A model with non-trivial sensor mountings.
inline HandModel synth_model() {
  HandModel m = anthropometric_model(Side::kLeft, HandDimensions{});
  m.hand_q_seg_imu = quat_exp<double>(Vec3d(0.1, -0.2, 0.3));
  for (Finger f : kAllFingers) {
    auto& fm = m.finger(f);
    for (int k = 0; k < 3; ++k) {
      const double a = 0.1 * (1 + static_cast<int>(f)) + 0.2 * k;
      fm.segments[k].q_seg_imu = quat_exp<double>(Vec3d(a, -0.5 * a, 0.3 - a));
      fm.segments[k].p_seg_imu_mm = Vec3d(6.0, 0.5 * fm.segments[k].length_mm(), 1.0);
    }
  }
  return m;
}

/// 0 at t <= 0, 1 at t >= 1 s, smooth in between (the motion starts from rest, as recordings do).
inline double synth_envelope(double t) {
  if (t <= 0.0) return 0.0;
  if (t >= 1.0) return 1.0;
  return t * t * t * (10.0 - 15.0 * t + 6.0 * t * t);
}

inline std::array<CardanZXY<double>, 3> synth_angles(Finger f, double t, double scale) {
  std::array<CardanZXY<double>, 3> a{};
  const double env = synth_envelope(t);
  const double w = 2.0 * kPi * 0.8 * scale * (1.0 + 0.05 * static_cast<int>(f));
  auto flex = [&](double amp_deg, double freq) {
    return amp_deg * kRadPerDeg * 0.5 * (1.0 - std::cos(freq * w * t));
  };
  if (f == Finger::kThumb) {
    a[0].flex = 25.0 * kRadPerDeg * std::sin(0.7 * w * t);
    a[0].abd = 20.0 * kRadPerDeg * std::sin(0.5 * w * t);
    a[1].flex = 0.5 * 40.0 * kRadPerDeg * (1.0 - std::cos(w * t));
    a[1].abd = 0.0;
    a[2].flex = 0.5 * 50.0 * kRadPerDeg * (1.0 - std::cos(w * t));
  } else {
    a[0].flex = flex(60.0, 1.0);
    a[0].abd = 10.0 * kRadPerDeg * std::sin(0.6 * w * t);
    a[1].flex = flex(80.0, 1.3);
    a[2].flex = flex(50.0, 0.9);
  }
  for (auto& c : a) c.flex *= env, c.abd *= env, c.pro *= env;
  return a;
}

inline Quatd synth_q_G_H(double t, double hm) {
  const Quatd base = quat_exp<double>(Vec3d(0.0, 0.5, 0.2));
  hm *= synth_envelope(t);
  return base * quat_exp<double>(Vec3d(hm * 0.4 * std::sin(1.1 * t), hm * 0.3 * std::sin(0.7 * t),
                                       hm * 0.6 * std::sin(0.5 * t)));
}
inline Vec3d synth_p_G_H_m(double t, double hm) {
  hm *= synth_envelope(t);
  return hm * Vec3d(0.05 * std::sin(1.3 * t), 0.04 * std::cos(0.9 * t), 0.03 * std::sin(1.7 * t));
}

/// Orientation and position in G (m) of sensor id's IMU at time t.
inline void synth_imu_pose(const HandModel& m, SensorId id, double t, const SynthOptions& o,
                           Quatd* q_G_imu, Vec3d* p_G_m) {
  const Quatd qGH = synth_q_G_H(t, o.hand_motion);
  const Vec3d pGH = synth_p_G_H_m(t, o.hand_motion);
  if (id == kHandSensor) {
    *q_G_imu = qGH * m.hand_q_seg_imu;
    *p_G_m = pGH;
    return;
  }
  const Finger f = sensor_finger(id);
  const int k = sensor_segment_index(id);
  const auto& fm = m.finger(f);
  const auto ang = synth_angles(f, t, o.rate_scale);
  std::array<Quatd, 3> q;
  for (int j = 0; j < 3; ++j) q[j] = joint_rotation(fm.joints[j].q_neutral, ang[j]);
  const FingerPose<double> pose = forward_kinematics(fm, q);
  *q_G_imu = qGH * pose.q_H_seg[k] * fm.segments[k].q_seg_imu;
  *p_G_m = pGH + qGH * (imu_position_H_mm(fm, pose, k) * 1e-3);
}

inline std::vector<ImuSample> synth_samples(const HandModel& m, const SynthOptions& o,
                                            SynthTruth* truth) {
  std::vector<ImuSample> out;
  const std::int64_t t0 = 1'000'000'000;
  const std::int64_t step = 5'000'000;  // 200 Hz
  const int n = static_cast<int>(o.duration_s * 200.0);
  const Vec3d g(0, 0, -9.81), mG(0.0, 20.0, -40.0);
  const double h = 1e-4;
  for (int i = 0; i < n; ++i) {
    const double t = i * 0.005;
    const std::int64_t tn = t0 + i * step;
    for (SensorId id = 0; id < kNumSensors; ++id) {
      if (id != kHandSensor && !m.has_finger(sensor_finger(id))) continue;
      Quatd qa, qb, q0;
      Vec3d pa, pb, p0;
      synth_imu_pose(m, id, t - h, o, &qa, &pa);
      synth_imu_pose(m, id, t + h, o, &qb, &pb);
      synth_imu_pose(m, id, t, o, &q0, &p0);
      ImuSample s;
      s.t_ns = tn;
      s.sensor = id;
      s.has_gyr = true;
      s.gyr_rad_s = quat_log<double>(Quatd(qa.conjugate() * qb)) / (2.0 * h);
      if (i % 2 == 0) {
        s.has_acc = true;
        const Vec3d a = (pa - 2.0 * p0 + pb) / (h * h);
        s.acc_m_s2 = q0.conjugate() * (a - g);
        if (o.magnetometers && sensor_may_have_magnetometer(id)) {
          s.has_mag = true;
          s.mag_ut = q0.conjugate() * mG;
        }
      }
      out.push_back(s);
    }
    if (truth) {
      truth->t_ns.push_back(tn);
      // Given values for the fingers the model lacks too (`{}` leaves Eigen types unset).
      std::array<Vec3d, kNumFingers> tips;
      tips.fill(Vec3d::Zero());
      std::array<std::array<Quatd, 3>, kNumFingers> qs;
      for (auto& q : qs) q.fill(Quatd::Identity());
      for (Finger f : kAllFingers) {
        if (!m.has_finger(f)) continue;
        const auto ang = synth_angles(f, t, o.rate_scale);
        for (int j = 0; j < 3; ++j)
          qs[static_cast<int>(f)][j] = joint_rotation(m.finger(f).joints[j].q_neutral, ang[j]);
        tips[static_cast<int>(f)] =
            forward_kinematics(m.finger(f), qs[static_cast<int>(f)]).tip_mm();
      }
      truth->tip_mm.push_back(tips);
      truth->q_pc.push_back(qs);
    }
  }
  return out;
}

/// Pushes every sample through `est` and collects every estimate, the last ones after finish().
inline std::vector<HandEstimate> run_all(HandEstimator& est,
                                         const std::vector<ImuSample>& samples) {
  std::vector<HandEstimate> rows;
  HandEstimate e;
  for (const auto& s : samples) {
    est.push(s);
    while (est.pop(&e)) rows.push_back(e);
  }
  est.finish();
  while (est.pop(&e)) rows.push_back(e);
  return rows;
}

}  // namespace handkin::test
