// The motions of SPEC §7 (and the paper's experiments), built from smooth ramps and windowed
// sinusoids (motion.h). Angles in the helpers are degrees; channels hold radians and metres.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "handkin/io/errors.h"
#include "handkin/model/anthropometry.h"
#include "motion.h"
#include "random.h"

namespace handkin::sim {
namespace {

constexpr double kDeg = kRadPerDeg;
constexpr Finger kLongFingers[] = {Finger::kIndex, Finger::kMiddle, Finger::kRing, Finger::kLittle};

/// Radial spread direction of each finger's abduction (times the side's radial sign).
double spread_direction(Finger f) {
  switch (f) {
    case Finger::kIndex:
      return 1.0;
    case Finger::kMiddle:
      return 0.3;
    case Finger::kRing:
      return -0.9;
    case Finger::kLittle:
      return -1.5;
    default:
      return 0.0;
  }
}

struct Ctx {
  const TrueHand& hand;
  double rs;  ///< +1 right hand (H's z radial), -1 left hand
  std::mt19937_64 rng;
  Gauss g{rng};
  Vec3d table_m{0.10, 0.35, 0.78};  ///< hand IMU on the table (G, m)

  Ctx(const TrueHand& h, const SimOptions& o)
      : hand(h),
        rs(o.side == Side::kRight ? 1.0 : -1.0),
        rng(make_rng(o.seed, Stream::kMotion, 0, o.trial)) {}
  Ctx(const Ctx&) = delete;

