#include "handkin/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "handkin/io/errors.h"
#include "motion.h"
#include "random.h"

namespace handkin::sim {
namespace {
std::string number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
}  // namespace

Scenario::Scenario(const SimOptions& options, const SensorPreset& sensors,
                   const SubjectPreset& subject)
    : options_(options), sensors_(sensors), subject_(subject) {
  if (options.fingers > 0x1f)
    throw io::InputError("", 0, "fingers",
                         "--fingers: found mask " + std::to_string(options.fingers) +
                             ", expected a subset of thumb, index, middle, ring, little");
  if (options.duration_s && !(*options.duration_s > 0.0 && *options.duration_s <= kMaxDurationS))
    throw io::InputError("", 0, "duration_s",
                         "--duration-s: found " + number(*options.duration_s) +
                             ", expected a positive number of seconds, at most " +
                             number(kMaxDurationS) + " (24 h)");
  hand_ = draw_subject(options.seed, options.side, options.ideal_joints, options.sensor_errors,
                       subject_);
  ProtocolMotion pm = build_protocol(options, hand_);
  motion_ = std::make_unique<Motion>(std::move(pm.motion));
  duration_s_ = options.duration_s.value_or(pm.duration_s);
  for (io::Phase ph : pm.phases) {
    if (ph.start_s >= duration_s_) continue;
    // A trailing phase that reaches the natural end continues while the hand rests there.
    if (std::abs(ph.end_s - pm.duration_s) < 1e-9 && duration_s_ > pm.duration_s)
      ph.end_s = duration_s_;
    ph.end_s = std::min(ph.end_s, duration_s_);
    phases_.push_back(ph);
  }
  sensor_ids_.push_back(kHandSensor);
  for (Finger f : kAllFingers)
    if (options.fingers & (1u << static_cast<int>(f)))
      for (int k = 0; k < kSegmentsPerFinger; ++k) sensor_ids_.push_back(sensor_id(f, k));

  if (options.magnetic_disturbance) {
    // A ferromagnetic object (a steel tool, a table leg) is brought near the hand for the middle
    // third of the recording: a dipole at disturbance_distance_m from the hand's position then.
    std::mt19937_64 rng = make_rng(options.seed, Stream::kField, 0, options.trial);
    Gauss g(rng);
    disturbance_ = true;
    dist_t0_ = 0.35 * duration_s_;
    dist_t1_ = 0.65 * duration_s_;
    dist_ramp_ = std::min(0.5, 0.1 * duration_s_);
    const ChannelValues mid = channels(0.5 * (dist_t0_ + dist_t1_));
    const double bearing = g.uniform(-kPi, kPi);
    dipole_p_G_m_ = Vec3d(mid[kHandPx], mid[kHandPy], mid[kHandPz]) +
                    sensors_.disturbance_distance_m *
                        Vec3d(std::cos(bearing), std::sin(bearing), -0.3).normalized();
    dipole_moment_ = sensors_.disturbance_moment_a_m2 * g.vec().normalized();
    phases_.push_back({"magnetic_disturbance", dist_t0_, dist_t1_});
  }
  std::stable_sort(phases_.begin(), phases_.end(),
                   [](const io::Phase& a, const io::Phase& b) { return a.start_s < b.start_s; });
}

Scenario::~Scenario() = default;
Scenario::Scenario(Scenario&&) noexcept = default;

ChannelValues Scenario::channels(double t_s) const { return motion_->eval(t_s); }

HandState Scenario::state(double t_s) const {
  return hand_state(hand_, options_.fingers, channels(t_s), options_.sensor_errors);
}

Vec3d Scenario::field_G_ut(const Vec3d& p_G_m, double t_s) const {
  const double dip = sensors_.earth_dip_deg * kRadPerDeg;
  Vec3d b = sensors_.earth_field_ut * Vec3d(0.0, std::cos(dip), -std::sin(dip));
  if (disturbance_ && t_s > dist_t0_ && t_s < dist_t1_) {
    const double w =
        smoothstep7((t_s - dist_t0_) / dist_ramp_) * smoothstep7((dist_t1_ - t_s) / dist_ramp_);
    Vec3d r = p_G_m - dipole_p_G_m_;
    const double d = std::max(r.norm(), 0.03);
    const Vec3d u = r / r.norm();
    // B = mu0 / (4 pi) (3 (m . u) u - m) / d^3, in T; mu0 / (4 pi) = 1e-7; to uT: 1e6.
    b += w * 1e-7 * 1e6 * (3.0 * dipole_moment_.dot(u) * u - dipole_moment_) / (d * d * d);
  }
  return b;
}

void Scenario::imu_rates(double t_s, std::array<Vec3d, kNumSensors>& omega_imu,
                         std::array<Vec3d, kNumSensors>& f_imu, bool need_acc, double h) const {
  const HandState sm2 = state(t_s - 2 * h), sm1 = state(t_s - h);
  const HandState sp1 = state(t_s + h), sp2 = state(t_s + 2 * h);
  HandState s0;
  if (need_acc) s0 = state(t_s);
  for (SensorId id : sensor_ids_) {
    // q(t) by the same hemisphere as q(t - h); q_dot by the 4th-order central difference;
    // omega_body = 2 vec(q^* q_dot) (q at t from the symmetric average, renormalised).
    auto align = [&](const Quatd& q) {
      return q.coeffs().dot(sm1.q_G_imu[id].coeffs()) < 0 ? Quatd(-q.coeffs()) : q;
    };
    const Eigen::Vector4d a = align(sm2.q_G_imu[id]).coeffs(), b = sm1.q_G_imu[id].coeffs();
    const Eigen::Vector4d c = align(sp1.q_G_imu[id]).coeffs(), d = align(sp2.q_G_imu[id]).coeffs();
    const Eigen::Vector4d qdot = (a - 8.0 * b + 8.0 * c - d) / (12.0 * h);
    // q(t) ~ (4 (b + c) - (a + d)) / 6 to 4th order.
    Quatd q((4.0 * (b + c) - (a + d)) / 6.0);
    q.normalize();
    const Quatd qd(qdot);
    omega_imu[id] = 2.0 * (q.conjugate() * qd).vec();
    if (need_acc) {
      const Vec3d acc_G = (-sp2.p_G_imu_m[id] + 16.0 * sp1.p_G_imu_m[id] - 30.0 * s0.p_G_imu_m[id] +
                           16.0 * sm1.p_G_imu_m[id] - sm2.p_G_imu_m[id]) /
                          (12.0 * h * h);
      f_imu[id] = s0.q_G_imu[id].conjugate() * (acc_G - gravity_G());
    }
  }
}

}  // namespace handkin::sim
