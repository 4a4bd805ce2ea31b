// Faults during a run, through the whole HandEstimator on simulated recordings (sensor errors
// and non-ideal joints on; the truth as the model): a sensor that goes silent mid-recording and
// returns, the hand IMU silent, gaps in the timestamps of all sensors, a silence shorter than the
// timeout, a magnetic disturbance. The faults are made by editing the simulated sample stream.
// The figures these tests assert are in docs/reliability.md ("Faults and long runs").
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "handkin/estimator/estimator_params.h"
#include "handkin/estimator/hand_estimator.h"
#include "handkin/io/errors.h"
#include "handkin/sim/simulator.h"

namespace handkin {
namespace {

using ::testing::HasSubstr;

struct Result {
  std::vector<HandEstimate> rows;
  std::vector<std::string> warnings;
  bool covariances_ok = true;  ///< every filter's P finite, symmetric, positive definite
};

bool spd(const auto& P) {
  if (!P.allFinite()) return false;
  if ((P - P.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(1.0, P.cwiseAbs().maxCoeff()))
    return false;
  return P.llt().info() == Eigen::Success;
}

void check_covariances(const HandEstimator& est, Result* r) {
  for (Finger f : kAllFingers) {
    const FingerFilter* ff = est.finger_filter(f);
    if (ff && ff->initialised() && !spd(ff->state().P)) r->covariances_ok = false;
  }
  if (est.hand_filter().initialised() && !spd(est.hand_filter().covariance()))
    r->covariances_ok = false;
}

std::vector<std::string>* g_warnings = nullptr;
void collect_warning(const std::string& m) { g_warnings->push_back(m); }

Result run(const sim::SimRecording& rec, const std::vector<ImuSample>& samples,
           const EstimatorParams& params = {}) {
  Result r;
  g_warnings = &r.warnings;
  io::set_warning_sink(&collect_warning);
  HandEstimator est(rec.truth, params, RecordingInfo{rec.meta.gyr_range_dps});
  HandEstimate e;
  std::size_t n = 0;
  for (const auto& s : samples) {
    est.push(s);
    while (est.pop(&e)) {
      r.rows.push_back(e);
      if (++n % 50 == 0) check_covariances(est, &r);
    }
  }
  est.finish();
  while (est.pop(&e)) r.rows.push_back(e);
  check_covariances(est, &r);
  io::set_warning_sink(nullptr);
  return r;
}

sim::SimRecording simulate(const char* protocol, double duration_s, std::uint64_t seed,
                           bool disturbance = false) {
  sim::SimOptions o;
  o.protocol = protocol;
  o.seed = seed;
  o.duration_s = duration_s;
  o.magnetic_disturbance = disturbance;
  return sim::simulate(o);
}

double t_s(const sim::SimRecording& rec, std::int64_t t_ns) {
  return static_cast<double>(t_ns - rec.samples.front().t_ns) * 1e-9;
}

/// The samples without those for which drop(sample, t_s) is true.
std::vector<ImuSample> without(const sim::SimRecording& rec,
                               const std::function<bool(const ImuSample&, double)>& drop) {
  std::vector<ImuSample> out;
  out.reserve(rec.samples.size());
  for (const auto& s : rec.samples)
    if (!drop(s, t_s(rec, s.t_ns))) out.push_back(s);
  return out;
}

/// Reference row of a timestamp (rows are one per hand gyroscope sample, as the estimates).
std::ptrdiff_t ref_row(const sim::SimRecording& rec, std::int64_t t_ns) {
  const auto& t = rec.reference.t_ns;
  const auto it = std::lower_bound(t.begin(), t.end(), t_ns);
  return it != t.end() && *it == t_ns ? it - t.begin() : -1;
}

struct Err {
  double joint_rms_deg = 0;  ///< over the nine joint angles
  double tip_rms_mm = 0;
  int rows = 0;
  int invalid = 0;  ///< rows of the window where the finger was not valid
};

/// Errors of finger f in rows with from_s <= t < to_s.
Err finger_error(const sim::SimRecording& rec, const Result& r, Finger f, double from_s,
                 double to_s) {
  const std::string fn(finger_name(f));
  std::vector<std::size_t> cols;
  for (int k = 0; k < 3; ++k)
    for (const char* a : {"flex", "abd", "pro"})
      cols.push_back(*rec.reference.column(joint_name(f, k) + "_" + a + "_deg"));
  const std::size_t ctip = *rec.reference.column(fn + "_tip_x_mm");
  Err e;
  double sa = 0, st = 0;
  for (const auto& row : r.rows) {
    const double t = t_s(rec, row.t_ns);
    if (t < from_s || t >= to_s) continue;
    const auto i = ref_row(rec, row.t_ns);
    if (i < 0) continue;
    const auto& fe = row.fingers[static_cast<int>(f)];
    if (!fe.valid) {
      ++e.invalid;
      continue;
    }
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) {
        const double d = fe.angles_deg[k][a] - rec.reference.data[cols[3 * k + a]][i];
        sa += d * d;
      }
    const Vec3d ref(rec.reference.data[ctip][i], rec.reference.data[ctip + 1][i],
                    rec.reference.data[ctip + 2][i]);
    st += (fe.tip_mm - ref).squaredNorm();
    ++e.rows;
  }
  if (e.rows) {
    e.joint_rms_deg = std::sqrt(sa / (9.0 * e.rows));
    e.tip_rms_mm = std::sqrt(st / e.rows);
  }
  return e;
}

/// Largest hand orientation error (q_G_H against the reference), deg, in [from_s, to_s).
double hand_worst_deg(const sim::SimRecording& rec, const Result& r, double from_s, double to_s,
                      int* invalid = nullptr) {
  const std::size_t cw = *rec.reference.column("hand_qw");
  double worst = 0;
  for (const auto& row : r.rows) {
    const double t = t_s(rec, row.t_ns);
    if (t < from_s || t >= to_s) continue;
    const auto i = ref_row(rec, row.t_ns);
    if (i < 0) continue;
    if (!row.hand_valid) {
      if (invalid) ++*invalid;
      continue;
    }
    const Quatd ref(rec.reference.data[cw][i], rec.reference.data[cw + 1][i],
                    rec.reference.data[cw + 2][i], rec.reference.data[cw + 3][i]);
    worst = std::max(worst, angle_between(row.q_G_H, ref) * kDegPerRad);
  }
  return worst;
}

int count_with(const std::vector<std::string>& w, const std::string& text) {
  return static_cast<int>(std::count_if(
      w.begin(), w.end(), [&](const std::string& m) { return m.find(text) != m.npos; }));
}

void print_error(const char* what, const Err& e) {
  std::printf("  %-34s joints %.2f deg RMS, tip %.2f mm RMS (%d rows, %d invalid)\n", what,
              e.joint_rms_deg, e.tip_rms_mm, e.rows, e.invalid);
}

// One simulated free recording shared by the tests (30 s, full hand).
const sim::SimRecording& free_rec() {
  static const sim::SimRecording rec = simulate("free", 30.0, 4);
  return rec;
}
const Result& free_clean() {
  static const Result r = run(free_rec(), free_rec().samples);
  return r;
}

constexpr double kSilentFrom = 12.0, kSilentTo = 15.0;  // s

enum Channel : unsigned { kGyr = 1, kAcc = 2, kMag = 4 };

/// The samples with the given channels of sensor id holding one reading in [from_s, to_s) (a chip
/// whose registers stop updating): that of `at_s`'s sample (by default the first in the window).
std::vector<ImuSample> frozen(const sim::SimRecording& rec, SensorId id, unsigned channels,
                              double from_s, double to_s, double at_s = -1.0) {
  if (at_s < 0.0) at_s = from_s;
  std::optional<Vec3d> g, a, m;
  for (const ImuSample& s : rec.samples) {
    if (s.sensor != id || t_s(rec, s.t_ns) < at_s) continue;
    if (s.has_gyr && !g) g = s.gyr_rad_s;
    if (s.has_acc && !a) a = s.acc_m_s2;
    if (s.has_mag && !m) m = s.mag_ut;
    if (g && a && (m || !(channels & kMag))) break;
  }
  std::vector<ImuSample> out = rec.samples;
  for (ImuSample& s : out) {
    const double t = t_s(rec, s.t_ns);
    if (s.sensor != id || t < from_s || t >= to_s) continue;
    if ((channels & kGyr) && s.has_gyr) s.gyr_rad_s = *g;
    if ((channels & kAcc) && s.has_acc) s.acc_m_s2 = *a;
    if ((channels & kMag) && s.has_mag && m) s.mag_ut = *m;
  }
  return out;
}

/// After every sensor is back at back_s (on the `free` recording): every finger valid again at
/// once (re-initialised at the first complete instant) and, from 2 s after, every finger and the
/// hand within a margin of the run without the fault.
void expect_everything_recovers(const sim::SimRecording& rec, const Result& r, double back_s) {
  for (Finger f : kAllFingers) {
    EXPECT_EQ(finger_error(rec, r, f, back_s + 0.01, back_s + 0.03).invalid, 0) << finger_name(f);
    const Err late = finger_error(rec, r, f, back_s + 2.0, 30.0);
    const Err clean = finger_error(rec, free_clean(), f, back_s + 2.0, 30.0);
    print_error((std::string(finger_name(f)) + ", from 2 s after").c_str(), late);
    EXPECT_LT(late.joint_rms_deg, clean.joint_rms_deg + 1.0) << finger_name(f);
    EXPECT_LT(late.tip_rms_mm, clean.tip_rms_mm + 2.0) << finger_name(f);
  }
  int hand_invalid = 0;
  const double hand_late = hand_worst_deg(rec, r, back_s + 2.0, 30.0, &hand_invalid);
  const double hand_clean = hand_worst_deg(rec, free_clean(), back_s + 2.0, 30.0);
  std::printf("  hand worst orientation error from 2 s after: %.2f deg (no fault %.2f deg)\n",
              hand_late, hand_clean);
  EXPECT_EQ(hand_invalid, 0);
  EXPECT_LT(hand_late, hand_clean + 5.0);
}

TEST(Faults, AStuckGyroscopeIsNamedAndCountsAsSilentUntilItReadsAgain) {
  // The index medial gyroscope holds its reading from 12 s to 15 s (a chip whose register stops
  // updating) while the finger moves: flagged within about a second, the finger restarts and is
  // invalid instead of integrating a frozen rate, then recovers once the reading changes.
  const auto& rec = free_rec();
  const Result& clean = free_clean();
  const SensorId id = sensor_id(Finger::kIndex, 1);
  const Result r = run(rec, frozen(rec, id, kGyr, kSilentFrom, kSilentTo));
  for (const std::string& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
  EXPECT_TRUE(r.covariances_ok);
  ASSERT_EQ(r.rows.size(), clean.rows.size());
  EXPECT_EQ(count_with(r.warnings, "sensor index_medial gyroscope has held"), 1)
      << ::testing::PrintToString(r.warnings);
  EXPECT_EQ(count_with(r.warnings, "sensor index_medial gyroscope reads again"), 1);
  // Flagged within 1 s of freezing (0.45 s here; undetected, the finger diverged: 92 deg joint
  // RMS from 2 s after it read again); invalid until it reads again, then valid at once.
  const Err stuck = finger_error(rec, r, Finger::kIndex, kSilentFrom + 1.0, kSilentTo);
  print_error("index, stuck", stuck);
  print_error("index, no fault, from 2 s after",
              finger_error(rec, clean, Finger::kIndex, kSilentTo + 2.0, 30.0));

  EXPECT_EQ(stuck.rows, 0);
  EXPECT_GT(stuck.invalid, 0);
  expect_everything_recovers(rec, r, kSilentTo);
  // The other fingers: as without the fault.
  for (Finger f : {Finger::kThumb, Finger::kMiddle, Finger::kRing, Finger::kLittle})
    EXPECT_EQ(finger_error(rec, r, f, 0.0, 30.0).tip_rms_mm,
              finger_error(rec, clean, f, 0.0, 30.0).tip_rms_mm)
        << finger_name(f);
}

TEST(Faults, AStuckOrDeadAccelerometerIsNamedAndNotUsed) {
  // The index medial accelerometer holds its reading from 12 s to 15 s while the finger moves:
  // named, its readings dropped (the finger runs on gyroscopes and constraints) until it reads
  // again. The hand accelerometer reading zeros all along: named; the hand and the fingers,
  // which start from the accelerometers, are never valid (before: hand_valid on every row,
  // 116 deg RMS off).
  const auto& rec = free_rec();
  const Result& clean = free_clean();
  const SensorId id = sensor_id(Finger::kIndex, 1);
  const std::vector<ImuSample> held = frozen(rec, id, kAcc, kSilentFrom, kSilentTo);
  std::vector<ImuSample> dead = rec.samples;
  for (ImuSample& s : dead)
    if (s.sensor == kHandSensor && s.has_acc) s.acc_m_s2.setZero();
  const Result r = run(rec, held);
  for (const std::string& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
  EXPECT_TRUE(r.covariances_ok);
  ASSERT_EQ(r.rows.size(), clean.rows.size());
  EXPECT_EQ(count_with(r.warnings, "sensor index_medial accelerometer has held"), 1);
  EXPECT_EQ(count_with(r.warnings, "sensor index_medial accelerometer reads again"), 1);
  EXPECT_EQ(r.warnings.size(), 2u);
  const Err during = finger_error(rec, r, Finger::kIndex, kSilentFrom + 0.5, kSilentTo);
  const Err during_clean = finger_error(rec, clean, Finger::kIndex, kSilentFrom + 0.5, kSilentTo);
  print_error("index, accelerometer held", during);
  print_error("index, no fault", during_clean);
  EXPECT_EQ(during.invalid, 0);
  EXPECT_LT(during.tip_rms_mm, during_clean.tip_rms_mm + 3.0);
  const Err late = finger_error(rec, r, Finger::kIndex, kSilentTo + 2.0, 30.0);
  const Err late_clean = finger_error(rec, clean, Finger::kIndex, kSilentTo + 2.0, 30.0);
  EXPECT_LT(late.tip_rms_mm, late_clean.tip_rms_mm + 1.0);

  const Result d = run(rec, dead);
  for (const std::string& w : d.warnings) std::printf("  warning: %s\n", w.c_str());
  EXPECT_EQ(count_with(d.warnings, "sensor hand accelerometer has read no gravity"), 1);
  ASSERT_EQ(d.rows.size(), clean.rows.size());
  int valid = 0;
  for (const auto& row : d.rows) {
    valid += row.hand_valid ? 1 : 0;
    for (const auto& f : row.fingers) valid += f.valid ? 1 : 0;
  }
  EXPECT_EQ(valid, 0);
}

TEST(Faults, AChipFrozenWholeIsNamedAndCountsAsSilentUntilItReadsAgain) {
  // The index medial chip's gyroscope and accelerometer hold one reading each from 12 s to 15 s
  // (its registers stop updating): once at readings it had at rest (0.2 s), which look like a
  // chip at rest and contradict nothing on the chip itself, once at those of 12 s, while it
  // turned. Undetected, the first left the finger 62 deg joint RMS off during the freeze and
  // 52 deg after it (valid on every row; it never came back). Now the hand turning against the
  // frozen chip names it within a second (0.55 s here; the finger is invalid 0.1 s later, the
  // silence timeout) and until the chip reads again, then recovers as after a silence.
  const auto& rec = free_rec();
  const SensorId id = sensor_id(Finger::kIndex, 1);
  for (const double at_s : {0.2, kSilentFrom}) {
    SCOPED_TRACE(at_s);
    const Result r = run(rec, frozen(rec, id, kGyr | kAcc, kSilentFrom, kSilentTo, at_s));
    for (const std::string& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
    EXPECT_TRUE(r.covariances_ok);
    ASSERT_EQ(r.rows.size(), free_clean().rows.size());
    EXPECT_EQ(count_with(r.warnings, "sensor index_medial gyroscope and accelerometer have held"),
              1)
        << ::testing::PrintToString(r.warnings);
    EXPECT_EQ(count_with(r.warnings, "sensor index_medial gyroscope reads again"), 1);
    const Err during = finger_error(rec, r, Finger::kIndex, kSilentFrom, kSilentTo);
    print_error(at_s < kSilentFrom ? "index, frozen at rest readings" : "index, frozen turning",
                during);
    EXPECT_LT(during.rows, 200);  // valid for less than 1 s of the freeze (131 rows here)
    EXPECT_GT(during.invalid, 400);
    expect_everything_recovers(rec, r, kSilentTo);
  }
}

TEST(Faults, AFingerThatLeftTheJointModelIsNamedAndRestarts) {
  // The index medial gyroscope reads 4x its rate from 12 s to 15 s (a chip whose range register
  // was reset to +-500 deg/s while its counts are still read at +-2000): no hold, no silence,
  // a plausible rate; no check of the chip alone sees it. The finger leaves the joint model
  // (interphalangeal abduction and pronation of 40-100 deg). Without the check it stayed there,
  // valid on every row: 65-86 deg joint RMS in the 8 s after the fault, 14 deg 10 s after. Now
  // the finger is named and restarts; from 2 s after the fault it is near the run without it.
  const auto& rec = free_rec();
  const Result& clean = free_clean();
  const SensorId id = sensor_id(Finger::kIndex, 1);
  std::vector<ImuSample> v = rec.samples;
  for (ImuSample& s : v) {
    const double t = t_s(rec, s.t_ns);
    if (s.sensor == id && s.has_gyr && t >= kSilentFrom && t < kSilentTo) s.gyr_rad_s *= 4.0;
  }
  const Result r = run(rec, v);
  for (const std::string& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
  EXPECT_TRUE(r.covariances_ok);
  ASSERT_EQ(r.rows.size(), clean.rows.size());
  EXPECT_GE(count_with(r.warnings, "finger index: joint index_"), 1);
  EXPECT_EQ(count_with(r.warnings, "the filter has diverged"),
            count_with(r.warnings, "finger index: joint index_"));  // no other finger
  EXPECT_EQ(count_with(clean.warnings, "the filter has diverged"), 0);
  const Err late = finger_error(rec, r, Finger::kIndex, kSilentTo + 2.0, 30.0);
  const Err late_clean = finger_error(rec, clean, Finger::kIndex, kSilentTo + 2.0, 30.0);
  print_error("index, from 2 s after", late);
  print_error("index, same window, no fault", late_clean);
  EXPECT_LT(late.joint_rms_deg, late_clean.joint_rms_deg + 1.0);
  EXPECT_LT(late.tip_rms_mm, late_clean.tip_rms_mm + 1.0);
  for (Finger f : {Finger::kThumb, Finger::kMiddle, Finger::kRing, Finger::kLittle})
    EXPECT_EQ(finger_error(rec, r, f, 0.0, 30.0).tip_rms_mm,
              finger_error(rec, clean, f, 0.0, 30.0).tip_rms_mm)
        << finger_name(f);
}

TEST(Faults, SwappedSensorsAreNamedOncePerFinger) {
  // The index and middle medial sensors swapped (their cables, or their names in the glove's
  // configuration), the whole recording: each finger's medial readings come from the other
  // finger's chip. The neighbouring fingers move alike, so nothing diverges and no chip is
  // faulty; before, 15 deg joint RMS off on both fingers without a word. The angles the joint
  // model holds near 0 then read 12-13 deg RMS (at most 4.4 deg per 10 s on every simulated
  // protocol): each finger is named once; the others are not. (On seed 4 the same swap reads
  // 6.5-6.9 deg, below the 8 deg threshold, and is not named: docs/estimator.md.)
  const sim::SimRecording rec = simulate("free", 30.0, 2);
  const SensorId a = sensor_id(Finger::kIndex, 1), b = sensor_id(Finger::kMiddle, 1);
  std::vector<ImuSample> v = rec.samples;
  for (ImuSample& s : v) s.sensor = s.sensor == a ? b : (s.sensor == b ? a : s.sensor);
  const Result r = run(rec, v);
  for (const std::string& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
  EXPECT_EQ(count_with(r.warnings, "finger index: the angles the joint model holds near 0"), 1);
  EXPECT_EQ(count_with(r.warnings, "finger middle: the angles the joint model holds near 0"), 1);
  EXPECT_EQ(count_with(r.warnings, "the angles the joint model holds near 0"), 2);
  EXPECT_EQ(count_with(run(rec, rec.samples).warnings, "the angles the joint model holds near 0"),
            0);
}

TEST(Faults, AFingerWhoseSensorsNeverShareAnInstantIsNamed) {
  // The index medial rows 1 us later than the others': every sensor delivers, but the index's
  // four never at one instant, so the index is not estimated. Before, that was without a word
  // (exit 0, index_valid 0 on every row); now one warning names the finger and its sensors.
  const auto& rec = free_rec();
  const SensorId id = sensor_id(Finger::kIndex, 1);
  std::vector<ImuSample> samples = rec.samples;
  for (ImuSample& s : samples)
    if (s.sensor == id) s.t_ns += 1000;
  std::stable_sort(samples.begin(), samples.end(),
                   [](const ImuSample& a, const ImuSample& b) { return a.t_ns < b.t_ns; });
  const Result r = run(rec, samples);
  ASSERT_EQ(r.warnings.size(), 1u) << ::testing::PrintToString(r.warnings);
  EXPECT_NE(r.warnings[0].find("finger index not estimated for 2.0"), std::string::npos)
      << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("(hand, index_proximal, index_medial, index_distal) deliver"),
            std::string::npos)
      << r.warnings[0];
  EXPECT_EQ(finger_error(rec, r, Finger::kIndex, 0.0, 30.0).rows, 0);
  EXPECT_GT(finger_error(rec, r, Finger::kMiddle, 0.0, 30.0).rows, 5000);
}

TEST(Faults, TimestampsInMicrosecondsAreNamed) {
  // The recording's times divided by 1000 (µs written where SPEC §2 has ns): one warning.
  const auto& rec = free_rec();
  std::vector<ImuSample> samples(rec.samples.begin(), rec.samples.begin() + 20000);
  for (ImuSample& s : samples) s.t_ns /= 1000;
  const Result r = run(rec, samples);
  EXPECT_EQ(count_with(r.warnings, "expected timestamp_ns in nanoseconds"), 1)
      << ::testing::PrintToString(r.warnings);
  EXPECT_EQ(count_with(free_clean().warnings, "expected timestamp_ns in nanoseconds"), 0);
}

TEST(Faults, FingertipSensorSilentMidRunRecoversWithinTwoSeconds) {
  const auto& rec = free_rec();
  const Result& clean = free_clean();
  const SensorId tip = sensor_id(Finger::kIndex, 2);
  const Result r = run(rec, without(rec, [&](const ImuSample& s, double t) {
                         return s.sensor == tip && t >= kSilentFrom && t < kSilentTo;
                       }));
  ASSERT_TRUE(clean.covariances_ok);
  EXPECT_TRUE(r.covariances_ok);
  // The rows: one per hand gyroscope sample, as without the fault.
  ASSERT_EQ(r.rows.size(), clean.rows.size());
  // Named in one warning when it goes silent and one when it returns.
  EXPECT_EQ(count_with(r.warnings, "sensor index_distal silent"), 1);
  EXPECT_EQ(count_with(r.warnings, "sensor index_distal back"), 1);
  EXPECT_EQ(r.warnings.size(), 2u) << ::testing::PrintToString(r.warnings);

  // The other fingers and the hand: bitwise the same as the undisturbed run (the filters are
  // independent).
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const auto& a = r.rows[i];
    const auto& b = clean.rows[i];
    ASSERT_EQ(a.t_ns, b.t_ns);
    ASSERT_EQ(a.q_G_H.coeffs(), b.q_G_H.coeffs()) << "row " << i;
    for (Finger f : kAllFingers) {
      if (f == Finger::kIndex) continue;
      const int k = static_cast<int>(f);
      ASSERT_EQ(a.fingers[k].valid, b.fingers[k].valid);
      ASSERT_EQ(a.fingers[k].tip_mm, b.fingers[k].tip_mm) << finger_name(f) << " row " << i;
    }
  }
  // The index: valid until the timeout, invalid through the silence (empty cells), valid again
  // from the first instant with all four sensors (<= 10 ms after the return).
  const Err before = finger_error(rec, r, Finger::kIndex, 0.0, kSilentFrom + 0.09);
  const Err during = finger_error(rec, r, Finger::kIndex, kSilentFrom + 0.11, kSilentTo);
  const Err back = finger_error(rec, r, Finger::kIndex, kSilentTo + 0.01, kSilentTo + 2.0);
  EXPECT_EQ(before.invalid, 0);
  EXPECT_EQ(during.rows, 0);
  EXPECT_GT(during.invalid, 500);
  EXPECT_EQ(back.invalid, 0);
  HandEstimator est(rec.truth, EstimatorParams{});
  std::vector<double> v(est.columns().size());
  const auto& cols = est.columns();
  const auto c_valid = std::find(cols.begin(), cols.end(), "index_valid") - cols.begin();
  const auto c_tip = std::find(cols.begin(), cols.end(), "index_tip_x_mm") - cols.begin();
  for (const auto& row : r.rows) {
    est.values(row, v.data());
    if (!row.fingers[static_cast<int>(Finger::kIndex)].valid) {
      EXPECT_EQ(v[c_valid], 0.0);
      EXPECT_TRUE(std::isnan(v[c_tip]));
    }
  }
  // Accuracy within 2 s of the return: joint angles from 2 s after the return to the end, against
  // the same window of the undisturbed run.
  const Err late = finger_error(rec, r, Finger::kIndex, kSilentTo + 2.0, 30.0);
  const Err late_clean = finger_error(rec, clean, Finger::kIndex, kSilentTo + 2.0, 30.0);
  const Err first_2s = finger_error(rec, r, Finger::kIndex, kSilentTo, kSilentTo + 2.0);
  std::printf("index_distal silent %.0f-%.0f s (free, 30 s, seed 4):\n", kSilentFrom, kSilentTo);
  print_error("index, the 2 s after the return", first_2s);
  print_error("index, from 2 s after the return", late);
  print_error("index, same window, no fault", late_clean);
  EXPECT_LT(late.joint_rms_deg, 3.0);
  EXPECT_LT(late.joint_rms_deg, late_clean.joint_rms_deg + 1.0);
  EXPECT_LT(late.tip_rms_mm, late_clean.tip_rms_mm + 2.0);
}

TEST(Faults, SplitAndResumeInTheMiddleOfASilenceEqualsOneRun) {
  // state() / set_state() carry the fault bookkeeping too (last sample times, silent flags, the
  // biases kept for the re-initialisation).
  const auto& rec = free_rec();
  const SensorId tip = sensor_id(Finger::kMiddle, 2);
  const auto samples = without(rec, [&](const ImuSample& s, double t) {
    return (s.sensor == tip && t >= kSilentFrom && t < kSilentTo) ||
           (s.sensor == kHandSensor && t >= 20.0 && t < 21.0);
  });
  const Result one = run(rec, samples);
  ASSERT_EQ(count_with(one.warnings, "silent"), 2);
  std::vector<std::string> warnings;
  g_warnings = &warnings;
  io::set_warning_sink(&collect_warning);
  std::vector<HandEstimate> rows;
  HandEstimate e;
  HandEstimatorState mid;
  {
    HandEstimator a(rec.truth, EstimatorParams{}, RecordingInfo{rec.meta.gyr_range_dps});
    std::size_t i = 0;
    for (; i < samples.size() && t_s(rec, samples[i].t_ns) < 13.5; ++i) {
      a.push(samples[i]);
      while (a.pop(&e)) rows.push_back(e);
    }
    mid = a.state();
    HandEstimator b(rec.truth, EstimatorParams{}, RecordingInfo{rec.meta.gyr_range_dps});
    b.set_state(mid);
    for (; i < samples.size(); ++i) {
      b.push(samples[i]);
      while (b.pop(&e)) rows.push_back(e);
    }
    b.finish();
    while (b.pop(&e)) rows.push_back(e);
    EXPECT_EQ(b.finger_restarts(), 6);  // middle once, then all five for the hand
    EXPECT_EQ(b.hand_restarts(), 1);
  }
  io::set_warning_sink(nullptr);
  EXPECT_EQ(warnings, one.warnings);
  ASSERT_EQ(rows.size(), one.rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].t_ns, one.rows[i].t_ns);
    ASSERT_EQ(rows[i].q_G_H.coeffs(), one.rows[i].q_G_H.coeffs()) << i;
    for (int k = 0; k < kNumFingers; ++k) {
      ASSERT_EQ(rows[i].fingers[k].valid, one.rows[i].fingers[k].valid) << i;
      ASSERT_EQ(rows[i].fingers[k].tip_mm, one.rows[i].fingers[k].tip_mm) << i;
    }
  }
}

TEST(Faults, SilenceShorterThanTheTimeoutChangesNothingButTheFinger) {
  const auto& rec = free_rec();
  const SensorId mid = sensor_id(Finger::kRing, 1);
  const Result r = run(rec, without(rec, [&](const ImuSample& s, double t) {
                         return s.sensor == mid && t >= 10.0 && t < 10.05;
                       }));
  EXPECT_TRUE(r.warnings.empty()) << ::testing::PrintToString(r.warnings);
  const Err e = finger_error(rec, r, Finger::kRing, 0.0, 30.0);
  EXPECT_EQ(e.invalid, 0);  // held rates bridge it, the finger stays valid
  const Err c = finger_error(rec, free_clean(), Finger::kRing, 0.0, 30.0);
  EXPECT_LT(e.joint_rms_deg, c.joint_rms_deg + 0.5);
}

TEST(Faults, HandImuSilentStopsTheRowsAndEverythingRecovers) {
  const auto& rec = free_rec();
  const Result r = run(rec, without(rec, [&](const ImuSample& s, double t) {
                         return s.sensor == kHandSensor && t >= kSilentFrom && t < kSilentTo;
                       }));
  EXPECT_TRUE(r.covariances_ok);
  EXPECT_EQ(count_with(r.warnings, "sensor hand silent"), 1);
  EXPECT_EQ(count_with(r.warnings, "sensor hand back"), 1);
  // No rows while the hand IMU is silent (one row per hand gyroscope sample).
  for (const auto& row : r.rows) {
    const double t = t_s(rec, row.t_ns);
    EXPECT_FALSE(t >= kSilentFrom && t < kSilentTo) << t;
  }
  std::printf("hand IMU silent %.0f-%.0f s (free, 30 s, seed 4):\n", kSilentFrom, kSilentTo);
  expect_everything_recovers(rec, r, kSilentTo);
}

class Gap : public ::testing::TestWithParam<double> {};

TEST_P(Gap, OfAllSensorsIsNamedAndBridgedByARestart) {
  const double len = GetParam();
  const auto& rec = free_rec();
  const Result r = run(rec, without(rec, [&](const ImuSample&, double t) {
                         return t >= kSilentFrom && t < kSilentFrom + len;
                       }));
  EXPECT_TRUE(r.covariances_ok);
  ASSERT_EQ(r.warnings.size(), 1u) << ::testing::PrintToString(r.warnings);
  EXPECT_THAT(r.warnings[0], HasSubstr("no samples from any sensor"));
  // The gap named: from the last sample before to the first after (len + up to two periods).
  const auto at = r.warnings[0].find("a gap of ");
  ASSERT_NE(at, std::string::npos);
  const double named = std::stod(r.warnings[0].substr(at + 9));
  EXPECT_GE(named, len);
  EXPECT_LE(named, len + 0.011);
  const double back_s = kSilentFrom + len;
  std::printf("gap of all sensors %.1f s at %.0f s (free, 30 s, seed 4):\n", len, kSilentFrom);
  for (const auto& row : r.rows) {
    // Finite everywhere a value is given.
    ASSERT_TRUE(row.q_G_H.coeffs().allFinite());
    for (const auto& fe : row.fingers) ASSERT_TRUE(fe.tip_mm.allFinite());
  }
  expect_everything_recovers(rec, r, back_s);
}

INSTANTIATE_TEST_SUITE_P(HalfAndFiveSeconds, Gap, ::testing::Values(0.5, 5.0));

TEST(Faults, ManyGapsAreListedUpToTwentyThenCounted) {
  // 40 gaps of all sensors, 0.2 s each every 0.5 s: a line per gap would flood the log; the
  // first 20 are listed (the 20th says the rest are not), the filters restart after each.
  const auto& rec = free_rec();
  const Result r = run(rec, without(rec, [&](const ImuSample&, double t) {
                         return t >= 5.0 && t < 25.0 && std::fmod(t - 5.0, 0.5) < 0.2;
                       }));
  EXPECT_TRUE(r.covariances_ok);
  ASSERT_EQ(r.warnings.size(), 20u);
  EXPECT_THAT(r.warnings[0], HasSubstr("no samples from any sensor"));
  EXPECT_THAT(r.warnings[19], HasSubstr("further gaps and silences of this run are not listed"));
  EXPECT_THAT(r.warnings[18], ::testing::Not(HasSubstr("further gaps")));
}

TEST(Faults, MagneticDisturbanceIsFlaggedAndCostsLittle) {
  // The simulator's ferromagnetic object near the hand for a while (same seed, same subject).
  const sim::SimRecording clean_rec = simulate("flexion", 40.0, 2);
  const sim::SimRecording dist_rec = simulate("flexion", 40.0, 2, true);
  const Result clean = run(clean_rec, clean_rec.samples);
  const Result dist = run(dist_rec, dist_rec.samples);
  EXPECT_TRUE(dist.covariances_ok);
  int hand_flagged = 0, finger_flagged = 0;
  for (const auto& row : dist.rows) {
    hand_flagged += row.hand_mag_rejected;
    for (const auto& fe : row.fingers) finger_flagged += fe.mag_rejected;
  }
  int clean_flagged = 0;
  for (const auto& row : clean.rows) clean_flagged += row.hand_mag_rejected;
  std::printf(
      "magnetic disturbance (flexion, 40 s, seed 2): hand rejected %d rows (clean %d), "
      "finger pairs rejected %d\n",
      hand_flagged, clean_flagged, finger_flagged);
  EXPECT_GT(hand_flagged + finger_flagged, 100);
  for (Finger f : kAllFingers) {
    const Err d = finger_error(dist_rec, dist, f, 0.0, 40.0);
    const Err c = finger_error(clean_rec, clean, f, 0.0, 40.0);
    print_error((std::string(finger_name(f)) + ", disturbed").c_str(), d);
    print_error((std::string(finger_name(f)) + ", undisturbed").c_str(), c);
    EXPECT_LT(d.tip_rms_mm, c.tip_rms_mm + 1.5) << finger_name(f);
  }
  const double hd = hand_worst_deg(dist_rec, dist, 2.0, 40.0);
  const double hc = hand_worst_deg(clean_rec, clean, 2.0, 40.0);
  std::printf("  hand worst orientation error: disturbed %.2f deg, undisturbed %.2f deg\n", hd, hc);
  EXPECT_LT(hd, hc + 5.0);
}

TEST(Faults, SensorTimeoutIsATunableValidatedLikeTheOthers) {
  EstimatorParams p;
  std::string yaml = estimator_params_to_yaml(p);
  EXPECT_THAT(yaml, HasSubstr("sensor_timeout_s: 0.1"));
  const std::string key = "sensor_timeout_s: 0.10000000000000001";
  ASSERT_NE(yaml.find(key), std::string::npos) << yaml;
  for (const char* bad : {"0", "-1"}) {
    std::string y = yaml;
    y.replace(y.find(key), key.size(), std::string("sensor_timeout_s: ") + bad);
    try {
      parse_estimator_params(y, "est.yaml");
      ADD_FAILURE() << bad << " accepted";
    } catch (const io::InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("sensor_timeout_s"));
      EXPECT_THAT(e.what(), HasSubstr("must be > 0"));
    }
  }
  p.sensor_timeout_s = 0.0;
  EXPECT_THROW(HandEstimator(free_rec().truth, p), std::invalid_argument);
}

// After minutes of motion without a rest, the first rest must not turn what the aiding velocity
// kept of the motion into a tilt correction (it did: a jump of 23 deg at the end of a 5-minute
// `free` recording, 47 deg after 60 minutes; bench/estimator/long_run). The hand alone is
// simulated (the fingers play no part in the hand filter). The model is the one `handkin fit`
// writes, without the chips' scale/misalignment matrices (the case the jump was found in; with
// them the motion's error is 3.0 deg and the same transient at the rest's start 6.7 deg,
// docs/hand_filter.md).
TEST(Faults, FirstRestAfterMinutesOfMotionKeepsTheHandOrientation) {
  sim::SimOptions o;
  o.protocol = "free";
  o.seed = 1;
  o.duration_s = 300.0;
  o.fingers = 0;
  sim::SimRecording rec = sim::simulate(o);
  for (auto& [s, in] : rec.truth.intrinsics) {
    in.gyr_scale_misalignment.reset();
    in.acc_scale_misalignment.reset();
  }
  const Result r = run(rec, rec.samples);
  ASSERT_TRUE(r.covariances_ok);
  const double before = hand_worst_deg(rec, r, 280.0, 296.0);
  const double at_rest = hand_worst_deg(rec, r, 296.0, 300.0);
  std::printf("hand worst error: 280-296 s %.2f deg, 296-300 s (first rest) %.2f deg\n", before,
              at_rest);
  EXPECT_LT(before, 10.0);
  // No jump at the rest: the rest's bias update once turned rate noise into heading steps
  // through the orientation-bias correlation of the motion before (7.7 deg against 5.9).
  EXPECT_LT(at_rest, before + 0.5);
}

}  // namespace
}  // namespace handkin
