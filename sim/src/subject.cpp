// A subject's true hand (draw_subject) and its true kinematics (hand_state).
#include <cmath>

#include "handkin/model/anthropometry.h"
#include "handkin/model/kinematics.h"
#include "handkin/sim/scenario.h"
#include "random.h"

namespace handkin::sim {
namespace {

Quatd random_mount(Gauss& g, const SubjectPreset& p) {
  Vec3d theta = g.vec() * (p.mount_rotation_sd_deg * kRadPerDeg);
  const double max = p.mount_rotation_max_deg * kRadPerDeg;
  if (theta.norm() > max) theta *= max / theta.norm();
  return quat_exp(theta);
}

/// Frame of G in which H lies flat, palm down, H's y toward north: H x -> G z, H y -> G y,
/// H z = x * y -> G -x.
Quatd flat_G_H() {
  Mat3d R;
  R.col(0) = Vec3d::UnitZ();
  R.col(1) = Vec3d::UnitY();
  R.col(2) = -Vec3d::UnitX();
  return Quatd(R);
}

/// Where the ball joint of the ideal model best stands in for the true joint J, as the shift d
/// from the nominal centre c in N's frame (docs/simulator.md, "What truth.yaml says").
Vec3d functional_centre_shift(const TrueJoint& J, bool two_dof) {
  // Least squares over the joint's range: the ball joint at c + N d moves the child's origin by
  // N (I - R) d where the true joint moves it by N s (scenario.h), R = R(f, phi) R(a, alpha) Ry(.).
  // A hinge leaves d free along its axis; the small ridge then picks the point nearest c.
  Mat3d AtA = Mat3d::Zero();
  Vec3d Atb = Vec3d::Zero();
  const int n_abd = two_dof ? 9 : 1;
  const double flex_max = (two_dof ? 60.0 : 90.0) * kRadPerDeg, abd_max = 20.0 * kRadPerDeg;
  for (int i = 0; i < 13; ++i)
    for (int j = 0; j < n_abd; ++j) {
      const double phi = flex_max * i / 12.0;
      const double alpha = two_dof ? abd_max * (2.0 * j / (n_abd - 1) - 1.0) : 0.0;
      const Quatd Rf(Eigen::AngleAxisd(phi, J.flex_axis));
      const Quatd Ra(Eigen::AngleAxisd(alpha, J.abd_axis));
      const Quatd Rp(
          Eigen::AngleAxisd(J.pro_per_flex * phi + J.pro_per_abd * alpha, Vec3d::UnitY()));
      const Mat3d A = Mat3d::Identity() - (Rf * Ra * Rp).toRotationMatrix();
      const Vec3d s =
          J.flex_point_mm + Rf * (J.abd_point_mm - Ra * J.abd_point_mm - J.flex_point_mm);
      AtA += A.transpose() * A;
      Atb += A.transpose() * s;
    }
  AtA += 1e-9 * AtA.trace() * Mat3d::Identity();
  return AtA.ldlt().solve(Atb);
}

}  // namespace

TrueHand draw_subject(std::uint64_t seed, Side side, bool ideal_joints, bool tissue_motion,
                      const SubjectPreset& p) {
  std::mt19937_64 rng = make_rng(seed, Stream::kSubject);
  Gauss g(rng);
  TrueHand hand;
  HandDimensions dims;
  dims.hand_length_mm = p.hand_length_mean_mm + p.hand_length_sd_mm * g.truncated(2.5);
  dims.hand_breadth_mm = p.hand_breadth_mean_mm + p.hand_breadth_sd_mm * g.truncated(2.5);
  // Every finger is drawn whatever the selection, in a fixed order, so that a subset of fingers
  // (or another flag) gives the same hand.
  HandModel m = anthropometric_model(side, dims, 0x1f);
  m.side = side;
  m.subject = "sim-s" + std::to_string(seed);
  m.hand_q_seg_imu = random_mount(g, p);
  Vec3d hand_tissue_rot = g.vec() * (0.5 * p.tissue_rotation_sd);
  Vec3d hand_tissue_off = g.vec() * (0.5 * p.tissue_offset_sd_mm);
  for (Finger f : kAllFingers) {
    const int fi = static_cast<int>(f);
    FingerModel& fm = *m.fingers[fi];
    const Vec3d root_sd = root_centre_sd_mm(f, dims);
    for (int a = 0; a < 3; ++a) fm.root_centre_mm[a] += root_sd[a] * g.truncated(2.5);
    if (f == Finger::kMiddle) fm.root_centre_mm.z() = 0.0;  // H's y points at the middle MCP
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      SegmentModel& s = fm.segments[k];
      const double len =
          s.next_centre_mm.norm() + segment_length_sd_mm(f, k, dims) * g.truncated(2.5);
      const double lx = p.next_centre_lateral_sd_mm * g.truncated(2.5);
      const double lz = p.next_centre_lateral_sd_mm * g.truncated(2.5);
      s.next_centre_mm = Vec3d(lx, std::sqrt(len * len - lx * lx - lz * lz), lz);
      s.q_seg_imu = random_mount(g, p);
      s.p_seg_imu_mm += g.vec() * p.mount_offset_sd_mm;
      s.p_seg_imu_mm.x() = std::max(s.p_seg_imu_mm.x(), 3.0);
      s.p_seg_imu_mm.y() = std::clamp(s.p_seg_imu_mm.y(), 0.2 * len, 0.8 * len);
      const double splay =
          (k == 0 ? 1.0 : 0.5) * p.flat_splay_sd_deg * kRadPerDeg * g.truncated(2.5);
      fm.joints[k].q_neutral =
          fm.joints[k].q_neutral * Quatd(Eigen::AngleAxisd(splay, Vec3d::UnitX()));

      // True joint (drawn always, used unless ideal_joints).
      const bool cmc = f == Finger::kThumb && k == 0;
      const bool two_dof = k == 0 || (f == Finger::kThumb && k == 1);
      const double tilt_sd = (cmc ? p.cmc_axis_tilt_sd_deg : p.axis_tilt_sd_deg) * kRadPerDeg;
      const double off_sd = cmc ? p.cmc_axis_offset_sd_mm : p.axis_offset_sd_mm;
      const double delta = tilt_sd * g.truncated(2.0);
      const double eps = tilt_sd * g.truncated(2.0);
      TrueJoint J;
      J.q_neutral = fm.joints[k].q_neutral;
      J.flex_axis = Vec3d(std::sin(delta), 0.0, std::cos(delta));
      J.abd_axis = Vec3d(std::cos(eps), std::sin(eps), 0.0);
      J.flex_point_mm = g.vec() * off_sd;
      J.abd_point_mm = g.vec() * (two_dof ? off_sd : 0.0);
      J.pro_per_flex = p.coupled_pronation_sd * g.truncated(2.5);
      J.pro_per_abd = (two_dof ? 2.0 : 0.0) * p.coupled_pronation_sd * g.truncated(2.5);
      if (!ideal_joints)
        hand.joints[fi][k] = J;
      else
        hand.joints[fi][k].q_neutral = J.q_neutral;

      TissueMotion t;
      t.rot_per_flex_prox = g.vec() * p.tissue_rotation_sd;
      t.rot_per_flex_dist = g.vec() * (0.5 * p.tissue_rotation_sd);
      t.off_per_flex_prox_mm = g.vec() * p.tissue_offset_sd_mm;
      t.off_per_flex_dist_mm = g.vec() * (0.5 * p.tissue_offset_sd_mm);
      if (k == 2) {
        t.rot_per_flex_dist.setZero();
        t.off_per_flex_dist_mm.setZero();
      }
      if (tissue_motion) hand.tissue[sensor_id(f, k)] = t;
    }
  }
  if (tissue_motion) {
    hand.tissue[kHandSensor].rot_per_flex_prox = hand_tissue_rot;
    hand.tissue[kHandSensor].off_per_flex_prox_mm = hand_tissue_off;
  }
  hand.heading_rad = g.uniform(-kPi, kPi);

