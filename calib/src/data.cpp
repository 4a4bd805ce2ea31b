#include "handkin/calib/data.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <sstream>

#include "handkin/io/errors.h"

namespace handkin::calib {
namespace {

/// Linear interpolation of a channel at time t; false outside its span.
bool interpolate(const RawChannel& ch, double t, std::size_t& cursor, Vec3d& out) {
  const auto& ts = ch.t_s;
  if (ts.empty() || t < ts.front() - 1e-9 || t > ts.back() + 1e-9) return false;
  if (cursor >= ts.size()) cursor = 0;
  while (cursor + 1 < ts.size() && ts[cursor + 1] < t) ++cursor;
  while (cursor > 0 && ts[cursor] > t) --cursor;
  if (cursor + 1 >= ts.size()) {
    out = ch.v.back();
    return true;
  }
  const double t0 = ts[cursor], t1 = ts[cursor + 1];
  const double w = t1 > t0 ? std::clamp((t - t0) / (t1 - t0), 0.0, 1.0) : 0.0;
  out = (1.0 - w) * ch.v[cursor] + w * ch.v[cursor + 1];
  return true;
}

/// Angular acceleration from the gyroscope: at each sample the derivative at that sample of the
/// cubic fitted by least squares to the samples within `half_window` of it on either side, on
/// the channel's own instants (a cubic Savitzky-Golay derivative that follows the timestamps).
/// Near a channel's ends the window is cut to the samples there are. Where it holds fewer than
/// 5 samples (half_window 1, or a channel that short) it is the least-squares slope; half_window
/// 1 is the central difference. Across a gap in the samples the window spans the gap, as the
/// central difference did. On a uniform grid the half-window 4 filter is (86, −142, −193, −126,
/// 0, 126, 193, 142, −86) / (1188 dt): its white noise is 0.34 σ / dt against the central
/// difference's 0.71 σ / dt, and it is exact for cubics.
RawChannel derivative(const RawChannel& ch, int half_window) {
  RawChannel d;
  d.t_s = ch.t_s;
  d.v.resize(ch.v.size(), Vec3d::Zero());
  const std::size_t n = ch.v.size();
  const std::size_t h = static_cast<std::size_t>(std::max(1, half_window));
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= h ? i - h : 0;
    const std::size_t b = std::min(n - 1, i + h);
    if (b <= a) continue;
    // Times relative to sample i, scaled by the window's span so that the normal equations are
    // well conditioned.
    const double span = std::max(ch.t_s[b] - ch.t_s[i], ch.t_s[i] - ch.t_s[a]);
    if (!(span > 0.0)) continue;
    if (b - a + 1 >= 5) {
      Eigen::Matrix4d AtA = Eigen::Matrix4d::Zero();
      Eigen::Matrix<double, 4, 3> AtY = Eigen::Matrix<double, 4, 3>::Zero();
      for (std::size_t k = a; k <= b; ++k) {
        const double u = (ch.t_s[k] - ch.t_s[i]) / span;
        const Eigen::Vector4d row(1.0, u, u * u, u * u * u);
        AtA += row * row.transpose();
        AtY += row * ch.v[k].transpose();
      }
      const Eigen::LDLT<Eigen::Matrix4d> ldlt(AtA);
      if (ldlt.info() == Eigen::Success) {
        const Eigen::Matrix<double, 4, 3> X = ldlt.solve(AtY);
        const Vec3d slope = X.row(1).transpose() / span;
        if (slope.allFinite()) {
          d.v[i] = slope;
          continue;
        }
      }
    }
    double t_mean = 0.0;
    Vec3d v_mean = Vec3d::Zero();
    for (std::size_t k = a; k <= b; ++k) {
      t_mean += ch.t_s[k];
      v_mean += ch.v[k];
    }
    const double m = static_cast<double>(b - a + 1);
    t_mean /= m;
    v_mean /= m;
    double s_tt = 0.0;
    Vec3d s_tv = Vec3d::Zero();
    for (std::size_t k = a; k <= b; ++k) {
      const double dt = ch.t_s[k] - t_mean;
      s_tt += dt * dt;
      s_tv += dt * (ch.v[k] - v_mean);
    }
    if (s_tt > 0.0) d.v[i] = s_tv / s_tt;
  }
  return d;
}

double median_step(const std::vector<double>& t) {
  if (t.size() < 2) return 0.0;
  std::vector<double> d;
  d.reserve(t.size() - 1);
  for (std::size_t i = 1; i < t.size(); ++i)
    if (t[i] > t[i - 1]) d.push_back(t[i] - t[i - 1]);
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

/// The grid, the phases and the rest-phase gyroscope bias from rec.raw (rec.name and rec.meta
/// set; rec.sensors, phases and gyr_bias_rad_s empty).
void build_grid(CalibRecording& rec, const DataOptions& options);

double median_norm(const RawChannel& ch) {
  std::vector<double> n;
  n.reserve(ch.v.size());
  for (const Vec3d& v : ch.v) n.push_back(v.norm());
  if (n.empty()) return 0.0;
  std::nth_element(n.begin(), n.begin() + n.size() / 2, n.end());
  return n[n.size() / 2];
}

/// The time both of a sensor's gyroscope and accelerometer cover, [begin, end] s (empty when a
/// channel has fewer than two samples).
std::optional<std::pair<double, double>> sensor_span(const RawSensor& r) {
  if (r.gyr.t_s.size() < 2 || r.acc.t_s.size() < 2) return std::nullopt;
  return std::make_pair(std::max(r.gyr.t_s.front(), r.acc.t_s.front()),
                        std::min(r.gyr.t_s.back(), r.acc.t_s.back()));
}

std::string seconds(double t) {
  std::ostringstream os;
  os << std::lround(10 * t) / 10.0;
  return os.str();
}

/// Gaps in the samples: the grid interpolates across them, so a gap in a calibration recording
/// fabricates motion. The largest gap of any sensor's gyroscope or accelerometer over kMaxGapS is
/// an input error (the recording is two recordings; and a gap of days would have the grid fill
/// the memory); one over kWarnGapS is named in a warning.
void check_gaps(const CalibRecording& rec) {
  constexpr double kWarnGapS = 0.5, kMaxGapS = 60.0;
  double worst = 0.0, at = 0.0;
  SensorId who = kHandSensor;
  int with_gaps = 0;
  for (SensorId s = 0; s < kNumSensors; ++s) {
    bool gapped = false;
    for (const RawChannel* ch : {&rec.raw[s].gyr, &rec.raw[s].acc})
      for (std::size_t i = 1; i < ch->t_s.size(); ++i) {
        const double g = ch->t_s[i] - ch->t_s[i - 1];
        if (g > kWarnGapS) gapped = true;
        if (g > worst) worst = g, at = ch->t_s[i - 1], who = s;
      }
    with_gaps += gapped ? 1 : 0;
  }
  if (worst <= kWarnGapS) return;
  const std::string what = "a gap of " + seconds(worst) + " s in the samples of sensor '" +
                           sensor_name(who) + "' after " + seconds(at) + " s into the recording (" +
                           std::to_string(with_gaps) + " sensor(s) with gaps over " +
                           seconds(kWarnGapS) + " s)";
  if (worst > kMaxGapS)
    io::throw_input_error(rec.name, 0,
                          what +
                              ": expected one continuous calibration recording, with no gap "
                              "over " +
                              seconds(kMaxGapS) + " s (split it into two recordings)");
  io::warn(rec.name + ": " + what +
           ": the fit interpolates across it; phases labelled in recording.yaml must still match "
           "the samples' times");
}

/// The grid spans the time every sensor covers (build_grid). A finger sensor that covers less
/// than half of the hand IMU's time (it stopped early, or started late) is left out, with a
/// warning, so that the others keep their data; one that covers more but not all of it shortens
/// the grid, and a warning says which sensor and how much of the recording goes unused.
void drop_or_warn_short_sensors(CalibRecording& rec) {
  const auto hand = sensor_span(rec.raw[kHandSensor]);
  if (!hand || hand->second - hand->first <= 0.0) return;  // build_grid says what is wrong
  const double hand_s = hand->second - hand->first;
  double begin = hand->first, end = hand->second;
  std::string limits;
  for (SensorId s = 1; s < kNumSensors; ++s) {
    RawSensor& r = rec.raw[s];
    const auto span = sensor_span(r);
    if (!span) continue;  // absent, or build_grid says what is missing
    const double covered =
        std::min(span->second, hand->second) - std::max(span->first, hand->first);
    if (covered < 0.5 * hand_s) {
      io::warn(rec.name + ": sensor '" + sensor_name(s) + "' has data only from " +
               seconds(span->first) + " s to " + seconds(span->second) + " s of the hand IMU's " +
               seconds(hand->first) + "-" + seconds(hand->second) +
               " s: left out of the fit, so that the other sensors keep their whole recording");
      r = RawSensor{};
      continue;
    }
    if (span->first > begin + 1e-9 || span->second < end - 1e-9) {
      begin = std::max(begin, span->first);
      end = std::min(end, span->second);
      limits += (limits.empty() ? "" : ", ") + sensor_name(s) + " (" + seconds(span->first) + "-" +
                seconds(span->second) + " s)";
    }
  }
  const double unused = hand_s - (end - begin);
  if (unused > 1.0)
    io::warn(rec.name + ": the fit uses " + seconds(begin) + "-" + seconds(end) +
             " s, where every sensor has data; " + seconds(unused) + " s of the hand IMU's " +
             seconds(hand->first) + "-" + seconds(hand->second) + " s go unused, limited by " +
             limits);
}

/// The longest step between two samples of a held stretch, s (a longer one is a gap).
constexpr double kHeldStepS = 0.1;

/// A stretch of a channel whose three axes hold one value (samples [begin, end)) while the
/// chip's accelerometer contradicts it.
struct HeldRun {
  std::size_t begin = 0, end = 0;
  double disagreement_rad = 0.0;  ///< largest angle between the accelerometer and the prediction
};

/// The stretches of `ch` whose three axes hold one value for at least `min_s` (a step over
/// kHeldStepS ends a stretch: a reading that repeats across a gap is not held through it), each
/// scored by `score(t0, t1, begin)`: the one of the largest score above `max_rad`, if any.
template <class Score>
std::optional<HeldRun> worst_held_run(const RawChannel& ch, double min_s, double max_rad,
                                      Score score) {
  std::optional<HeldRun> worst;
  for (std::size_t i = 0; i < ch.v.size();) {
    std::size_t j = i + 1;
    while (j < ch.v.size() && ch.v[j] == ch.v[i] && ch.t_s[j] - ch.t_s[j - 1] <= kHeldStepS) ++j;
    const double t0 = ch.t_s[i], t1 = ch.t_s[j - 1];
    if (t1 - t0 >= min_s) {
      const double d = score(t0, t1, i);
      if (d > max_rad && (!worst || d > worst->disagreement_rad)) worst = HeldRun{i, j, d};
    }
    i = j;
  }
  return worst;
}

/// The first sample of `ch` at or after t.
std::size_t first_at(const RawChannel& ch, double t) {
  return static_cast<std::size_t>(std::lower_bound(ch.t_s.begin(), ch.t_s.end(), t) -
                                  ch.t_s.begin());
}

/// The held stretches of `ch` of at least `min_s` during which the accelerometer's direction
/// departs from what the stretch predicts by more than `max_rad`: for a gyroscope, the
/// direction at the stretch's first usable reading turned by the held rate (a(t) = R(t)ᵀ a(t0),
/// R = exp(ω (t − t0))); for a magnetometer (`rate` false), that direction unchanged (a chip
/// whose field holds still does not turn). Accelerometer readings count near g only (5-15
/// m/s²: the chip at rest or moving slowly). Returns the worst such stretch, if any.
std::optional<HeldRun> contradicted_run(const RawChannel& ch, const RawChannel& acc, bool rate,
                                        double min_s, double max_rad) {
  return worst_held_run(ch, min_s, max_rad, [&](double t0, double t1, std::size_t i) {
    const Vec3d w = rate ? ch.v[i] : Vec3d::Zero();
    std::optional<Vec3d> a0;
    double ta0 = 0.0, dis = 0.0;
    for (std::size_t k = first_at(acc, t0); k < acc.v.size() && acc.t_s[k] <= t1; ++k) {
      const double n = acc.v[k].norm();
      if (n < 5.0 || n > 15.0) continue;
      if (!a0) {
        a0 = acc.v[k] / n;
        ta0 = acc.t_s[k];
        continue;
      }
      const Vec3d turn = w * (acc.t_s[k] - ta0);
      const Mat3d R = turn.norm() > 0.0 ? Mat3d(Eigen::AngleAxisd(turn.norm(), turn.normalized()))
                                        : Mat3d::Identity();
      const Vec3d pred = R.transpose() * *a0;
      dis = std::max(dis, std::acos(std::clamp(pred.dot(acc.v[k] / n), -1.0, 1.0)));
    }
    return dis;
  });
}

/// The scale/misalignment matrices of two chip calibrations are the same, sensor by sensor (the
/// biases and noise figures a calibration may carry do not touch the samples).
bool same_chip_matrices(const std::map<SensorId, ImuIntrinsics>& a,
                        const std::map<SensorId, ImuIntrinsics>& b) {
  if (a.size() != b.size()) return false;
  for (const auto& [s, x] : a) {
    const auto it = b.find(s);
    if (it == b.end()) return false;
    const ImuIntrinsics& y = it->second;
    if (x.gyr_scale_misalignment.has_value() != y.gyr_scale_misalignment.has_value() ||
        x.acc_scale_misalignment.has_value() != y.acc_scale_misalignment.has_value())
      return false;
    if (x.gyr_scale_misalignment && *x.gyr_scale_misalignment != *y.gyr_scale_misalignment)
      return false;
    if (x.acc_scale_misalignment && *x.acc_scale_misalignment != *y.acc_scale_misalignment)
      return false;
  }
  return true;
}

/// The held stretches of the accelerometer `acc` of at least `min_s` during which the chip's
/// gyroscope turns it by more than `max_rad` about axes that would move gravity's direction (the
/// rate's part perpendicular to the held reading, integrated over the stretch). Returns the worst.
std::optional<HeldRun> turned_while_acc_held(const RawChannel& acc, const RawChannel& gyr,
                                             double min_s, double max_rad) {
  return worst_held_run(acc, min_s, max_rad, [&](double t0, double t1, std::size_t i) {
    const double n = acc.v[i].norm();
    if (!(n > 0.0)) return 0.0;
    const Vec3d u = acc.v[i] / n;
    double turned = 0.0;
    for (std::size_t k = first_at(gyr, t0); k + 1 < gyr.v.size() && gyr.t_s[k + 1] <= t1; ++k)
      turned += gyr.v[k].cross(u).norm() * (gyr.t_s[k + 1] - gyr.t_s[k]);
    return turned;
  });
}

/// The held stretches of a finger chip's gyroscope `gyr` of at least `min_s` over which its
/// accelerometer `acc` holds one value too (a chip frozen whole, which contradicts nothing on
/// itself) while the chips next to it in the chain (`next`: the hand or the previous segment,
/// and the next segment) turn against it by more than `max_rad` in all: the joint between two
/// chips turns at least at | |w_a| - |w_b| |, integrated over the neighbour's gyroscope steps.
/// Returns the worst.
std::optional<HeldRun> frozen_while_next_turn(const RawChannel& gyr, const RawChannel& acc,
                                              const std::vector<const RawChannel*>& next,
                                              double min_s, double max_rad) {
  return worst_held_run(gyr, min_s, max_rad, [&](double t0, double t1, std::size_t i) {
    const std::size_t a0 = first_at(acc, t0);
    if (a0 >= acc.v.size() || acc.t_s[a0] > t1) return 0.0;
    for (std::size_t a = a0 + 1; a < acc.v.size() && acc.t_s[a] <= t1; ++a)
      if (acc.v[a] != acc.v[a0] || acc.t_s[a] - acc.t_s[a - 1] > kHeldStepS) return 0.0;
    double turned = 0.0;
    const double w = gyr.v[i].norm();
    for (const RawChannel* n : next)
      for (std::size_t k = first_at(*n, t0); k + 1 < n->v.size() && n->t_s[k + 1] <= t1; ++k) {
        const double dt = n->t_s[k + 1] - n->t_s[k];
        if (dt <= kHeldStepS) turned += std::abs(n->v[k].norm() - w) * dt;
      }
    return turned;
  });
}

/// Sensors that cannot be live (docs/calibration.md, "Faulty sensors"): a gyroscope whose three
/// axes hold one value for at least kHeldS while the chip's own accelerometer shows it turning
/// otherwise, by more than kTurnRad (contradicted_run); a magnetometer that holds one value while
/// the chip turns so; an accelerometer whose median reading is below kDeadAccM_s2 (no gravity:
/// the chip is off or disconnected). A chip at rest, or one turning at a constant rate, agrees
/// with its held readings (a noise-free simulation holds them) and flags nothing; a finger chip
/// frozen whole (gyroscope and accelerometer held together, at readings of rest) is told by the
/// chips next to it turning against it (frozen_while_next_turn). A faulty gyroscope or
/// accelerometer leaves the sensor out of the recording, with a warning that names it (its finger
/// is then one IMU short and not fitted); a stuck magnetometer loses only the magnetometer. The
/// hand IMU is needed by every finger: a faulty one is an input error.
void drop_faulty_sensors(CalibRecording& rec) {
  constexpr double kHeldS = 0.25, kDeadAccM_s2 = 2.0, kTurnRad = 30.0 * kRadPerDeg;
  constexpr std::size_t kMinSamples = 100;
  auto describe = [](const char* what, const RawChannel& ch, const HeldRun& run) {
    std::ostringstream os;
    const Vec3d& v = ch.v[run.begin];
    os << what << " holds one value [" << v.x() << ", " << v.y() << ", " << v.z() << "] for "
       << std::lround(10 * (ch.t_s[run.end - 1] - ch.t_s[run.begin])) / 10.0 << " s from "
       << std::lround(10 * ch.t_s[run.begin]) / 10.0
       << " s into the recording while its accelerometer shows the chip turning otherwise (by "
       << std::lround(run.disagreement_rad * kDegPerRad) << " deg)";
    return os.str();
  };
  // The gyroscopes of the chips next to finger sensor s in its chain (as they are now: a faulty
  // one before s is left out already).
  auto next_gyroscopes = [&rec](SensorId s) {
    const int k = sensor_segment_index(s);
    const Finger f = sensor_finger(s);
    std::vector<const RawChannel*> out{&rec.raw[k == 0 ? kHandSensor : sensor_id(f, k - 1)].gyr};
    if (k < 2) out.push_back(&rec.raw[sensor_id(f, k + 1)].gyr);
    return out;
  };
  for (SensorId s = 0; s < kNumSensors; ++s) {
    RawSensor& r = rec.raw[s];
    std::string fault;
    if (const auto run = contradicted_run(r.gyr, r.acc, true, kHeldS, kTurnRad)) {
      fault = describe("gyroscope", r.gyr, *run);
    } else if (const auto arun = turned_while_acc_held(r.acc, r.gyr, kHeldS, kTurnRad)) {
      std::ostringstream os;
      const Vec3d& v = r.acc.v[arun->begin];
      os << "accelerometer holds one value [" << v.x() << ", " << v.y() << ", " << v.z() << "] for "
         << seconds(r.acc.t_s[arun->end - 1] - r.acc.t_s[arun->begin]) << " s from "
         << seconds(r.acc.t_s[arun->begin])
         << " s into the recording while its gyroscope turns the chip by "
         << std::lround(arun->disagreement_rad * kDegPerRad) << " deg";
      fault = os.str();
    } else if (const auto frun = s == kHandSensor
                                     ? std::nullopt
                                     : frozen_while_next_turn(r.gyr, r.acc, next_gyroscopes(s),
                                                              kHeldS, kTurnRad)) {
      std::ostringstream os;
      os << "gyroscope and accelerometer hold one value each for "
         << seconds(r.gyr.t_s[frun->end - 1] - r.gyr.t_s[frun->begin]) << " s from "
         << seconds(r.gyr.t_s[frun->begin])
         << " s into the recording while the chips next to it (or the hand) turn against it by "
         << std::lround(frun->disagreement_rad * kDegPerRad) << " deg";
      fault = os.str();
    } else if (r.acc.v.size() >= kMinSamples && median_norm(r.acc) < kDeadAccM_s2) {
      std::ostringstream os;
      os << "accelerometer reads no gravity (median |a| " << median_norm(r.acc) << " m/s2)";
      fault = os.str();
    }
    if (!fault.empty()) {
      const std::string what =
          "sensor '" + sensor_name(s) + "': " + fault + " (a stuck, dead or disconnected chip)";
      if (s == kHandSensor)
        io::throw_input_error(rec.name, 0,
                              what + ": expected a live hand IMU, which every finger needs");
      io::warn(rec.name + ": " + what + ": left out of the fit");
      r = RawSensor{};
    } else if (const auto mrun = contradicted_run(r.mag, r.acc, false, kHeldS, kTurnRad)) {
      io::warn(rec.name + ": sensor '" + sensor_name(s) +
               "': " + describe("magnetometer", r.mag, *mrun) +
               " (a stuck chip): its magnetometer is left out of the fit");
      r.mag = RawChannel{};
    }
  }
}

}  // namespace

std::vector<PhaseSpan> CalibRecording::spans(const std::string& label) const {
  std::vector<PhaseSpan> out;
  for (const PhaseSpan& p : phases)
    if (p.label == label) out.push_back(p);
  return out;
}

void close_gaps(std::vector<char>& mask, std::size_t max_gap) {
  for (std::size_t n = 0; n < mask.size();) {
    if (mask[n]) {
      ++n;
      continue;
    }
    std::size_t e = n;
    while (e < mask.size() && !mask[e]) ++e;
    if (n > 0 && e < mask.size() && e - n <= max_gap)
      std::fill(mask.begin() + static_cast<std::ptrdiff_t>(n),
                mask.begin() + static_cast<std::ptrdiff_t>(e), 1);
    n = e;
  }
}

std::vector<std::pair<std::size_t, std::size_t>> mask_runs(const std::vector<char>& mask,
                                                           std::size_t min_len) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t n = 0; n < mask.size();) {
    if (!mask[n]) {
      ++n;
      continue;
    }
    std::size_t e = n;
    while (e < mask.size() && mask[e]) ++e;
    if (e - n >= min_len) out.emplace_back(n, e);
    n = e;
  }
  return out;
}