  double vary(double value, double rel) { return value * (1.0 + rel * g.truncated(2.0)); }
};

void set_finger(ChannelValues& c, Finger f, double mcp, double pip, double dip,
                double mcp_abd = 0.0) {
  c[flex_channel(f, 0)] = mcp * kDeg;
  c[flex_channel(f, 1)] = pip * kDeg;
  c[flex_channel(f, 2)] = dip * kDeg;
  c[abd_channel(f, 0)] = mcp_abd * kDeg;
  c[abd_channel(f, 1)] = 0.0;
  c[abd_channel(f, 2)] = 0.0;
}

/// Thumb: CMC flexion (palmar), CMC abduction toward the index (deg, signed by side), MCP, IP.
void set_thumb(Ctx& x, ChannelValues& c, double cmc_flex, double cmc_to_index, double mcp,
               double ip) {
  c[flex_channel(Finger::kThumb, 0)] = cmc_flex * kDeg;
  c[abd_channel(Finger::kThumb, 0)] = -x.rs * cmc_to_index * kDeg;
  c[flex_channel(Finger::kThumb, 1)] = mcp * kDeg;
  c[abd_channel(Finger::kThumb, 1)] = 0.0;
  c[flex_channel(Finger::kThumb, 2)] = ip * kDeg;
  c[abd_channel(Finger::kThumb, 2)] = 0.0;
}

void set_fingers_zero(ChannelValues& c) {
  for (int i = 0; i < kFingerChannels; ++i) c[i] = 0.0;
}

/// Hand flat on the table, palm down; heading and position vary a little per placement.
ChannelValues table_pose(Ctx& x, const ChannelValues& from, double heading_sd_deg = 3.0,
                         double pos_sd_m = 0.01) {
  ChannelValues c = from;
  set_fingers_zero(c);
  c[kHandYaw] = x.hand.heading_rad + heading_sd_deg * kDeg * x.g.truncated(2.0);
  c[kHandRoll] = 0.0;
  c[kHandPitch] = 0.0;
  c[kHandPx] = x.table_m.x() + pos_sd_m * x.g.truncated(2.0);
  c[kHandPy] = x.table_m.y() + pos_sd_m * x.g.truncated(2.0);
  c[kHandPz] = x.table_m.z();
  return c;
}

/// The hand raised above the table (fingers unchanged).
ChannelValues raised(Ctx& x, const ChannelValues& from, double dz_m, double roll_deg,
                     double pitch_deg, double dyaw_deg = 0.0) {
  ChannelValues c = from;
  c[kHandYaw] = x.hand.heading_rad + dyaw_deg * kDeg;
  c[kHandRoll] = roll_deg * kDeg;
  c[kHandPitch] = pitch_deg * kDeg;
  c[kHandPx] = x.table_m.x() + 0.02 * x.g.truncated(2.0);
  c[kHandPy] = x.table_m.y() - 0.05 + 0.02 * x.g.truncated(2.0);
  c[kHandPz] = x.table_m.z() + dz_m;
  return c;
}

ChannelValues with_relaxed_fingers(Ctx& x, ChannelValues c) {
  for (Finger f : kLongFingers) set_finger(c, f, x.vary(12, 0.2), x.vary(18, 0.2), x.vary(8, 0.2));
  set_thumb(x, c, 8, 10, 8, 10);
  return c;
}

// --- pinch: the thumb tip placed on the index tip (true kinematics) -----------------------

/// Solves the thumb's CMC flexion/abduction, MCP and IP flexion so that the true thumb tip
/// coincides with the true index tip. Throws std::runtime_error if it cannot (internal).
bool solve_pinch(Ctx& x, ChannelValues& c, std::string& why) {
  const int idx[4] = {flex_channel(Finger::kThumb, 0), abd_channel(Finger::kThumb, 0),
                      flex_channel(Finger::kThumb, 1), flex_channel(Finger::kThumb, 2)};
  // Ranges in channel units (the abduction's sign follows the side).
  const double lo_to_index = -20 * kDeg, hi_to_index = 75 * kDeg;
  double lo[4] = {-20 * kDeg, 0, -5 * kDeg, -5 * kDeg};
  double hi[4] = {70 * kDeg, 0, 80 * kDeg, 85 * kDeg};
  lo[1] = x.rs > 0 ? -hi_to_index : lo_to_index;
  hi[1] = x.rs > 0 ? -lo_to_index : hi_to_index;
  const Vec3d target = true_tip_H_mm(x.hand, Finger::kIndex, c);
  auto residual = [&](const Eigen::Vector4d& th) {
    ChannelValues cc = c;
    for (int i = 0; i < 4; ++i) cc[idx[i]] = th[i];
    return Vec3d(true_tip_H_mm(x.hand, Finger::kThumb, cc) - target);
  };
  auto clamp = [&](Eigen::Vector4d& th) {
    for (int i = 0; i < 4; ++i) th[i] = std::clamp(th[i], lo[i], hi[i]);
  };
  // Levenberg-Marquardt toward a start theta0 with a pull that fades out (it resolves the
  // redundancy of four angles for three coordinates), steps limited to 0.15 rad; several starts,
  // the first that reaches the tip wins.
  auto solve_from = [&](const Eigen::Vector4d& theta0) {
    Eigen::Vector4d theta = theta0;
    double weight = 20.0;  // mm per rad of deviation from theta0
    for (int it = 0; it < 100; ++it, weight *= 0.85) {
      const Vec3d r = residual(theta);
      if (r.norm() < 1e-6) break;
      Eigen::Matrix<double, 3, 4> J;
      for (int i = 0; i < 4; ++i) {
        Eigen::Vector4d tp = theta, tm = theta;
        tp[i] += 1e-6;
        tm[i] -= 1e-6;
        J.col(i) = (residual(tp) - residual(tm)) / 2e-6;
      }
      const double w2 = weight * weight + 1e-6;
      const Eigen::Matrix4d A = J.transpose() * J + w2 * Eigen::Matrix4d::Identity();
      Eigen::Vector4d step =
          -A.ldlt().solve(J.transpose() * r + weight * weight * (theta - theta0));
      if (step.norm() > 0.15) step *= 0.15 / step.norm();
      theta += step;
      clamp(theta);
    }
    return theta;
  };
  double best_err = 1e300;
  Eigen::Vector4d best;
  for (double cmc_flex : {30.0, 10.0, 50.0})
    for (double to_index : {40.0, 20.0, 60.0}) {
      if (best_err < 1e-4) break;
      const Eigen::Vector4d theta0(cmc_flex * kDeg, -x.rs * to_index * kDeg, 20 * kDeg, 20 * kDeg);
      const Eigen::Vector4d theta = solve_from(theta0);
      const double err = residual(theta).norm();
      if (err < best_err) {
        best_err = err;
        best = theta;
      }
    }
  if (best_err > 1e-4) {
    why = "simulator: the thumb cannot reach the index tip (" + std::to_string(best_err) +
          " mm left)";
    return false;
  }
  for (int i = 0; i < 4; ++i) c[idx[i]] = best[i];
  return true;
}

/// One pinch cycle: approach, contact (labelled), release. Hand pose channels untouched.
void pinch_cycle(Ctx& x, Timeline& tl, double approach_s, double contact_s, double release_s,
                 double pause_s) {
  ChannelValues c = tl.pose();
  for (Finger f : {Finger::kMiddle, Finger::kRing, Finger::kLittle})
    set_finger(c, f, x.vary(25, 0.2), x.vary(35, 0.2), x.vary(15, 0.2));
  // Tip pinch: the index moderately flexed; if the subject's thumb cannot reach that pose, the
  // index flexes less or more (its tip moves away from or toward the thumb's CMC).
  const double mcp = x.vary(50, 0.1), pip = x.vary(62, 0.1), dip = x.vary(28, 0.15);
  std::string why;
  bool ok = false;
  for (double more : {1.0, 0.9, 1.1, 0.8, 1.2, 0.7, 1.3}) {
    if (ok) break;
    set_finger(c, Finger::kIndex, mcp * more, pip * more, dip * more);
    ok = solve_pinch(x, c, why);
  }
  if (!ok) throw std::runtime_error(why);
  tl.move_to(c, approach_s);
  tl.add_phase("contact", tl.now(), tl.now() + contact_s);
  tl.hold(contact_s);
  tl.move_to(with_relaxed_fingers(x, tl.pose()), release_s);
  tl.hold(pause_s);
}

int fit_cycles(const std::optional<double>& duration, double overhead_s, double cycle_s,
               int natural) {
  if (!duration) return natural;
  return std::max(1, static_cast<int>(std::floor((*duration - overhead_s) / cycle_s)));
}

/// Rest flat on the table for `duration` seconds, labelled `flat`.
void rest_flat(Ctx& x, Timeline& tl, double move_s, double duration) {
  if (move_s > 0.0) tl.move_to(table_pose(x, tl.pose()), move_s);
  tl.add_phase("flat", tl.now(), tl.now() + duration);
  tl.hold(duration);
}

// --- the protocols -------------------------------------------------------------------------

void calibration(Ctx& x, Timeline& tl, const std::optional<double>& duration) {
  // Natural: 6 flex cycles, 3 spreads, 5 fast flexions, 4 s of thumb circles, 3 pinches, a 5 s
  // hand shake (51 s). A given duration scales the numbers (at least one of each), keeping the
  // flat 6 s and the shake.
  const double shake_s = 5.0, fixed_s = 12.8 + shake_s, natural_var_s = 33.6;
  const double scale = duration ? std::clamp((*duration - fixed_s) / natural_var_s, 0.0, 1e6) : 1.0;
  auto count = [&](int natural) {
    return std::max(1, static_cast<int>(std::lround(natural * scale)));
  };
  const int n_flex = std::max(2, count(6)), n_spread = count(3), n_fast = count(5);
  const int n_pinch = count(3);
  const double thumb_s = std::max(2.0, 4.0 * scale);
  rest_flat(x, tl, 0.0, 6.0);
  tl.move_to(raised(x, tl.pose(), 0.20, 5.0, -10.0), 1.5);
  tl.hold(0.5);
  // flex: MCP, PIP and DIP of all fingers (and the thumb's joints), no abduction; the hand sways a
  // little as a raised hand does.
  const double flex0 = tl.now();
  for (int i = 0; i < n_flex; ++i) {
    ChannelValues c = tl.pose();
    for (Finger f : kLongFingers)
      set_finger(c, f, x.vary(70, 0.12), x.vary(80, 0.12), x.vary(50, 0.15));
    set_thumb(x, c, x.vary(25, 0.2), 0.0, x.vary(40, 0.15), x.vary(50, 0.15));
    tl.move_to(c, x.vary(0.9, 0.1));
    tl.hold(0.2);
    ChannelValues open = tl.pose();
    set_fingers_zero(open);
    tl.move_to(open, x.vary(0.9, 0.1));
    tl.hold(0.2);
  }
  tl.add_phase("flex", flex0, tl.now());
  tl.oscillate(kHandRoll, 2.5 * kDeg, 0.31, 0.0, flex0, tl.now(), 1.0);
  tl.oscillate(kHandPitch, 2.0 * kDeg, 0.23, 1.0, flex0, tl.now(), 1.0);

  // free: abduction, fast flexion, thumb motion, thumb-index contacts; the hand turns.
  const double free0 = tl.now();
  for (int i = 0; i < n_spread; ++i) {
    ChannelValues c = tl.pose();
    const double spread = x.vary(15, 0.2);
    for (Finger f : kLongFingers)
      set_finger(c, f, x.vary(10, 0.3), 5, 3, x.rs * spread_direction(f) * spread);
    tl.move_to(c, x.vary(0.8, 0.1));
    for (Finger f : kLongFingers)
      set_finger(c, f, x.vary(15, 0.3), 8, 4, -0.5 * x.rs * spread_direction(f) * spread);
    tl.move_to(c, x.vary(0.8, 0.1));
  }
  for (int i = 0; i < n_fast; ++i) {
    ChannelValues c = tl.pose();
    for (Finger f : kLongFingers)
      set_finger(c, f, x.vary(55, 0.15), x.vary(65, 0.15), x.vary(40, 0.2),
                 0.3 * x.rs * spread_direction(f) * x.vary(10, 0.3));
    tl.move_to(c, x.vary(0.3, 0.1));
    ChannelValues open = tl.pose();
    for (Finger f : kLongFingers) set_finger(open, f, 5, 5, 3, 0.0);
    tl.move_to(open, x.vary(0.3, 0.1));
  }
  {
    // Thumb circumduction: CMC flexion and abduction in quadrature, MCP and IP following.
    const double t0 = tl.now(), t1 = t0 + thumb_s;
    const double f_hz = x.vary(0.6, 0.1);
    tl.oscillate(flex_channel(Finger::kThumb, 0), 20 * kDeg, f_hz, 0.0, t0, t1, 0.6);
    tl.oscillate(abd_channel(Finger::kThumb, 0), 20 * kDeg, f_hz, 0.5 * kPi, t0, t1, 0.6);
    tl.oscillate(flex_channel(Finger::kThumb, 1), 15 * kDeg, 2 * f_hz, 0.3, t0, t1, 0.6);
    tl.oscillate(flex_channel(Finger::kThumb, 2), 20 * kDeg, 2 * f_hz, 0.9, t0, t1, 0.6);
    tl.hold(thumb_s);
  }
  for (int i = 0; i < n_pinch; ++i) pinch_cycle(x, tl, 0.7, 1.0, 0.6, 0.3);
  {
    // Hand shake: the forearm turning (roll about H's y) and then the wrist flexing (pitch about
    // H's z, about a wrist 60 mm proximal of the hand IMU), each about 2 Hz, the fingers relaxed.
    // It turns the hand fast (|ω| up to ≈ 5 rad/s, |ω̇| ≈ 60 rad/s²), which the root joints'
    // lever arms need to see their centres in the hand (docs/calibration.md, "Root centres").
    const double t0 = tl.now(), half = 0.5 * shake_s, wrist_m = 0.06;
    const double f_hz = x.vary(2.0, 0.1), roll = x.vary(25, 0.15), pitch = x.vary(20, 0.15);
    tl.oscillate(kHandRoll, roll * kDeg, f_hz, 0.0, t0, t0 + half, 0.4);
    tl.oscillate(kHandPitch, pitch * kDeg, f_hz, 0.0, t0 + half, t0 + shake_s, 0.4);
    tl.oscillate(kHandPz, -wrist_m * pitch * kDeg, f_hz, 0.0, t0 + half, t0 + shake_s, 0.4);
    tl.hold(shake_s);
  }
  ChannelValues end_free = tl.pose();
  set_fingers_zero(end_free);
  tl.move_to(end_free, 0.8);
  const double free1 = tl.now();
  tl.add_phase("free", free0, free1);
  tl.oscillate(kHandRoll, 50 * kDeg, 0.17, 0.0, free0, free1, 1.5);
  tl.oscillate(kHandPitch, 25 * kDeg, 0.23, 0.7, free0, free1, 1.5);
  tl.oscillate(kHandYaw, 30 * kDeg, 0.11, 0.0, free0, free1, 1.5);
  tl.hold(0.3);
  rest_flat(x, tl, 1.5, 3.0);
}

void flexion(Ctx& x, Timeline& tl, const std::optional<double>& duration) {
  rest_flat(x, tl, 0.0, 2.0);
  ChannelValues up = with_relaxed_fingers(x, raised(x, tl.pose(), 0.25, 0.0, 0.0));
  set_finger(up, Finger::kIndex, 0, 0, 0);
  tl.move_to(up, 1.5);
  tl.hold(0.5);
  const int n = fit_cycles(duration, 8.5, 1.1, 5);
  for (int i = 0; i < n; ++i) {
    ChannelValues c = tl.pose();
    set_finger(c, Finger::kIndex, x.vary(82, 0.05), x.vary(98, 0.05), x.vary(65, 0.08));
    tl.move_to(c, x.vary(0.5, 0.1));
    ChannelValues open = tl.pose();
    set_finger(open, Finger::kIndex, 0, 0, 0);
    tl.move_to(open, x.vary(0.5, 0.1));
    tl.hold(0.1);
  }
  tl.hold(0.4);
  rest_flat(x, tl, 1.5, 2.0);
}

void circles(Ctx& x, Timeline& tl, const std::optional<double>& duration) {
  rest_flat(x, tl, 0.0, 2.0);
  ChannelValues c = with_relaxed_fingers(x, raised(x, tl.pose(), 0.20, 0.0, 0.0));
  for (Finger f : {Finger::kMiddle, Finger::kRing, Finger::kLittle})
    set_finger(c, f, x.vary(30, 0.1), x.vary(40, 0.1), x.vary(20, 0.1));
  set_finger(c, Finger::kIndex, 20, 3, 2);
  tl.move_to(c, 1.5);
  tl.hold(0.3);
  const int n = fit_cycles(duration, 8.0, 1.0, 5);
  const double period = x.vary(1.0, 0.08);
  const double t0 = tl.now(), t1 = t0 + n * period + 0.6;
  const double abd = x.vary(20, 0.1), fl = x.vary(20, 0.1);
  tl.oscillate(flex_channel(Finger::kIndex, 0), fl * kDeg, 1.0 / period, 0.0, t0, t1, 0.3);
  tl.oscillate(abd_channel(Finger::kIndex, 0), abd * kDeg, 1.0 / period, 0.5 * kPi, t0, t1, 0.3);
  tl.hold(t1 - t0 + 0.3);
  rest_flat(x, tl, 1.5, 2.0);
}

void pinch(Ctx& x, Timeline& tl, const std::optional<double>& duration) {
  rest_flat(x, tl, 0.0, 2.0);
  tl.move_to(with_relaxed_fingers(x, raised(x, tl.pose(), 0.20, 0.0, 0.0)), 1.5);
  const int n = fit_cycles(duration, 7.0, 2.6, 10);
  for (int i = 0; i < n; ++i) {
    // The hand turns to a new orientation during each cycle (also during contact).
    const double t = tl.now(), d = 2.6;
    const ChannelValues target = raised(x, tl.pose(), x.g.uniform(0.1, 0.3), x.g.uniform(-80, 80),
                                        x.g.uniform(-40, 40), x.g.uniform(-40, 40));
    for (int ch : {kHandYaw, kHandRoll, kHandPitch, kHandPx, kHandPy, kHandPz})
      tl.move_channel(ch, target[ch], t, d);
    pinch_cycle(x, tl, 0.6, 1.0, 0.6, 0.4);
  }
  rest_flat(x, tl, 1.5, 2.0);
}

void rapid(Ctx& x, Timeline& tl, const std::optional<double>& duration) {
  rest_flat(x, tl, 0.0, 2.0);
  ChannelValues up = raised(x, tl.pose(), 0.25, 0.0, 20.0);
  set_fingers_zero(up);
  tl.move_to(up, 1.5);
  tl.hold(0.5);
  const double period = 60.0 / 116.0;
  const double move = 0.19, dwell = 0.5 * period - move;
  const int n = fit_cycles(duration, 8.0, period, 30);
  for (int i = 0; i < n; ++i) {
    ChannelValues c = tl.pose();
    for (Finger f : kLongFingers)
      set_finger(c, f, x.vary(75, 0.05), x.vary(95, 0.05), x.vary(60, 0.05));
    tl.move_to(c, move);  // the thumb stays extended
    tl.hold(dwell);
    ChannelValues open = tl.pose();
    set_fingers_zero(open);
    tl.move_to(open, move);
    tl.hold(dwell);
  }
  tl.hold(0.5);
  rest_flat(x, tl, 1.5, 2.0);
}

void flat_repeat(Ctx& x, Timeline& tl, const std::optional<double>& duration) {
  rest_flat(x, tl, 0.0, 4.0);
  const int n = fit_cycles(duration, 4.0, 12.0, 10);
  for (int i = 0; i < n; ++i) {
    ChannelValues c = raised(x, tl.pose(), 0.15, x.g.uniform(-10, 10), x.g.uniform(-15, 5));
    for (Finger f : kLongFingers)
      set_finger(c, f, x.vary(70, 0.05), x.vary(85, 0.05), x.vary(50, 0.08));
    set_thumb(x, c, x.vary(25, 0.1), x.vary(15, 0.1), x.vary(35, 0.1), x.vary(45, 0.1));
    tl.move_to(c, 1.2);
    tl.hold(3.6);
    rest_flat(x, tl, 1.2, 6.0);
  }
}

void mold_repeat(Ctx& x, Timeline& tl, const std::optional<double>& duration) {
  rest_flat(x, tl, 0.0, 4.0);
  // The grip of the mould: the same joint angles at every clench.
  ChannelValues grip = tl.pose();
  for (Finger f : kLongFingers)
    set_finger(grip, f, x.vary(50, 0.1), x.vary(60, 0.1), x.vary(30, 0.15),
               0.2 * x.rs * spread_direction(f) * 5.0);
  set_thumb(x, grip, x.vary(30, 0.1), x.vary(25, 0.1), x.vary(25, 0.1), x.vary(20, 0.1));
  const int n = fit_cycles(duration, 4.0, 12.0, 10);
  for (int i = 0; i < n; ++i) {
    ChannelValues c = raised(x, grip, x.g.uniform(0.1, 0.3), x.g.uniform(-90, 90),
                             x.g.uniform(-45, 45), x.g.uniform(-60, 60));
    tl.move_to(c, 0.8);
    tl.add_phase("clench", tl.now(), tl.now() + 4.4);
    tl.hold(4.4);
    tl.move_to(with_relaxed_fingers(
                   x, raised(x, tl.pose(), 0.2, x.g.uniform(-20, 20), x.g.uniform(-10, 10))),
               0.8);
    tl.hold(6.0);
  }
  rest_flat(x, tl, 1.5, 2.0);
}

void free_motion(Ctx& x, Timeline& tl, double total_s) {
  rest_flat(x, tl, 0.0, 2.0);
  ChannelValues base = raised(x, tl.pose(), 0.2, 0.0, 0.0);
  for (Finger f : kLongFingers) set_finger(base, f, 35, 45, 25);
  set_thumb(x, base, 20, 15, 20, 25);
  tl.move_to(base, 1.5);
  const double t0 = tl.now(), t1 = std::max(t0 + 2.0, total_s - 3.5);
  // Finger synergy (all fingers close together) plus each joint's own motion.
  const double syn_f[3] = {x.g.uniform(0.15, 0.4), x.g.uniform(0.4, 0.8), x.g.uniform(0.8, 1.3)};
  const double syn_p[3] = {x.g.uniform(0, 2 * kPi), x.g.uniform(0, 2 * kPi),
                           x.g.uniform(0, 2 * kPi)};
  const double limits[3] = {40 * kDeg, 45 * kDeg, 25 * kDeg};
  for (Finger f : kAllFingers) {
    for (int k = 0; k < 3; ++k) {
      const int ch = flex_channel(f, k);
      const double lim = f == Finger::kThumb ? 25 * kDeg : limits[k];
      tl.set_osc_limit(ch, lim);
      for (int j = 0; j < 3; ++j) tl.oscillate(ch, 0.5 * lim, syn_f[j], syn_p[j], t0, t1, 1.0);
      for (int j = 0; j < 2; ++j)
        tl.oscillate(ch, 0.4 * lim, x.g.uniform(0.2, 1.2), x.g.uniform(0, 2 * kPi), t0, t1, 1.0);
    }
    const bool thumb = f == Finger::kThumb;
    const double abd_lim = thumb ? 20 * kDeg : 12 * kDeg * std::abs(spread_direction(f)) + 2 * kDeg;
    const int ach = abd_channel(f, 0);
    tl.set_osc_limit(ach, abd_lim);
    for (int j = 0; j < 2; ++j)
      tl.oscillate(ach, 0.6 * abd_lim, x.g.uniform(0.2, 1.0), x.g.uniform(0, 2 * kPi), t0, t1, 1.0);
  }
  const double hand_lim[6] = {60 * kDeg, 70 * kDeg, 40 * kDeg, 0.15, 0.15, 0.12};
  for (int i = 0; i < 6; ++i) {
    const int ch = kHandYaw + i;
    tl.set_osc_limit(ch, hand_lim[i]);
    for (int j = 0; j < 3; ++j)
      tl.oscillate(ch, 0.5 * hand_lim[i], x.g.uniform(0.05, 0.4), x.g.uniform(0, 2 * kPi), t0, t1,
                   1.5);
  }
  tl.hold(t1 - t0);
  rest_flat(x, tl, 1.5, 2.0);
}

}  // namespace

ProtocolMotion build_protocol(const SimOptions& options, const TrueHand& hand) {
  Ctx x(hand, options);
  ChannelValues start{};
  start = table_pose(x, start, 0.0, 0.0);
  Timeline tl(start);
  const std::string& p = options.protocol;
  const auto& d = options.duration_s;
  if (p == "calibration")
    calibration(x, tl, d);
  else if (p == "flexion")
    flexion(x, tl, d);
  else if (p == "circles")
    circles(x, tl, d);
  else if (p == "pinch")
    pinch(x, tl, d);
  else if (p == "rapid")
    rapid(x, tl, d);
  else if (p == "flat_repeat")
    flat_repeat(x, tl, d);
  else if (p == "mold_repeat")
    mold_repeat(x, tl, d);
  else if (p == "free")
    free_motion(x, tl, d.value_or(60.0));
  else if (p == "static")
    rest_flat(x, tl, 0.0, d.value_or(300.0));
  else {
    std::string names;
    for (const std::string& n : protocol_names()) names += (names.empty() ? "" : ", ") + n;
    throw io::InputError("", 0, "protocol",
                         "--protocol: found '" + p + "', expected one of " + names);
  }
  ProtocolMotion pm;
  pm.motion = std::move(tl.motion());
  pm.phases = std::move(tl.phases());
  pm.duration_s = tl.now();
  return pm;
}

std::vector<std::string> protocol_names() {
  return {"calibration", "flexion",     "circles", "pinch", "rapid",
          "flat_repeat", "mold_repeat", "free",    "static"};
}

}  // namespace handkin::sim