  // H's y points at the middle MCP centre (SPEC §2), and the centre truth.yaml gives is the
  // functional one (truth_model). The nominal centre was drawn on H's y; turn H about its x
  // (dorsal, so the flat pose stays flat) until y points at the functional centre instead. This
  // only relabels H: every point and rotation given in H turns with it, the physical hand stays.
  {
    const int mi = static_cast<int>(Finger::kMiddle);
    const TrueJoint& J = hand.joints[mi][0];
    const Vec3d c = m.fingers[mi]->root_centre_mm + J.q_neutral * functional_centre_shift(J, true);
    const Quatd q_Hnew_H(Eigen::AngleAxisd(-std::atan2(c.z(), c.y()), Vec3d::UnitX()));
    m.hand_q_seg_imu = (q_Hnew_H * m.hand_q_seg_imu).normalized();
    hand.tissue[kHandSensor].off_per_flex_prox_mm =
        q_Hnew_H * hand.tissue[kHandSensor].off_per_flex_prox_mm;
    for (Finger f : kAllFingers) {
      const int fi = static_cast<int>(f);
      FingerModel& fm = *m.fingers[fi];
      fm.root_centre_mm = q_Hnew_H * fm.root_centre_mm;
      fm.joints[0].q_neutral = (q_Hnew_H * fm.joints[0].q_neutral).normalized();
      hand.joints[fi][0].q_neutral = (q_Hnew_H * hand.joints[fi][0].q_neutral).normalized();
    }
  }
  hand.model = m;
  return hand;
}