std::vector<PhaseSpan> detect_rest(const CalibRecording& rec, const DataOptions& options) {
  std::vector<char> quiet(rec.size, 1);
  const std::size_t half = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(0.5 * options.rest_window_s / rec.dt_s)));
  std::vector<Vec3d> cum(rec.size + 1);
  for (SensorId s = 0; s < kNumSensors; ++s) {
    if (!rec.has_sensor(s)) continue;
    const SensorSeries& ser = rec.sensors[s];
    cum[0].setZero();
    for (std::size_t n = 0; n < rec.size; ++n) cum[n + 1] = cum[n] + ser.acc_m_s2[n];
    for (std::size_t n = 0; n < rec.size; ++n) {
      const std::size_t lo = n > half ? n - half : 0, hi = std::min(rec.size, n + half + 1);
      const Vec3d mean = (cum[hi] - cum[lo]) / static_cast<double>(hi - lo);
      if (ser.gyr_rad_s[n].norm() > options.rest_gyr_rad_s ||
          (ser.acc_m_s2[n] - mean).norm() > options.rest_acc_dev_m_s2 ||
          std::abs(mean.norm() - options.gravity_m_s2) > options.rest_acc_norm_m_s2)
        quiet[n] = 0;
    }
  }
  // A short spike must not split a rest: lapses of at most max_rest_gap_s between quiet samples
  // are closed.
  close_gaps(quiet, static_cast<std::size_t>(std::lround(options.max_rest_gap_s / rec.dt_s)));
  std::vector<PhaseSpan> out;
  // Trim 0.2 s at both ends: the transition in and out of the rest.
  const std::size_t trim = static_cast<std::size_t>(0.2 / rec.dt_s);
  for (auto [b, e] : mask_runs(quiet, static_cast<std::size_t>(options.min_rest_s / rec.dt_s))) {
    PhaseSpan sp{"rest", b + (b > 0 ? trim : 0), e - (e < rec.size ? trim : 0)};
    if (sp.end > sp.begin) out.push_back(sp);
  }
  return out;
}

