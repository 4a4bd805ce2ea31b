// The simulated world behind a recording: a subject's true hand (which the ideal HandModel of
// truth.yaml only approximates), the motion of a protocol, and the magnetic field. simulate()
// samples a Scenario; tests use it directly to check the sensors against the true motion.
//
// Frames (SPEC §2): G is ENU (z up, y magnetic north), H the hand frame, segment frames as in
// model/hand_model.h. Time t_s is in seconds from the first sample.
//
// True joint kinematics (docs/simulator.md, "Joints"): joint k of a finger, from parent frame P to
// child frame C, with commanded flexion phi and abduction alpha (radians):
//   R_P_C = N * R(f, phi) * R(a, alpha) * Ry(c_phi * phi + c_alpha * alpha)
//   C's origin in P = c + N * (o_f + R(f, phi) * (o_a - R(a, alpha) * o_a - o_f))
// where N = q_neutral (flat pose), c the joint centre (parent's next_centre_mm or the root
// centre), f the flexion axis (z tilted toward x), a the abduction axis (x tilted toward y),
// o_f / o_a the points the axes pass through (non-intersecting axes), c_phi / c_alpha the coupled
// pronation. With ideal_joints: f = z, a = x, o = 0, c = 0, so R_P_C = N Rz(phi) Rx(alpha) and
// the joint angles of SPEC §2 are exactly (phi, alpha, 0).
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "handkin/io/recording.h"
#include "handkin/model/hand_model.h"
#include "handkin/model/names.h"
#include "handkin/model/rotation.h"
#include "handkin/sim/presets.h"
#include "handkin/sim/simulator.h"

namespace handkin::sim {

/// Number of motion channels: per finger 3 joints x (flexion, abduction), then the hand's
/// yaw, roll, pitch (rad) and position x, y, z (m).
constexpr int kFingerChannels = kNumFingers * kSegmentsPerFinger * 2;  // 30
constexpr int kHandYaw = kFingerChannels, kHandRoll = kHandYaw + 1, kHandPitch = kHandYaw + 2;
constexpr int kHandPx = kHandYaw + 3, kHandPy = kHandYaw + 4, kHandPz = kHandYaw + 5;
constexpr int kNumChannels = kHandYaw + 6;  // 36
constexpr int flex_channel(Finger f, int k) { return (static_cast<int>(f) * 3 + k) * 2; }
constexpr int abd_channel(Finger f, int k) { return (static_cast<int>(f) * 3 + k) * 2 + 1; }

using ChannelValues = std::array<double, kNumChannels>;

/// The true parameters of one joint (see the header comment).
struct TrueJoint {
  Quatd q_neutral = Quatd::Identity();
  Vec3d flex_axis = Vec3d::UnitZ();     ///< f, unit, in N's frame
  Vec3d abd_axis = Vec3d::UnitX();      ///< a, unit, in the frame after flexion
  Vec3d flex_point_mm = Vec3d::Zero();  ///< o_f
  Vec3d abd_point_mm = Vec3d::Zero();   ///< o_a
  double pro_per_flex = 0.0;            ///< c_phi
  double pro_per_abd = 0.0;             ///< c_alpha
  /// Largest displacement of the child origin from c over all angles, mm (2 |o_f| + 2 |o_a|).
  double max_origin_shift_mm() const { return 2.0 * (flex_point_mm.norm() + abd_point_mm.norm()); }
};

/// Soft-tissue / textile motion of an IMU on its segment, linear in the joint flexions:
///   q_seg_imu(t) = q_seg_imu * exp(rot_per_flex_prox * phi_k + rot_per_flex_dist * phi_{k+1})
///   p_seg_imu(t) = p_seg_imu + off_per_flex_prox * phi_k + off_per_flex_dist * phi_{k+1}
/// (for the hand IMU, phi_k is the mean MCP flexion and the distal term is unused).
struct TissueMotion {
  Vec3d rot_per_flex_prox = Vec3d::Zero();  ///< rad/rad
  Vec3d rot_per_flex_dist = Vec3d::Zero();
  Vec3d off_per_flex_prox_mm = Vec3d::Zero();  ///< mm/rad
  Vec3d off_per_flex_dist_mm = Vec3d::Zero();
};

/// A subject's true hand: the ideal model of truth.yaml plus what it does not describe.
struct TrueHand {
  /// The nominal ideal model of all five fingers (truth_model() moves its joint centres).
  HandModel model;
  std::array<std::array<TrueJoint, kSegmentsPerFinger>, kNumFingers> joints{};
  std::array<TissueMotion, kNumSensors> tissue{};
  double heading_rad = 0.0;  ///< direction of H's y on the table, about G's z from north
};

/// The true state of the hand at one instant.
struct HandState {
  Quatd q_G_H = Quatd::Identity();
  Vec3d p_G_H_m = Vec3d::Zero();
  struct Finger_ {
    std::array<Quatd, kSegmentsPerFinger> q_H_seg;
    std::array<Vec3d, kSegmentsPerFinger + 1> p_H_origin_mm;  ///< [3] = fingertip
    std::array<Vec3d, kSegmentsPerFinger> angles_rad;         ///< SPEC §2 (flex, abd, pro)
  };
  std::array<Finger_, kNumFingers> fingers{};
  std::array<Quatd, kNumSensors> q_G_imu{};
  std::array<Vec3d, kNumSensors> p_G_imu_m{};
};

class Motion;  // the protocol's channels (sim/src/motion.h)

class Scenario {
 public:
  /// Throws io::InputError for an unknown protocol, a finger mask without fingers beyond 0x1f, or
  /// a non-positive duration.
  explicit Scenario(const SimOptions& options, const SensorPreset& sensors = {},
                    const SubjectPreset& subject = {});
  ~Scenario();
  Scenario(Scenario&&) noexcept;