HandState hand_state(const TrueHand& hand, unsigned fingers, const ChannelValues& ch,
                     bool tissue_motion) {
  HandState s;
  s.q_G_H = Quatd(Eigen::AngleAxisd(ch[kHandYaw], Vec3d::UnitZ())) * flat_G_H() *
            Quatd(Eigen::AngleAxisd(ch[kHandRoll], Vec3d::UnitY())) *
            Quatd(Eigen::AngleAxisd(ch[kHandPitch], Vec3d::UnitZ()));
  s.p_G_H_m = Vec3d(ch[kHandPx], ch[kHandPy], ch[kHandPz]);
  const Mat3d R_G_H = s.q_G_H.toRotationMatrix();
  for (Finger f : kAllFingers) {
    const int fi = static_cast<int>(f);
    if (!(fingers & (1u << fi)) || !hand.model.fingers[fi]) continue;
    const FingerModel& fm = *hand.model.fingers[fi];
    HandState::Finger_& out = s.fingers[fi];
    Quatd q_H_parent = Quatd::Identity();
    Vec3d centre_H = fm.root_centre_mm;  // joint centre c in H
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const TrueJoint& J = hand.joints[fi][k];
      const double phi = ch[flex_channel(f, k)], alpha = ch[abd_channel(f, k)];
      const Quatd Rf(Eigen::AngleAxisd(phi, J.flex_axis));
      const Quatd Ra(Eigen::AngleAxisd(alpha, J.abd_axis));
      const Quatd Rp(
          Eigen::AngleAxisd(J.pro_per_flex * phi + J.pro_per_abd * alpha, Vec3d::UnitY()));
      const Quatd q_P_C = J.q_neutral * Rf * Ra * Rp;
      const Vec3d shift_P =
          J.q_neutral *
          (J.flex_point_mm + Rf * (J.abd_point_mm - Ra * J.abd_point_mm - J.flex_point_mm));
      out.p_H_origin_mm[k] = centre_H + q_H_parent * shift_P;
      const Quatd q_H_seg = (q_H_parent * q_P_C).normalized();
      out.q_H_seg[k] = q_H_seg;
      const CardanZXY<double> a = joint_angles(J.q_neutral, q_P_C);
      out.angles_rad[k] = Vec3d(a.flex, a.abd, a.pro);
      centre_H = out.p_H_origin_mm[k] + q_H_seg * fm.segments[k].next_centre_mm;
      q_H_parent = q_H_seg;
    }
    out.p_H_origin_mm[3] = centre_H;
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const SensorId sid = sensor_id(f, k);
      const SegmentModel& seg = fm.segments[k];
      Quatd q_seg_imu = seg.q_seg_imu;
      Vec3d p_seg_imu = seg.p_seg_imu_mm;
      if (tissue_motion) {
        const TissueMotion& tm = hand.tissue[sid];
        const double phi_p = ch[flex_channel(f, k)];
        const double phi_d = k + 1 < kSegmentsPerFinger ? ch[flex_channel(f, k + 1)] : 0.0;
        q_seg_imu = q_seg_imu *
                    quat_exp<double>(tm.rot_per_flex_prox * phi_p + tm.rot_per_flex_dist * phi_d);
        p_seg_imu += tm.off_per_flex_prox_mm * phi_p + tm.off_per_flex_dist_mm * phi_d;
      }
      const Vec3d p_H_imu = out.p_H_origin_mm[k] + out.q_H_seg[k] * p_seg_imu;
      s.q_G_imu[sid] = (s.q_G_H * out.q_H_seg[k] * q_seg_imu).normalized();
      s.p_G_imu_m[sid] = s.p_G_H_m + R_G_H * (1e-3 * p_H_imu);
    }
  }
  Quatd q_H_imu = hand.model.hand_q_seg_imu;
  Vec3d p_H_imu = Vec3d::Zero();
  if (tissue_motion) {
    double mean_mcp = 0.0;
    for (Finger f : kAllFingers) mean_mcp += ch[flex_channel(f, 0)] / kNumFingers;
    const TissueMotion& tm = hand.tissue[kHandSensor];
    q_H_imu = q_H_imu * quat_exp<double>(tm.rot_per_flex_prox * mean_mcp);
    p_H_imu = tm.off_per_flex_prox_mm * mean_mcp;
  }
  s.q_G_imu[kHandSensor] = (s.q_G_H * q_H_imu).normalized();
  s.p_G_imu_m[kHandSensor] = s.p_G_H_m + R_G_H * (1e-3 * p_H_imu);
  return s;
}

Vec3d true_tip_H_mm(const TrueHand& hand, Finger f, const ChannelValues& ch) {
  const HandState s = hand_state(hand, 1u << static_cast<int>(f), ch, false);
  return s.fingers[static_cast<int>(f)].p_H_origin_mm[3];
}

HandModel truth_model(const TrueHand& hand, unsigned fingers) {
  HandModel m = hand.model;
  for (Finger f : kAllFingers) {
    const int fi = static_cast<int>(f);
    if (!(fingers & (1u << fi))) {
      m.fingers[fi].reset();
      continue;
    }
    FingerModel& fm = *m.fingers[fi];
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const TrueJoint& J = hand.joints[fi][k];
      const Vec3d d = functional_centre_shift(J, k == 0);
      Vec3d& centre = k == 0 ? fm.root_centre_mm : fm.segments[k - 1].next_centre_mm;
      centre += J.q_neutral * d;
      // draw_subject turned H so that its y points at this centre: z is 0 but for rounding.
      if (f == Finger::kMiddle && k == 0) centre.z() = 0.0;
      fm.segments[k].next_centre_mm -= d;
      fm.segments[k].p_seg_imu_mm -= d;
    }
  }
  return m;
}

}  // namespace handkin::sim