std::vector<PhaseSpan> detect_flexion(const CalibRecording& rec, const DataOptions& options) {
  std::vector<PhaseSpan> out;
  if (!rec.has_sensor(kHandSensor)) return out;
  // The outermost IMU of every long finger the glove carries.
  std::vector<SensorId> tips;
  for (Finger f : kAllFingers) {
    if (f == Finger::kThumb) continue;
    for (int k = kSegmentsPerFinger - 1; k >= 0; --k) {
      if (rec.has_sensor(sensor_id(f, k))) {
        tips.push_back(sensor_id(f, k));
        break;
      }
    }
  }
  if (tips.size() < 2) return out;
  // All of them, or all but one where there are three or more: a finger that does not flex (a
  // stiff joint, a splint) leaves the others' flexion a flexion phase.
  const std::size_t needed = std::max<std::size_t>(2, tips.size() - 1);
  std::vector<char> motion(rec.size, 0);
  for (const PhaseSpan& p : rec.phases)
    if (p.label != "flat" && p.label != "rest")
      std::fill(motion.begin() + static_cast<std::ptrdiff_t>(std::min(p.begin, rec.size)),
                motion.begin() + static_cast<std::ptrdiff_t>(std::min(p.end, rec.size)), 1);
  const std::vector<Vec3d>& hand = rec.sensors[kHandSensor].gyr_rad_s;
  std::vector<char> flexing(rec.size, 0);
  for (std::size_t n = 0; n < rec.size; ++n) {
    if (!motion[n]) continue;
    std::size_t fast = 0;
    for (SensorId s : tips)
      if (rec.sensors[s].gyr_rad_s[n].norm() - hand[n].norm() > options.flex_rate_rad_s) ++fast;
    flexing[n] = fast >= needed ? 1 : 0;
  }
  close_gaps(flexing, static_cast<std::size_t>(std::lround(options.max_flex_gap_s / rec.dt_s)));
  for (auto [b, e] : mask_runs(flexing, static_cast<std::size_t>(options.min_flex_s / rec.dt_s)))
    out.push_back({"flex", b, e});
  return out;
}