  const SimOptions& options() const { return options_; }
  const SensorPreset& sensor_preset() const { return sensors_; }
  const TrueHand& hand() const { return hand_; }
  double duration_s() const { return duration_s_; }
  const std::vector<io::Phase>& phases() const { return phases_; }
  /// Sensors present: the hand and the three segments of every simulated finger.
  const std::vector<SensorId>& sensors() const { return sensor_ids_; }
  bool has_magnetometer(SensorId s) const { return sensor_may_have_magnetometer(s); }

  /// Motion channel values at t (radians, metres).
  ChannelValues channels(double t_s) const;
  /// The whole true state at t.
  HandState state(double t_s) const;
  /// Magnetic field at a point of G (earth field plus the disturbance while present), uT in G.
  Vec3d field_G_ut(const Vec3d& p_G_m, double t_s) const;
  /// Gravity in G, m/s^2.
  Vec3d gravity_G() const { return Vec3d(0.0, 0.0, -sensors_.gravity_m_s2); }

  /// True angular velocity of every IMU in its own axes (rad/s) and its specific force
  /// R_imu_G (a_G - g_G) (m/s^2), by 4th-order central differences of the smooth motion with
  /// step h (s). `need_acc` false skips the second derivative.
  void imu_rates(double t_s, std::array<Vec3d, kNumSensors>& omega_imu,
                 std::array<Vec3d, kNumSensors>& f_imu, bool need_acc, double h = 1e-4) const;

 private:
  SimOptions options_;
  SensorPreset sensors_;
  SubjectPreset subject_;
  TrueHand hand_;
  std::unique_ptr<Motion> motion_;
  double duration_s_ = 0.0;
  std::vector<io::Phase> phases_;
  std::vector<SensorId> sensor_ids_;
  // magnetic disturbance
  bool disturbance_ = false;
  Vec3d dipole_p_G_m_ = Vec3d::Zero();
  Vec3d dipole_moment_ = Vec3d::Zero();
  double dist_t0_ = 0.0, dist_t1_ = 0.0, dist_ramp_ = 0.5;
};

/// Draw a subject's true hand from the seed (deterministic). The hand has all five fingers
/// (whatever the selection, so that a subset gives the same subject); ideal_joints and
/// tissue_motion only switch the non-idealities off, they do not change the model.
TrueHand draw_subject(std::uint64_t seed, Side side, bool ideal_joints, bool tissue_motion,
                      const SubjectPreset& preset = {});

/// truth.yaml: the ideal model restricted to the simulated fingers (bit i = finger i), with each
/// joint centre at its functional place (the ball joint nearest the true joint over its range;
/// docs/simulator.md). The flat pose puts every IMU and fingertip where hand.model does.
HandModel truth_model(const TrueHand& hand, unsigned fingers);

/// The true state for given channel values (exposed for the pinch solver and tests).
HandState hand_state(const TrueHand& hand, unsigned fingers, const ChannelValues& ch,
                     bool tissue_motion);

/// Fingertip of finger f in H (mm) for given channel values.
Vec3d true_tip_H_mm(const TrueHand& hand, Finger f, const ChannelValues& ch);

}  // namespace handkin::sim
