#include "handkin/estimator/hand_estimator.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "handkin/io/errors.h"
#include "handkin/model/kinematics.h"

namespace handkin {
namespace {

/// The model's intrinsics applied to a raw sample, still in the IMU's axes:
///   T_gyr (gyr - gyr_bias),  T_acc (acc - acc_bias),  mag_soft_iron * (mag - mag_hard_iron).
ImuSample apply_intrinsics(const ImuSample& raw, const ImuIntrinsics& in) {
  ImuSample s = raw;
  if (s.has_gyr) {
    if (in.gyr_bias_rad_s) s.gyr_rad_s -= *in.gyr_bias_rad_s;
    if (in.gyr_scale_misalignment) s.gyr_rad_s = *in.gyr_scale_misalignment * s.gyr_rad_s;
  }
  if (s.has_acc) {
    if (in.acc_bias_m_s2) s.acc_m_s2 -= *in.acc_bias_m_s2;
    if (in.acc_scale_misalignment) s.acc_m_s2 = *in.acc_scale_misalignment * s.acc_m_s2;
  }
  if (s.has_mag) {
    if (in.mag_hard_iron_ut) s.mag_ut -= *in.mag_hard_iron_ut;
    if (in.mag_soft_iron) s.mag_ut = *in.mag_soft_iron * s.mag_ut;
  }
  return s;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A duration in ns as seconds with ms resolution, for the warnings.
std::string seconds_text(std::int64_t dt_ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", static_cast<double>(dt_ns) * 1e-9);
  return buf;
}

void merge_sample(ImuSample& into, const ImuSample& s) {
  auto dup = [&](const char* ch) {
    throw std::invalid_argument("sensor " + sensor_name(s.sensor) + " has its " + ch +
                                " channel twice at timestamp " + std::to_string(s.t_ns) + " ns");
  };
  if (s.has_gyr) {
    if (into.has_gyr) dup("gyr");
    into.has_gyr = true;
    into.gyr_rad_s = s.gyr_rad_s;
  }
  if (s.has_acc) {
    if (into.has_acc) dup("acc");
    into.has_acc = true;
    into.acc_m_s2 = s.acc_m_s2;
  }
  if (s.has_mag) {
    if (into.has_mag) dup("mag");
    into.has_mag = true;
    into.mag_ut = s.mag_ut;
  }
}

}  // namespace

HandEstimator::HandEstimator(const HandModel& model, const EstimatorParams& params,
                             const RecordingInfo& info)
    : model_(model), params_(params), hand_(params.hand) {
  const auto problems = validate(model);
  if (!problems.empty()) {
    std::string msg = "invalid hand model:";
    for (const auto& p : problems) msg += "\n  " + p;
    throw std::invalid_argument(msg);
  }
  if (!(params.sensor_timeout_s > 0.0) || !std::isfinite(params.sensor_timeout_s))
    throw std::invalid_argument("EstimatorParams::sensor_timeout_s must be > 0, found " +
                                std::to_string(params.sensor_timeout_s));
  timeout_ns_ = static_cast<std::int64_t>(std::llround(params.sensor_timeout_s * 1e9));
  const double range_dps = info.gyr_range_dps.value_or(params.default_gyr_range_dps);
  clip_threshold_rad_s_ =
      range_dps > 0.0 ? (1.0 - params.finger.clip_margin) * range_dps * kRadPerDeg : 0.0;

  in_model_.fill(false);
  in_model_[kHandSensor] = true;
  q_H_imu_hand_ = model.hand_q_seg_imu.normalized();
  for (SensorId id = 0; id < kNumSensors; ++id) {
    if (id != kHandSensor && !model.has_finger(sensor_finger(id))) continue;
    in_model_[id] = true;
    R_seg_imu_[id] = model.q_seg_imu(id).normalized().toRotationMatrix();
    auto it = model.intrinsics.find(id);
    if (it != model.intrinsics.end()) intr_[id] = it->second;
  }
  for (Finger f : kAllFingers) {
    if (!model.has_finger(f)) continue;
    std::uint32_t& m = finger_mask_[static_cast<int>(f)];
    m = 1u << kHandSensor;
    for (int k = 0; k < 3; ++k) m |= 1u << sensor_id(f, k);
    fingers_[static_cast<int>(f)].emplace(FingerGeometry::from_model(model, f), params.finger);
  }

  // Columns (SPEC §3 names, then diagnostics).
  for (const char* c :
       {"hand_qw", "hand_qx", "hand_qy", "hand_qz", "hand_px_m", "hand_py_m", "hand_pz_m"})
    columns_.emplace_back(c);
  for (Finger f : kAllFingers) {
    if (!model.has_finger(f)) continue;
    const std::string fn(finger_name(f));
    for (const char* a : {"x", "y", "z"}) columns_.push_back(fn + "_tip_" + a + "_mm");
    for (int k = 0; k < 3; ++k)
      for (const char* a : {"flex", "abd", "pro"})
        columns_.push_back(joint_name(f, k) + "_" + a + "_deg");
    for (int k = 0; k < 3; ++k)
      for (const char* a : {"qw", "qx", "qy", "qz"})
        columns_.push_back(segment_name(f, k) + "_" + a);
  }
  columns_.emplace_back("hand_valid");
  columns_.emplace_back("hand_mag_rejected");
  columns_.emplace_back("hand_at_rest");
  for (Finger f : kAllFingers) {
    if (!model.has_finger(f)) continue;
    const std::string fn(finger_name(f));
    for (const char* d :
         {"_valid", "_acc_accepted", "_acc_rejected", "_mag_rejected", "_gyr_clipped"})
      columns_.push_back(fn + d);
  }
  s_.ready.resize(8);
  s_.pending_has.fill(false);
}

const FingerFilter* HandEstimator::finger_filter(Finger f) const {
  const auto& o = fingers_[static_cast<int>(f)];
  return o ? &*o : nullptr;
}

void HandEstimator::push(const ImuSample& s) {
  if (s.sensor < 0 || s.sensor >= kNumSensors)
    throw std::invalid_argument("sensor id " + std::to_string(s.sensor) + " out of range");
  if (s.t_ns > kMaxAbsTimestampNs || s.t_ns < -kMaxAbsTimestampNs)
    throw std::invalid_argument("timestamp " + std::to_string(s.t_ns) +
                                " ns beyond +-2^62 ns (time differences would overflow)");
  if (s_.have_time && s.t_ns < s_.t_last_ns) {
    throw std::invalid_argument("time went backwards: " + std::to_string(s.t_ns) + " ns after " +
                                std::to_string(s_.t_last_ns) + " ns");
  }
  if (s_.have_time && s.t_ns > s_.t_last_ns) process_instant_();
  s_.have_time = true;
  s_.t_last_ns = s.t_ns;
  if (!in_model_[s.sensor]) {
    if (!(s_.unknown_sensors_warned & (1u << s.sensor))) {
      s_.unknown_sensors_warned |= 1u << s.sensor;
      io::warn("sensor " + sensor_name(s.sensor) +
               " is not in the hand model; its samples are ignored");
    }
    return;
  }
  if (s.sensor == kHandSensor && s.has_gyr && !s_.rate_checked) check_rate_(s.t_ns);
  if (s.has_gyr) neighbours_turn_(s);
  const bool drop_acc = faulty_accelerometer_(s);  // before the gyroscope's bookkeeping moves on
  const bool drop_gyr = stuck_gyroscope_(s);
  ImuSample in = s;
  if (drop_gyr) in.has_gyr = false;
  if (drop_acc) in.has_acc = false;
  if (!in.has_gyr && !in.has_acc && !in.has_mag) return;
  ImuSample& p = s_.pending[s.sensor];
  if (!s_.pending_has[s.sensor]) {
    p = ImuSample{};
    p.t_ns = s.t_ns;
    p.sensor = s.sensor;
    s_.pending_has[s.sensor] = true;
  }
  merge_sample(p, in);
}

void HandEstimator::check_rate_(std::int64_t t) {
  // Timestamps in another unit than SPEC §2's nanoseconds (µs or ms read as ns give a 200 Hz
  // gyroscope 200 kHz or 200 MHz; every step's dt is then that much too short) are said once,
  // from the hand gyroscope's first kRateSamples samples.
  constexpr int kRateSamples = 200;
  if (s_.rate_count++ == 0) s_.rate_first_ns = t;
  if (s_.rate_count < kRateSamples) return;
  s_.rate_checked = true;
  const double span_s = 1e-9 * static_cast<double>(t - s_.rate_first_ns);
  const double hz = span_s > 0.0 ? (kRateSamples - 1) / span_s : 0.0;
  if (hz > 20000.0 || (hz > 0.0 && hz < 1.0))
    io::warn("the hand gyroscope's first " + std::to_string(kRateSamples) + " samples come at " +
             std::to_string(std::lround(hz)) +
             " Hz: expected timestamp_ns in nanoseconds (SPEC §2), which give an IMU's rate of "
             "1 Hz to 20 kHz; the filters integrate the times as nanoseconds");
}

void HandEstimator::unpaired_check_(int f, std::int64_t t) {
  // A finger steps once its four sensors have delivered gyroscope and accelerometer at one
  // instant (rows with one timestamp, SPEC §3). Sensors that all deliver, but never at one
  // instant (per-sensor timestamps that differ by a microsecond), would leave it unestimated
  // without a word: after kUnpairedNs of it, say so once.
  constexpr std::int64_t kUnpairedNs = 2'000'000'000;
  const auto& ff = fingers_[f];
  auto& w = s_.unpaired[f];
  if (ff->initialised()) {
    w = HandEstimatorState::Unpaired{};
    return;
  }
  if (!w.waiting) {
    w.waiting = true;
    w.since_ns = t;
  }
  if (w.warned || t - w.since_ns < kUnpairedNs) return;
  bool all_deliver = true;
  for (int k = 0; k < kFingerSensors; ++k) {
    const SensorId id = k == 0 ? kHandSensor : sensor_id(static_cast<Finger>(f), k - 1);
    all_deliver = all_deliver && (s_.gyr_seen & (1u << id)) && !(s_.silent & (1u << id));
  }
  if (!all_deliver) return;  // a silent sensor is named by the silence warning
  w.warned = true;
  std::string names;  // (only here: nothing is allocated per instant while the finger waits)
  for (int k = 0; k < kFingerSensors; ++k)
    names += (k == 0 ? "" : ", ") +
             sensor_name(k == 0 ? kHandSensor : sensor_id(static_cast<Finger>(f), k - 1));
  fault_warn_("finger " + std::string(finger_name(static_cast<Finger>(f))) + " not estimated for " +
              seconds_text(t - w.since_ns) + " up to " + std::to_string(t) + " ns: its sensors (" +
              names +
              ") deliver, but never gyroscope and accelerometer at one instant; expected the "
              "rows of one sampling instant to carry the same timestamp_ns (SPEC §3), and "
              "accelerometers that read gravity");
}

bool HandEstimator::faulty_accelerometer_(const ImuSample& s) {
  // docs/estimator.md "Faults": an accelerometer whose three axes hold one value for at least
  // kHeldNs while the chip's gyroscope turns it by more than kTurnRad about axes that move
  // gravity's direction (the rate's part perpendicular to the held reading, integrated), and one
  // that reads no gravity for kHeldNs (|a| < kNoGravity: off or disconnected; no hand motion
  // keeps a chip in free fall that long). Their samples are dropped from then on (the finger runs
  // on gyroscopes and constraints; a finger or hand that has not started waits for an
  // accelerometer); each fault is named once, when it has lasted kHeldNs.
  constexpr std::int64_t kHeldNs = 250'000'000, kHeldStepNs = 100'000'000;
  constexpr double kTurnRad = 30.0 * kRadPerDeg, kNoGravity = 2.0;
  HandEstimatorState::HeldAcc& a = s_.held_acc[s.sensor];
  const HandEstimatorState::HeldGyro& g = s_.held[s.sensor];
  auto who = [&] { return "sensor " + sensor_name(s.sensor) + " accelerometer"; };
  // The gyroscope turns a held accelerometer (rate of before this sample over the step).
  if (s.has_gyr && a.active && !a.stuck && g.active && s.t_ns > g.t_last_ns &&
      s.t_ns - g.t_last_ns <= kHeldStepNs) {
    const double n = a.value.norm();
    if (n > 0.0)
      a.turned_rad +=
          g.value.cross(a.value / n).norm() * 1e-9 * static_cast<double>(s.t_ns - g.t_last_ns);
    if (a.turned_rad > kTurnRad && s.t_ns - a.t_start_ns >= kHeldNs) {
      a.stuck = true;
      fault_warn_(who() + " has held [" + std::to_string(a.value.x()) + ", " +
                  std::to_string(a.value.y()) + ", " + std::to_string(a.value.z()) +
                  "] m/s2 since " + std::to_string(a.t_start_ns) +
                  " ns while its gyroscope turned the chip by " +
                  std::to_string(std::lround(a.turned_rad * kDegPerRad)) +
                  " deg: a stuck chip; its accelerometer is not used until it reads again");
    }
  }
  if (!s.has_acc) return false;
  if (!(a.active && s.acc_m_s2 == a.value && s.t_ns - a.t_last_ns <= kHeldStepNs)) {
    if (a.stuck)
      fault_warn_(who() + " reads again at " + std::to_string(s.t_ns) + " ns: used again");
    a = HandEstimatorState::HeldAcc{};
    a.active = true;
    a.value = s.acc_m_s2;
    a.t_start_ns = s.t_ns;
  }
  a.t_last_ns = s.t_ns;
  HandEstimatorState::NoGravity& d = s_.no_gravity[s.sensor];
  const bool no_gravity = s.acc_m_s2.norm() < kNoGravity;
  if (no_gravity) {
    if (!d.active) d.active = true, d.since_ns = s.t_ns;
    if (!d.warned && s.t_ns - d.since_ns >= kHeldNs) {
      d.warned = true;
      fault_warn_(who() + " has read no gravity (|a| < 2 m/s2) since " +
                  std::to_string(d.since_ns) +
                  " ns: off or disconnected; such readings are not used");
    }
  } else if (d.active) {
    if (d.warned)
      fault_warn_(who() + " reads gravity again at " + std::to_string(s.t_ns) + " ns: used again");
    d = HandEstimatorState::NoGravity{};
  }
  // A moment without gravity is real specific force (a fast downward swing): only a lasting one
  // (named above), or one before the chip has ever shown gravity (no tilt to start from), drops
  // the readings.
  const std::uint32_t bit = 1u << s.sensor;
  if (!no_gravity) s_.acc_gravity_seen |= bit;
  return a.stuck || (no_gravity && (d.warned || !(s_.acc_gravity_seen & bit)));
}

void HandEstimator::neighbours_turn_(const ImuSample& s) {
  // A finger chip frozen whole (gyroscope and accelerometer holding one reading each, a chip at
  // rest as far as it tells) is contradicted by the chips next to it in the chain (the hand for
  // a finger's first segment) turning against it: the joint between two chips turns at least at
  // | |w_a| - |w_b| |. Over each gyroscope step of sensor s (not while s is flagged stuck), that
  // is added to the neighbours whose gyroscope holds.
  constexpr std::int64_t kHeldStepNs = 100'000'000;
  const HandEstimatorState::HeldGyro& me = s_.held[s.sensor];
  if (!me.active || me.stuck || s.t_ns <= me.t_last_ns || s.t_ns - me.t_last_ns > kHeldStepNs)
    return;
  const double dt = 1e-9 * static_cast<double>(s.t_ns - me.t_last_ns);
  const double w = me.value.norm();  // the rate over the step just ended
  auto add = [&](SensorId id) {
    HandEstimatorState::HeldGyro& h = s_.held[id];
    if (!h.active || h.stuck || s.t_ns - h.t_last_ns > kHeldStepNs) return;
    h.turned_against_rad += std::abs(w - h.value.norm()) * dt;
  };
  if (s.sensor == kHandSensor) {
    for (Finger f : kAllFingers) add(sensor_id(f, 0));
    return;
  }
  const Finger f = sensor_finger(s.sensor);
  const int k = sensor_segment_index(s.sensor);
  if (k > 0) add(sensor_id(f, k - 1));
  if (k < 2) add(sensor_id(f, k + 1));
}

bool HandEstimator::stuck_gyroscope_(const ImuSample& s) {
  // docs/estimator.md "Faults": a gyroscope whose three axes hold one value for at least
  // kHeldNs while the chip's accelerometer shows it turning otherwise (the direction of the
  // stretch's first reading near g, turned by the held rate, more than kTurnRad from a later
  // one). A chip at rest or turning steadily agrees with its held reading (noise-free
  // simulations hold readings) and is never flagged; a live chip's noise changes its reading at
  // every sample, so the bookkeeping is a comparison per sample.
  constexpr std::int64_t kHeldNs = 250'000'000;
  constexpr double kTurnRad = 30.0 * kRadPerDeg;
  HandEstimatorState::HeldGyro& h = s_.held[s.sensor];
  // (A gap ends a stretch: a reading that repeats across it is not held through it.)
  constexpr std::int64_t kHeldStepNs = 100'000'000;
  if (s.has_gyr && !(h.active && s.gyr_rad_s == h.value && s.t_ns - h.t_last_ns <= kHeldStepNs)) {
    if (h.stuck)
      fault_warn_("sensor " + sensor_name(s.sensor) + " gyroscope reads again at " +
                  std::to_string(s.t_ns) + " ns: used again");
    h = HandEstimatorState::HeldGyro{};
    h.active = true;
    h.value = s.gyr_rad_s;
    h.t_start_ns = s.t_ns;
  }
  if (s.has_gyr) h.t_last_ns = s.t_ns;
  HandEstimatorState::HeldAcc& a = s_.held_acc[s.sensor];
  if (s.has_gyr && !h.stuck && s.sensor != kHandSensor && h.turned_against_rad > kTurnRad &&
      s.t_ns - h.t_start_ns >= kHeldNs && a.active && a.t_start_ns <= h.t_start_ns + kHeldStepNs &&
      s.t_ns - a.t_last_ns <= kHeldStepNs) {
    // Frozen whole: the accelerometer has held as long (its readings are dropped too).
    h.stuck = true;
    a.stuck = true;
    fault_warn_("sensor " + sensor_name(s.sensor) + " gyroscope and accelerometer have held [" +
                std::to_string(h.value.x()) + ", " + std::to_string(h.value.y()) + ", " +
                std::to_string(h.value.z()) + "] rad/s and [" + std::to_string(a.value.x()) + ", " +
                std::to_string(a.value.y()) + ", " + std::to_string(a.value.z()) + "] m/s2 since " +
                std::to_string(h.t_start_ns) +
                " ns while the chips next to it (or the hand) turned by " +
                std::to_string(std::lround(h.turned_against_rad * kDegPerRad)) +
                " deg against it: a frozen chip; it counts as silent until it reads again");
  }
  if (s.has_acc && h.active && !h.stuck) {
    const double n = s.acc_m_s2.norm();
    if (n > 5.0 && n < 15.0) {
      const Vec3d a = s.acc_m_s2 / n;
      if (!h.have_a0) {
        h.have_a0 = true;
        h.a0 = a;
        h.t_a0_ns = s.t_ns;
      } else if (s.t_ns - h.t_start_ns >= kHeldNs) {
        const Vec3d turn = h.value * (1e-9 * static_cast<double>(s.t_ns - h.t_a0_ns));
        const double angle = turn.norm();
        const Vec3d pred =
            angle > 0.0
                ? Vec3d(Eigen::AngleAxisd(angle, turn / angle).toRotationMatrix().transpose() *
                        h.a0)
                : h.a0;
        const double off = std::acos(std::clamp(pred.dot(a), -1.0, 1.0));
        if (off > kTurnRad) {
          h.stuck = true;
          fault_warn_(
              "sensor " + sensor_name(s.sensor) + " gyroscope has held [" +
              std::to_string(h.value.x()) + ", " + std::to_string(h.value.y()) + ", " +
              std::to_string(h.value.z()) + "] rad/s since " + std::to_string(h.t_start_ns) +
              " ns while its accelerometer shows the chip "
              "turning otherwise (by " +
              std::to_string(std::lround(off * kDegPerRad)) + " deg at " + std::to_string(s.t_ns) +
              " ns): a stuck chip; its gyroscope counts as silent until it reads again");
        }
      }
    }
  }
  return h.stuck && s.has_gyr;
}

void HandEstimator::finish() {
  if (s_.have_time) process_instant_();
}

void HandEstimator::fault_warn_(const std::string& message) {
  // A recording full of gaps would print a line per gap: the first kMaxFaultWarnings are listed,
  // the rest only counted (the filters restart either way).
  constexpr std::uint32_t kMaxFaultWarnings = 20;
  ++s_.fault_warnings;
  if (s_.fault_warnings < kMaxFaultWarnings) {
    io::warn(message);
  } else if (s_.fault_warnings == kMaxFaultWarnings) {
    io::warn(message + " (further gaps and silences of this run are not listed)");
  }
}

void HandEstimator::check_silence_(std::int64_t t) {
  // A gap in the timestamps of all sensors (no instant at all for longer than the timeout).
  const bool gap = s_.have_instant && t - s_.t_prev_instant_ns > timeout_ns_;
  if (gap) {
    ++s_.gaps;
    fault_warn_("no samples from any sensor between " + std::to_string(s_.t_prev_instant_ns) +
                " ns and " + std::to_string(t) + " ns (a gap of " +
                seconds_text(t - s_.t_prev_instant_ns) + ", more than sensor_timeout_s = " +
                seconds_text(timeout_ns_) + "): the hand and finger filters restart after it");
  }
  s_.have_instant = true;
  s_.t_prev_instant_ns = t;
  // Sensors whose gyroscope silence (going on, or ending at this instant) exceeds the timeout.
  // (Only sensors of the model have pending samples.)
  std::uint32_t stale = 0;
  for (SensorId id = 0; id < kNumSensors; ++id) {
    const std::uint32_t bit = 1u << id;
    const bool here = s_.pending_has[id] && s_.pending[id].has_gyr;
    if ((s_.gyr_seen & bit) && t - s_.last_gyr_ns[id] > timeout_ns_) {
      stale |= bit;
      const bool hand = id == kHandSensor;
      if (!here && !(s_.silent & bit)) {
        s_.silent |= bit;
        fault_warn_(
            "sensor " + sensor_name(id) + " silent: no gyroscope sample since " +
            std::to_string(s_.last_gyr_ns[id]) + " ns (more than sensor_timeout_s = " +
            seconds_text(timeout_ns_) + " at " + std::to_string(t) + " ns); " +
            (hand ? std::string("the hand filter and every finger restart (no rows while "
                                "the hand IMU is silent)")
                  : std::string(finger_name(sensor_finger(id))) + " is invalid until it returns"));
      } else if (here && ((s_.silent & bit) || !gap)) {
        fault_warn_("sensor " + sensor_name(id) + " back at " + std::to_string(t) +
                    " ns after a silence of " + seconds_text(t - s_.last_gyr_ns[id]) + "; " +
                    (hand ? std::string("the hand filter and the fingers re-initialise")
                          : std::string(finger_name(sensor_finger(id))) + " re-initialises"));
      }
    }
    if (here) {
      s_.silent &= ~bit;
      s_.gyr_seen |= bit;
      s_.last_gyr_ns[id] = t;
    }
  }
  if (!stale) return;
  if ((stale & 1u) && hand_.initialised()) restart_hand_();
  for (int f = 0; f < kNumFingers; ++f)
    if ((stale & finger_mask_[f]) && fingers_[f] && fingers_[f]->initialised()) restart_finger_(f);
}

void HandEstimator::restart_finger_(int f) {
  FingerFilter& ff = *fingers_[f];
  const FingerFilterState& old = ff.state();
  auto& c = s_.finger_carry[f];
  c.pending = true;
  c.t_lost_ns = old.t_ns;
  c.bias_rad_s = old.bias_rad_s;
  c.P_bias = old.P.bottomRightCorner<3 * kFingerSensors, 3 * kFingerSensors>();
  FingerFilterState fresh;
  fresh.diagnostics = old.diagnostics;
  ff.set_state(fresh);
  ++s_.finger_restarts;
  s_.carry_pending = true;
}

void HandEstimator::restart_hand_() {
  const HandFilterState& old = hand_.state();
  auto& c = s_.hand_carry;
  c.pending = true;
  c.t_lost_ns = old.t_ns;
  c.bias_rad_s[0] = old.bias_rad_s;
  c.P_bias.topLeftCorner<3, 3>() = old.P.block<3, 3>(3, 3);
  c.p_G_m = old.p_G_m;
  HandFilterState fresh;
  fresh.diagnostics = old.diagnostics;
  hand_.set_state(fresh);
  ++s_.hand_restarts;
  s_.carry_pending = true;
}

void HandEstimator::apply_carry_() {
  bool still = false;
  for (int f = 0; f < kNumFingers; ++f) {
    auto& c = s_.finger_carry[f];
    if (!c.pending) continue;
    if (!fingers_[f]->initialised()) {
      still = true;
      continue;
    }
    c.pending = false;
    // The biases survive the silence; their variance grows by the random walk over it.
    FingerFilterState st = fingers_[f]->state();
    const double gap_s = static_cast<double>(st.t_ns - c.t_lost_ns) * 1e-9;
    const double rw = params_.finger.gyr_bias_rw_rad_s2_sqrt_hz;
    st.bias_rad_s = c.bias_rad_s;
    st.P.bottomLeftCorner<3 * kFingerSensors, 9>().setZero();
    st.P.topRightCorner<9, 3 * kFingerSensors>().setZero();
    st.P.bottomRightCorner<3 * kFingerSensors, 3 * kFingerSensors>() = c.P_bias;
    st.P.bottomRightCorner<3 * kFingerSensors, 3 * kFingerSensors>().diagonal().array() +=
        rw * rw * gap_s;
    fingers_[f]->set_state(st);
  }
  auto& c = s_.hand_carry;
  if (c.pending && hand_.initialised()) {
    c.pending = false;
    HandFilterState st = hand_.state();
    const double gap_s = static_cast<double>(st.t_ns - c.t_lost_ns) * 1e-9;
    const double rw = params_.hand.gyr_bias_rw_rad_s2_sqrt_hz;
    st.bias_rad_s = c.bias_rad_s[0];
    st.P.block<3, 3>(3, 0).setZero();
    st.P.block<3, 3>(0, 3).setZero();
    st.P.block<3, 3>(3, 6).setZero();
    st.P.block<3, 3>(6, 3).setZero();
    st.P.block<3, 3>(3, 3) = c.P_bias.topLeftCorner<3, 3>();
    st.P.block<3, 3>(3, 3).diagonal().array() += rw * rw * gap_s;
    st.p_G_m = c.p_G_m;
    hand_.set_state(st);
  }
  s_.carry_pending = still || c.pending;
}

void HandEstimator::process_instant_() {
  bool any = false;
  for (bool b : s_.pending_has) any |= b;
  if (!any) return;
  const std::int64_t t = s_.t_last_ns;
  check_silence_(t);

  // Sensor-to-segment: corrected readings in segment axes (hand: H axes).
  struct Conv {
    bool gyr = false, acc = false, mag = false, clipped = false;
    Vec3d w, f, m;
  };
  std::array<Conv, kNumSensors> c;
  // The hand IMU's corrected sample in its own axes, for the absolute hand filter.
  ImuSample hand_corrected;
  for (SensorId id = 0; id < kNumSensors; ++id) {
    if (!s_.pending_has[id]) continue;
    const ImuSample corrected = apply_intrinsics(s_.pending[id], intr_[id]);
    if (id == kHandSensor) hand_corrected = corrected;
    const Mat3d& R = R_seg_imu_[id];
    Conv& o = c[id];
    if (corrected.has_gyr) {
      o.gyr = true;
      // Clipping is judged on the raw reading: the range is the chip's.
      o.clipped = clip_threshold_rad_s_ > 0.0 &&
                  s_.pending[id].gyr_rad_s.cwiseAbs().maxCoeff() >= clip_threshold_rad_s_;
      o.w = R * corrected.gyr_rad_s;
    }
    if (corrected.has_acc) {
      o.acc = true;
      o.f = R * corrected.acc_m_s2;
    }
    if (corrected.has_mag) {
      o.mag = true;
      o.m = R * corrected.mag_ut;
    }
  }

  if (s_.pending_has[kHandSensor]) hand_.update(hand_corrected);

  for (Finger f : kAllFingers) {
    auto& ff = fingers_[static_cast<int>(f)];
    if (!ff) continue;
    FingerInput in;
    in.t_ns = t;
    bool present = false;
    for (int s = 0; s < kFingerSensors; ++s) {
      const SensorId id = s == 0 ? kHandSensor : sensor_id(f, s - 1);
      const Conv& o = c[id];
      present |= s_.pending_has[id];
      in.has_gyr[s] = o.gyr;
      in.has_acc[s] = o.acc;
      in.gyr_clipped[s] = o.clipped;
      if (o.gyr) in.gyr_rad_s[s] = o.w;
      if (o.acc) in.acc_m_s2[s] = o.f;
    }
    const SensorId tip = sensor_id(f, 2);
    in.has_mag_hand = c[kHandSensor].mag;
    in.has_mag_tip = c[tip].mag;
    if (in.has_mag_hand) in.mag_hand_ut = c[kHandSensor].m;
    if (in.has_mag_tip) in.mag_tip_ut = c[tip].m;
    in.hand_at_rest = hand_.initialised() && hand_.diagnostics().at_rest;
    in.hand_mag_disturbed = hand_.initialised() && hand_.diagnostics().magnetic_disturbance;
    if (present) ff->step(in);
    if (present) unpaired_check_(static_cast<int>(f), t);
  }

  if (s_.carry_pending) apply_carry_();
  const bool hand_gyr = s_.pending_has[kHandSensor] && s_.pending[kHandSensor].has_gyr;
  s_.pending_has.fill(false);
  if (hand_gyr) emit_(t);
}

void HandEstimator::emit_(std::int64_t t_ns) {
  if (s_.ready_count == s_.ready.size()) {
    // Grow the ring (only when the caller does not pop; never in steady state).
    std::vector<HandEstimate> bigger(s_.ready.size() * 2);
    for (std::size_t i = 0; i < s_.ready_count; ++i)
      bigger[i] = s_.ready[(s_.ready_head + i) % s_.ready.size()];
    s_.ready = std::move(bigger);
    s_.ready_head = 0;
  }
  HandEstimate& e = s_.ready[(s_.ready_head + s_.ready_count) % s_.ready.size()];
  ++s_.ready_count;
  e = HandEstimate{};
  e.t_ns = t_ns;
  e.hand_valid = hand_.initialised();
  if (e.hand_valid) {
    e.q_G_H = canonical(Quatd(hand_.q_G_imu() * q_H_imu_hand_.conjugate()).normalized());
    e.position_valid = hand_.position_valid();
    e.p_G_m = hand_.p_G_m();
    e.hand_mag_rejected = hand_.diagnostics().magnetic_disturbance;
    e.hand_at_rest = hand_.diagnostics().at_rest;
  }
  for (Finger f : kAllFingers) {
    const auto& ff = fingers_[static_cast<int>(f)];
    if (!ff) continue;
    FingerEstimate& fe = e.fingers[static_cast<int>(f)];
    const auto& d = ff->diagnostics();
    fe.acc_accepted = d.acc_accepted_step;
    fe.acc_rejected = d.acc_rejected_step;
    fe.mag_used = d.mag_used_step;
    fe.mag_rejected = d.mag_rejected_step;
    fe.gyr_clipped = d.clipped_step;
    fe.valid = ff->initialised();
    if (!fe.valid) {
      s_.off_model[static_cast<int>(f)].active = false;
      continue;
    }
    const auto& q = ff->q_parent_child();
    const FingerPose<double> pose = forward_kinematics(model_.finger(f), q);
    for (int k = 0; k < 3; ++k) {
      fe.q_H_seg[k] = canonical(pose.q_H_seg[k]);
      const CardanZXY<double> a = joint_angles(ff->geometry().q_neutral[k], q[k]);
      fe.angles_deg[k] = Vec3d(a.flex, a.abd, a.pro) * kDegPerRad;
    }
    fe.tip_mm = pose.tip_mm();
    off_model_check_(static_cast<int>(f), fe.angles_deg, t_ns);
  }
}

void HandEstimator::misfit_check_(int f, double mean_sq_deg2, std::int64_t t) {
  // docs/estimator.md "Faults": over blocks of kBlockNs of the finger's valid rows, the RMS of
  // the angles the joint model holds near 0 (interphalangeal abduction and pronation, MCP
  // pronation). On every simulated protocol it is at most 4.4 deg per 10 s block (truth.yaml or
  // a fitted model as the model); the index and middle medial sensors swapped gave 12.4 and
  // 12.6 deg (15 deg joint RMS off, no other sign). Above kMisfitDeg: said once per finger.
  constexpr std::int64_t kBlockNs = 10'000'000'000;
  constexpr double kMisfitDeg = 8.0;
  auto& o = s_.off_model[f];
  if (o.misfit_warned) return;
  if (o.rows == 0) o.block_start_ns = t;
  o.sum_sq_deg2 += mean_sq_deg2;
  ++o.rows;
  if (t - o.block_start_ns < kBlockNs) return;
  const double rms = std::sqrt(o.sum_sq_deg2 / static_cast<double>(o.rows));
  o.sum_sq_deg2 = 0.0;
  o.rows = 0;
  if (rms <= kMisfitDeg) return;
  o.misfit_warned = true;
  char rms_text[32];
  std::snprintf(rms_text, sizeof rms_text, "%.1f", rms);
  io::warn("finger " + std::string(finger_name(static_cast<Finger>(f))) +
           ": the angles the joint model holds near 0 (interphalangeal abduction and pronation, "
           "MCP pronation) read " +
           rms_text + " deg RMS over the " + seconds_text(t - o.block_start_ns) + " up to " +
           std::to_string(t) +
           " ns, where a glove and model that fit read below about 5 deg: expected its sensors "
           "on the segments the model names (swapped sensors?) and this subject's model; said "
           "once for this finger");
}

void HandEstimator::off_model_check_(int f, const std::array<Vec3d, 3>& angles_deg,
                                     std::int64_t t) {
  // docs/estimator.md "Faults": the constraints hold these angles near 0 (within about 12 deg
  // on every simulated protocol, coupled pronation included); a filter that reads one beyond
  // kOffModelDeg for kOffModelNs has left the model and does not come back by itself soon (a
  // finger 4x its gyroscope's rate for 3 s: 40-86 deg joint RMS for the next 10 s, valid on
  // every row). It restarts, from the accelerometers at the next complete instant.
  constexpr double kOffModelDeg = 35.0;
  constexpr std::int64_t kOffModelNs = 1'000'000'000;
  const bool thumb = static_cast<Finger>(f) == Finger::kThumb;
  double worst = 0.0, sum_sq = 0.0;
  int worst_joint = 0, n = 0;
  for (int k = thumb ? 1 : 0; k < 3; ++k) {
    const bool ip = k == 2 || (k == 1 && !thumb);
    const double a = std::max(ip ? std::abs(angles_deg[k][1]) : 0.0, std::abs(angles_deg[k][2]));
    if (a > worst) worst = a, worst_joint = k;
    sum_sq +=
        angles_deg[k][2] * angles_deg[k][2] + (ip ? angles_deg[k][1] * angles_deg[k][1] : 0.0);
    n += ip ? 2 : 1;
  }
  auto& o = s_.off_model[f];
  misfit_check_(f, sum_sq / n, t);
  if (worst <= kOffModelDeg) {
    o.active = false;
    return;
  }
  if (!o.active) {
    o.active = true;
    o.since_ns = t;
  }
  if (t - o.since_ns < kOffModelNs) return;
  o.active = false;
  fault_warn_(
      "finger " + std::string(finger_name(static_cast<Finger>(f))) + ": joint " +
      joint_name(static_cast<Finger>(f), worst_joint) + " has read more than " +
      std::to_string(std::lround(kOffModelDeg)) + " deg of " +
      (worst_joint == 0 || (thumb && worst_joint == 1) ? "pronation" : "abduction or pronation") +
      " (" + std::to_string(std::lround(worst)) + " deg at " + std::to_string(t) + " ns) for " +
      seconds_text(kOffModelNs) +
      ", which the joint model allows only near 0: the filter has diverged (a sensor "
      "fault, or a hand model that does not fit this glove); the finger restarts, its gyroscope "
      "biases from the model's");
  restart_finger_(f);
  s_.finger_carry[f].pending = false;  // the biases may be what went wrong: the model's
  ++s_.off_model_restarts;
}

bool HandEstimator::pop(HandEstimate* out) {
  if (s_.ready_count == 0) return false;
  *out = s_.ready[s_.ready_head];
  s_.ready_head = (s_.ready_head + 1) % s_.ready.size();
  --s_.ready_count;
  return true;
}

void HandEstimator::values(const HandEstimate& e, double* out) const {
  double* o = out;
  if (e.hand_valid) {
    *o++ = e.q_G_H.w(), *o++ = e.q_G_H.x(), *o++ = e.q_G_H.y(), *o++ = e.q_G_H.z();
  } else {
    for (int i = 0; i < 4; ++i) *o++ = kNaN;
  }
  for (int i = 0; i < 3; ++i) *o++ = e.hand_valid && e.position_valid ? e.p_G_m[i] : kNaN;
  for (Finger f : kAllFingers) {
    if (!model_.has_finger(f)) continue;
    const FingerEstimate& fe = e.fingers[static_cast<int>(f)];
    const bool v = fe.valid;
    for (int i = 0; i < 3; ++i) *o++ = v ? fe.tip_mm[i] : kNaN;
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) *o++ = v ? fe.angles_deg[k][i] : kNaN;
    for (int k = 0; k < 3; ++k) {
      const Quatd& q = fe.q_H_seg[k];
      *o++ = v ? q.w() : kNaN, *o++ = v ? q.x() : kNaN, *o++ = v ? q.y() : kNaN,
      *o++ = v ? q.z() : kNaN;
    }
  }
  *o++ = e.hand_valid ? 1.0 : 0.0;
  *o++ = e.hand_valid ? (e.hand_mag_rejected ? 1.0 : 0.0) : kNaN;
  *o++ = e.hand_valid ? (e.hand_at_rest ? 1.0 : 0.0) : kNaN;
  for (Finger f : kAllFingers) {
    if (!model_.has_finger(f)) continue;
    const FingerEstimate& fe = e.fingers[static_cast<int>(f)];
    *o++ = fe.valid ? 1.0 : 0.0;
    *o++ = fe.valid ? fe.acc_accepted : kNaN;
    *o++ = fe.valid ? fe.acc_rejected : kNaN;
    *o++ = fe.valid && fe.mag_used ? (fe.mag_rejected ? 1.0 : 0.0) : kNaN;
    *o++ = fe.gyr_clipped ? 1.0 : 0.0;
  }
}

HandEstimatorState HandEstimator::state() const {
  HandEstimatorState st = s_;
  for (int i = 0; i < kNumFingers; ++i)
    if (fingers_[i]) st.fingers[i] = fingers_[i]->state();
  st.hand = hand_.state();
  return st;
}

void HandEstimator::set_state(const HandEstimatorState& st) {
  for (int i = 0; i < kNumFingers; ++i) {
    if (fingers_[i].has_value() != st.fingers[i].has_value())
      throw std::invalid_argument("HandEstimator::set_state: the state is of another hand model");
    if (fingers_[i]) fingers_[i]->set_state(*st.fingers[i]);
  }
  hand_.set_state(st.hand);
  s_ = st;
  if (s_.ready.empty()) s_.ready.resize(8);
}

}  // namespace handkin