CalibRecording make_recording(const io::RecordingMeta& meta, const std::vector<ImuSample>& samples,
                              const std::string& name, const DataOptions& options) {
  CalibRecording rec;
  rec.name = name;
  rec.meta = meta;
  if (samples.empty())
    io::throw_input_error(name, 0, "no IMU samples: expected at least 1 s of data");
  const std::int64_t t_first = samples.front().t_ns;
  for (const ImuSample& smp : samples) {
    const double t = 1e-9 * static_cast<double>(smp.t_ns - t_first);
    RawSensor& r = rec.raw[smp.sensor];
    if (smp.has_gyr) {
      r.gyr.t_s.push_back(t);
      r.gyr.v.push_back(smp.gyr_rad_s);
    }
    if (smp.has_acc) {
      r.acc.t_s.push_back(t);
      r.acc.v.push_back(smp.acc_m_s2);
    }
    if (smp.has_mag) {
      r.mag.t_s.push_back(t);
      r.mag.v.push_back(smp.mag_ut);
    }
  }
  check_gaps(rec);
  drop_faulty_sensors(rec);
  drop_or_warn_short_sensors(rec);
  build_grid(rec, options);
  return rec;
}

void apply_chip_calibration(CalibRecording& rec, const std::map<SensorId, ImuIntrinsics>& chips,
                            const DataOptions& options) {
  if (rec.chip_calibrated) {
    if (same_chip_matrices(rec.applied_chips, chips)) return;
    io::throw_input_error(rec.name, 0,
                          "the recording's samples were already corrected by a different chip "
                          "calibration: expected the same matrices, or the raw recording");
  }
  bool any_raw = false;
  for (const RawSensor& r : rec.raw) any_raw = any_raw || !r.gyr.v.empty() || !r.acc.v.empty();
  if (!any_raw)
    io::throw_input_error(rec.name, 0,
                          "the recording carries no raw samples: a chip calibration applies to "
                          "recordings read by load_recording or built by make_recording");
  for (const auto& [s, in] : chips) {
    RawSensor& r = rec.raw[s];
    if (in.gyr_scale_misalignment)
      for (Vec3d& v : r.gyr.v) v = *in.gyr_scale_misalignment * v;
    if (in.acc_scale_misalignment)
      for (Vec3d& v : r.acc.v) v = *in.acc_scale_misalignment * v;
  }
  rec.sensors = {};
  rec.phases.clear();
  rec.phases_from_file = false;
  rec.gyr_bias_rad_s = {};
  build_grid(rec, options);
  rec.chip_calibrated = true;
  rec.applied_chips = chips;
}

namespace {

void build_grid(CalibRecording& rec, const DataOptions& options) {
  const std::string& name = rec.name;
  const io::RecordingMeta& meta = rec.meta;
  if (rec.raw[kHandSensor].gyr.t_s.size() < 2 || rec.raw[kHandSensor].acc.t_s.size() < 2)
    io::throw_input_error(
        name, 0,
        "no gyroscope and accelerometer samples of sensor 'hand': the hand IMU is "
        "required for a calibration");
  // Grid: the hand accelerometer's rate over the span every present sensor covers.
  double dt = median_step(rec.raw[kHandSensor].acc.t_s);
  if (!(dt > 0)) dt = 0.01;
  double t_begin = -1e300, t_end = 1e300;
  for (SensorId s = 0; s < kNumSensors; ++s) {
    const RawSensor& r = rec.raw[s];
    if (r.gyr.t_s.empty() && r.acc.t_s.empty()) continue;
    if (r.gyr.t_s.size() < 2 || r.acc.t_s.size() < 2) {
      std::ostringstream os;
      os << "sensor '" << sensor_name(s) << "' has " << r.gyr.t_s.size() << " gyroscope and "
         << r.acc.t_s.size() << " accelerometer samples: expected both channels";
      io::throw_input_error(name, 0, os.str());
    }
    t_begin = std::max({t_begin, r.gyr.t_s.front(), r.acc.t_s.front()});
    t_end = std::min({t_end, r.gyr.t_s.back(), r.acc.t_s.back()});
  }
  if (t_end - t_begin < 1.0) {
    std::ostringstream os;
    os << "the sensors overlap for " << std::max(0.0, t_end - t_begin)
       << " s: expected at least 1 s of data from every sensor";
    io::throw_input_error(name, 0, os.str());
  }
  rec.dt_s = dt;
  rec.t0_s = t_begin;
  rec.size = static_cast<std::size_t>(std::floor((t_end - t_begin) / dt)) + 1;
  for (SensorId s = 0; s < kNumSensors; ++s) {
    const RawSensor& r = rec.raw[s];
    if (r.gyr.t_s.empty()) continue;
    SensorSeries& ser = rec.sensors[s];
    const RawChannel dg = derivative(r.gyr, options.angular_acc_half_window);
    ser.gyr_rad_s.resize(rec.size);
    ser.dgyr_rad_s2.resize(rec.size);
    ser.acc_m_s2.resize(rec.size);
    const bool has_mag = r.mag.t_s.size() >= 2;
    if (has_mag) ser.mag_ut.resize(rec.size, Vec3d::Constant(std::nan("")));
    std::size_t cg = 0, cd = 0, ca = 0, cm = 0;
    for (std::size_t n = 0; n < rec.size; ++n) {
      const double t = t_begin + dt * static_cast<double>(n);
      interpolate(r.gyr, t, cg, ser.gyr_rad_s[n]);
      interpolate(dg, t, cd, ser.dgyr_rad_s2[n]);
      interpolate(r.acc, t, ca, ser.acc_m_s2[n]);
      if (has_mag) interpolate(r.mag, t, cm, ser.mag_ut[n]);
    }
  }
  // Phases: from the file when it has them, else detected.
  const std::vector<PhaseSpan> rests = detect_rest(rec, options);
  auto to_index = [&](double t_s) {
    const double x = (t_s - t_begin) / dt;
    return static_cast<std::size_t>(std::clamp(x, 0.0, static_cast<double>(rec.size)));
  };
  if (!meta.phases.empty()) {
    rec.phases_from_file = true;
    for (const io::Phase& p : meta.phases) {
      PhaseSpan sp{p.label, to_index(p.start_s), to_index(p.end_s)};
      if (sp.end > sp.begin) rec.phases.push_back(sp);
    }
    for (const PhaseSpan& r : rests) rec.phases.push_back(r);
    // Labelled phases that are all `flat` (or `rest`) say where the hand lay still, not where it
    // moved: the time between them and the detected rests is the motion, as in an unlabelled
    // recording (before, such a recording gave the fit no motion at all).
    const bool any_motion =
        std::any_of(rec.phases.begin(), rec.phases.end(),
                    [](const PhaseSpan& p) { return p.label != "flat" && p.label != "rest"; });
    if (!any_motion) {
      std::vector<PhaseSpan> still = rec.phases;
      std::sort(still.begin(), still.end(),
                [](const PhaseSpan& a, const PhaseSpan& b) { return a.begin < b.begin; });
      std::size_t last = 0;
      for (const PhaseSpan& p : still) {
        if (p.begin > last) rec.phases.push_back({"motion", last, p.begin});
        last = std::max(last, p.end);
      }
      if (last < rec.size) rec.phases.push_back({"motion", last, rec.size});
    }
  } else {
    // Every present accelerometer's mean direction over a rest.
    auto directions = [&](const PhaseSpan& r) {
      std::array<Vec3d, kNumSensors> u{};
      for (SensorId s = 0; s < kNumSensors; ++s) {
        if (!rec.has_sensor(s)) continue;
        Vec3d sum = Vec3d::Zero();
        for (std::size_t n = r.begin; n < r.end; ++n) sum += rec.sensors[s].acc_m_s2[n];
        u[s] = sum.normalized();
      }
      return u;
    };
    std::optional<std::array<Vec3d, kNumSensors>> first_flat;
    std::size_t last = 0;
    for (const PhaseSpan& r : rests) {
      if (r.begin > last) rec.phases.push_back({"motion", last, r.begin});
      const bool long_enough = meta.protocol != "static" &&
                               static_cast<double>(r.end - r.begin) * dt >= options.min_flat_s;
      bool flat = long_enough && !first_flat;
      if (flat) {
        first_flat = directions(r);
      } else if (long_enough && options.flat_match_deg > 0.0) {
        // A later rest in the flat pose again: every IMU sees gravity as in the first one.
        const std::array<Vec3d, kNumSensors> u = directions(r);
        flat = true;
        for (SensorId s = 0; s < kNumSensors; ++s)
          if (rec.has_sensor(s))
            flat = flat &&
                   u[s].dot((*first_flat)[s]) >= std::cos(options.flat_match_deg * kPi / 180.0);
      }
      rec.phases.push_back({flat ? "flat" : "rest", r.begin, r.end});
      last = r.end;
    }
    if (last < rec.size) rec.phases.push_back({"motion", last, rec.size});
  }
  // Gyroscope bias from the rests (detected rests and labelled flat phases): the mean rate.
  for (SensorId s = 0; s < kNumSensors; ++s) {
    if (!rec.has_sensor(s)) continue;
    Vec3d sum = Vec3d::Zero();
    std::size_t count = 0;
    for (const PhaseSpan& p : rec.phases) {
      if (p.label != "rest" && p.label != "flat") continue;
      for (std::size_t n = p.begin; n < p.end; ++n) {
        sum += rec.sensors[s].gyr_rad_s[n];
        ++count;
      }
    }
    if (count * dt < 0.5) continue;
    const Vec3d bias = sum / static_cast<double>(count);
    rec.gyr_bias_rad_s[s] = bias;
    for (Vec3d& w : rec.sensors[s].gyr_rad_s) w -= bias;
  }
}

}  // namespace

}  // namespace handkin::calib
