// Rest detection and the recordings without labelled phases (calib/data.h, steps.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "handkin/calib/calibration.h"
#include "handkin/calib/data.h"
#include "handkin/calib/steps.h"
#include "handkin/io/errors.h"
#include "handkin/model/names.h"
#include "handkin/model/rotation.h"
#include "handkin/sim/simulator.h"
#include "simulated.h"

namespace handkin::calib {
namespace {

/// Hand and index-proximal samples at 100 Hz: at rest (acc along x, |acc| = g + offset of the
/// finger chip) for rest_s, then a turn about z at 1 rad/s for 2 s. spike_at_s >= 0 puts one
/// gyroscope sample of 0.5 rad/s into the rest at that time.
std::vector<ImuSample> rest_then_turn(double rest_s, double finger_acc_offset, double spike_at_s) {
  std::vector<ImuSample> out;
  const double dt = 0.01;
  const int n_rest = static_cast<int>(std::lround(rest_s / dt)), n = n_rest + 200;
  const int spike = spike_at_s >= 0.0 ? static_cast<int>(std::lround(spike_at_s / dt)) : -1;
  for (int i = 0; i < n; ++i) {
    for (SensorId s : {kHandSensor, sensor_id(Finger::kIndex, 0)}) {
      ImuSample m;
      m.t_ns = static_cast<std::int64_t>(i) * 10'000'000;
      m.sensor = s;
      m.has_gyr = m.has_acc = true;
      const double g = 9.81 + (s == kHandSensor ? 0.0 : finger_acc_offset);
      if (i < n_rest) {
        m.acc_m_s2 = Vec3d(g, 0.0, 0.0);
        if (i == spike) m.gyr_rad_s = Vec3d(0.0, 0.5, 0.0);
      } else {
        const double a = (i - n_rest) * dt;  // 1 rad/s about z: gravity turns in the IMU
        m.gyr_rad_s = Vec3d(0.0, 0.0, 1.0);
        m.acc_m_s2 = Vec3d(g * std::cos(a), -g * std::sin(a), 0.0);
      }
      out.push_back(m);
    }
  }
  return out;
}

/// The hand and the distal IMU of every long finger at 100 Hz: 3 s at rest, then motion_s of the
/// hand turning about z at hand_rad_s, the first n_flexing fingers' distal IMUs turning faster by
/// 3 |sin(pi t)| rad/s (a flexion and an extension per second, as the calibration's flex phase).
std::vector<ImuSample> hand_and_fingers(double motion_s, double hand_rad_s, int n_flexing) {
  std::vector<ImuSample> out;
  const double dt = 0.01;
  const int n_rest = 300, n = n_rest + static_cast<int>(std::lround(motion_s / dt));
  std::vector<SensorId> ids{kHandSensor};
  for (Finger f : {Finger::kIndex, Finger::kMiddle, Finger::kRing, Finger::kLittle})
    ids.push_back(sensor_id(f, 2));
  std::vector<double> angle(ids.size(), 0.0);  // each IMU's turn about z: gravity turns with it
  for (int i = 0; i < n; ++i) {
    const double t = (i - n_rest) * dt;
    for (std::size_t j = 0; j < ids.size(); ++j) {
      ImuSample m;
      m.t_ns = static_cast<std::int64_t>(i) * 10'000'000;
      m.sensor = ids[j];
      m.has_gyr = m.has_acc = true;
      m.acc_m_s2 = Vec3d(9.81 * std::cos(angle[j]), -9.81 * std::sin(angle[j]), 0.0);
      if (i >= n_rest) {
        const bool flexing = j > 0 && static_cast<int>(j) <= n_flexing;
        const double extra = flexing ? 3.0 * std::abs(std::sin(kPi * t)) : 0.0;
        m.gyr_rad_s = Vec3d(0.0, 0.0, hand_rad_s + extra);
      }
      angle[j] += m.gyr_rad_s.z() * dt;
      out.push_back(m);
    }
  }
  return out;
}

double span_seconds(const std::vector<PhaseSpan>& spans, double dt) {
  double s = 0.0;
  for (const PhaseSpan& p : spans) s += static_cast<double>(p.end - p.begin) * dt;
  return s;
}

/// The simulated calibration of `seed`, and the same without any phase.
testing::SimulatedCalibration calibration(int seed) {
  return testing::simulated_calibration(seed, [](const io::Phase&) { return true; });
}

std::size_t flat_samples(const CalibRecording& r) {
  std::size_t n = 0;
  for (const PhaseSpan& p : r.spans("flat")) n += p.end - p.begin;
  return n;
}

/// The hand IMU alone: gyroscope at 200 Hz with rate w(t), accelerometer (g along x) at 100 Hz
/// on every other gyroscope instant; the odd gyroscope instants moved by jitter_s(i).
template <typename Rate, typename Jitter>
std::vector<ImuSample> hand_gyroscope(double duration_s, Rate w, Jitter jitter_s) {
  std::vector<ImuSample> out;
  const int n = static_cast<int>(std::lround(duration_s * 200.0));
  for (int i = 0; i < n; ++i) {
    ImuSample m;
    const double t = i * 0.005 + (i % 2 == 1 ? jitter_s(i) : 0.0);
    m.t_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    m.sensor = kHandSensor;
    m.has_gyr = true;
    m.gyr_rad_s = w(static_cast<double>(m.t_ns) * 1e-9, i);
    if (i % 2 == 0) {
      // A live chip's accelerometer is never bit-constant (one held while the gyroscope turns
      // the chip is taken for stuck, data.cpp): a little deterministic "noise".
      m.has_acc = true;
      m.acc_m_s2 = Vec3d(9.81 + 0.01 * std::sin(1.3 * i), 0.0, 0.0);
    }
    out.push_back(m);
  }
  return out;
}

TEST(AngularAcceleration, TheCubicFilterIsExactForACubicAndFollowsTheTimestamps) {
  // A rate that is a cubic in time on each axis, sampled at jittered instants: the fitted
  // cubic's derivative is the rate's derivative at every grid point whose window is whole.
  const auto w = [](double t, int) {
    return Vec3d(0.3 + 2.0 * t - 1.5 * t * t + 0.4 * t * t * t, -1.0 + 0.5 * t * t * t,
                 4.0 * t - 3.0 * t * t);
  };
  const auto dw = [](double t) {
    return Vec3d(2.0 - 3.0 * t + 1.2 * t * t, 1.5 * t * t, 4.0 - 6.0 * t);
  };
  const auto jitter = [](int i) { return 1e-4 * std::sin(0.7 * i); };
  io::RecordingMeta meta;
  const CalibRecording r = make_recording(meta, hand_gyroscope(3.0, w, jitter), "cubic");
  const SensorSeries& s = r.sensors[kHandSensor];
  ASSERT_EQ(s.dgyr_rad_s2.size(), r.size);
  double worst = 0.0;
  for (std::size_t n = 4; n + 4 < r.size; ++n)
    worst = std::max(worst, (s.dgyr_rad_s2[n] - dw(r.t0_s + n * r.dt_s)).norm());
  EXPECT_LT(worst, 1e-6);
  // The central difference (half window 1) is not exact for it where the jittered neighbours
  // are not symmetric about the grid point.
  DataOptions central;
  central.angular_acc_half_window = 1;
  const CalibRecording c = make_recording(meta, hand_gyroscope(3.0, w, jitter), "cubic", central);
  double central_worst = 0.0;
  for (std::size_t n = 4; n + 4 < c.size; ++n)
    central_worst = std::max(
        central_worst, (c.sensors[kHandSensor].dgyr_rad_s2[n] - dw(c.t0_s + n * c.dt_s)).norm());
  EXPECT_GT(central_worst, 1e-3);
}

TEST(AngularAcceleration, TheCubicFilterHasLessThanHalfTheCentralDifferencesNoise) {
  // White noise of sd sigma on a constant rate: on a uniform grid the half-window-4 cubic
  // filter's sd is 0.338 sigma / dt, the central difference's 0.707 sigma / dt (ratio 0.478).
  const double sigma = 0.01;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss(0.0, sigma);
  std::vector<Vec3d> noise(4000);
  for (Vec3d& v : noise) v = Vec3d(gauss(rng), gauss(rng), gauss(rng));
  const auto w = [&](double, int i) { return Vec3d(Vec3d(0.5, 0.0, -0.2) + noise[i]); };
  const auto no_jitter = [](int) { return 0.0; };
  io::RecordingMeta meta;
  auto sd = [&](const DataOptions& o) {
    const CalibRecording r = make_recording(meta, hand_gyroscope(20.0, w, no_jitter), "noise", o);
    double ss = 0.0;
    std::size_t count = 0;
    for (std::size_t n = 4; n + 4 < r.size; ++n, count += 3)
      ss += r.sensors[kHandSensor].dgyr_rad_s2[n].squaredNorm();
    return std::sqrt(ss / static_cast<double>(count));
  };
  DataOptions central;
  central.angular_acc_half_window = 1;
  const double sd_cubic = sd(DataOptions{}), sd_central = sd(central);
  EXPECT_NEAR(sd_central, 0.707 * sigma / 0.005, 0.05 * 0.707 * sigma / 0.005);
  EXPECT_NEAR(sd_cubic / sd_central, 0.478, 0.05);
}

TEST(RestDetection, AChipWhoseRestIsOffGravityStillRests) {
  // A chip's bias and scale put |acc| at rest 0.7 m/s² off g: still a rest (the flat pose).
  io::RecordingMeta meta;
  meta.protocol = "calibration";
  const CalibRecording r = make_recording(meta, rest_then_turn(3.0, 0.7, -1.0), "offset");
  EXPECT_GE(flat_samples(r), 250u);
  // The turn is no rest, whatever the chip.
  for (const PhaseSpan& p : r.spans("flat")) EXPECT_LE(p.end, 300u);
  // Far from g (a hand that accelerates for seconds, or a broken chip) is no rest.
  const CalibRecording far = make_recording(meta, rest_then_turn(3.0, 2.0, -1.0), "far");
  EXPECT_EQ(flat_samples(far), 0u);
}

TEST(RestDetection, OneSpikeDoesNotSplitARest) {
  // A 3 s rest with one 10 ms gyroscope spike in its middle: one flat pose of nearly 3 s, not
  // two halves shorter than min_flat_s (2 s).
  io::RecordingMeta meta;
  meta.protocol = "calibration";
  const CalibRecording r = make_recording(meta, rest_then_turn(3.0, 0.0, 1.5), "spike");
  ASSERT_EQ(r.spans("flat").size(), 1u);
  EXPECT_GE(flat_samples(r), 250u);
  // A lapse longer than max_rest_gap_s does split it.
  DataOptions o;
  o.max_rest_gap_s = 0.0;
  const CalibRecording split = make_recording(meta, rest_then_turn(3.0, 0.0, 1.5), "split", o);
  EXPECT_EQ(flat_samples(split), 0u);
}

TEST(RestDetection, ALaterRestInTheFlatPoseIsAFlatPoseAgain) {
  // 3 s flat, a quarter turn about z and back, 3 s at rest: flat again (the strapdown of the
  // motion before it may start there). A quarter turn without the way back: a rest, not flat.
  const auto samples = [](bool back) {
    std::vector<ImuSample> out;
    const double dt = 0.01, w = 0.5 * kPi / 2.0;  // 90° in 2 s
    double a = 0.0;
    for (int i = 0; i < 1000; ++i) {
      const double t = i * dt;
      double rate = 0.0;
      if (t >= 3.0 && t < 5.0) rate = w;
      if (back && t >= 5.0 && t < 7.0) rate = -w;
      for (SensorId s : {kHandSensor, sensor_id(Finger::kIndex, 0)}) {
        ImuSample m;
        m.t_ns = static_cast<std::int64_t>(i) * 10'000'000;
        m.sensor = s;
        m.has_gyr = m.has_acc = true;
        m.gyr_rad_s = Vec3d(0.0, 0.0, rate);  // about z: gravity turns in the IMU
        m.acc_m_s2 = Vec3d(9.81 * std::cos(a), -9.81 * std::sin(a), 0.0);
        out.push_back(m);
      }
      a += rate * dt;
    }
    return out;
  };
  io::RecordingMeta meta;
  meta.protocol = "calibration";
  EXPECT_EQ(make_recording(meta, samples(true), "back").spans("flat").size(), 2u);
  const CalibRecording turned = make_recording(meta, samples(false), "turned");
  EXPECT_EQ(turned.spans("flat").size(), 1u);
  EXPECT_EQ(turned.spans("rest").size(), 1u);
  DataOptions first_only;
  first_only.flat_match_deg = 0.0;
  EXPECT_EQ(make_recording(meta, samples(true), "back", first_only).spans("flat").size(), 1u);
}

std::vector<std::string>* g_warnings = nullptr;
void collect_warning(const std::string& m) { g_warnings->push_back(m); }

/// make_recording of the samples, with the warnings it gave.
CalibRecording recording_warning(const sim::SimRecording& r, const std::vector<ImuSample>& samples,
                                 std::vector<std::string>* warnings) {
  g_warnings = warnings;
  io::set_warning_sink(&collect_warning);
  CalibRecording rec;
  try {
    rec = make_recording(r.meta, samples, "faulty");
  } catch (...) {
    io::set_warning_sink(nullptr);
    throw;
  }
  io::set_warning_sink(nullptr);
  return rec;
}

/// The simulated calibration of subject 3 with the fingers of `fingers` (bit i = finger i).
sim::SimRecording seed3_calibration(unsigned fingers) {
  sim::SimOptions so;
  so.seed = 3;
  so.fingers = fingers;
  return sim::simulate(so);
}

TEST(FaultySensors, AChipFrozenWholeIsLeftOutWhenTheChipsNextToItTurn) {
  // The index medial chip's gyroscope and accelerometer hold the readings they had at rest at
  // 0.5 s (its registers stop updating): nothing on the chip contradicts them. Frozen from 10 s
  // to 13 s (the flex phase: the hand still on the table, the index proximal and distal turning)
  // it is left out and named; before, the fit turned its segment frame 179 deg and called it
  // "identified, sd 0.44 deg". Frozen from 1 s to 4 s, in the flat pose, where it is at rest
  // anyway, nothing is said.
  const sim::SimRecording r = seed3_calibration(0b00110);
  const SensorId id = sensor_id(Finger::kIndex, 1);
  auto frozen = [&](std::int64_t from_ns, std::int64_t to_ns) {
    std::optional<Vec3d> g, a;
    for (const ImuSample& s : r.samples)
      if (s.sensor == id && s.t_ns - r.samples.front().t_ns >= 500'000'000) {
        if (s.has_gyr && !g) g = s.gyr_rad_s;
        if (s.has_acc && !a) a = s.acc_m_s2;
        if (g && a) break;
      }
    std::vector<ImuSample> out = r.samples;
    for (ImuSample& s : out) {
      const std::int64_t dt = s.t_ns - r.samples.front().t_ns;
      if (s.sensor != id || dt < from_ns || dt >= to_ns) continue;
      if (s.has_gyr) s.gyr_rad_s = *g;
      if (s.has_acc) s.acc_m_s2 = *a;
    }
    return out;
  };
  std::vector<std::string> warnings;
  const CalibRecording rec =
      recording_warning(r, frozen(10'000'000'000, 13'000'000'000), &warnings);
  for (const std::string& w : warnings) std::printf("%s\n", w.c_str());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("'index_medial': gyroscope and accelerometer hold one value each "
                             "for 3 s from 10 s"),
            std::string::npos)
      << warnings[0];
  EXPECT_NE(warnings[0].find("left out of the fit"), std::string::npos);
  EXPECT_FALSE(rec.has_sensor(id));
  warnings.clear();
  const CalibRecording at_rest =
      recording_warning(r, frozen(1'000'000'000, 4'000'000'000), &warnings);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  EXPECT_TRUE(at_rest.has_sensor(id));
}

TEST(FaultySensors, AStuckGyroscopeOrADeadAccelerometerIsLeftOutAndNamed) {
  // A calibration of the index and middle fingers. The index medial gyroscope freezes at 20 s
  // (an I2C read that keeps returning the last value), the middle distal accelerometer reads
  // zeros (a broken wire), the index distal magnetometer freezes, and more below. Before, the fit
  // used them: a confidently wrong axis, and "no flat phase" for the dead accelerometer.
  const sim::SimRecording r = seed3_calibration(0b00110);
  const SensorId gyr_id = sensor_id(Finger::kIndex, 1), acc_id = sensor_id(Finger::kMiddle, 2),
                 mag_id = sensor_id(Finger::kIndex, 2), held_acc_id = sensor_id(Finger::kIndex, 0),
                 short_id = sensor_id(Finger::kMiddle, 0);
  std::vector<ImuSample> samples = r.samples;
  std::optional<Vec3d> frozen, frozen_mag, frozen_acc, frozen_short;
  for (ImuSample& s : samples) {
    const std::int64_t dt = s.t_ns - r.samples.front().t_ns;
    const bool late = dt >= 20'000'000'000;
    if (s.sensor == gyr_id && s.has_gyr && late) {
      if (!frozen) frozen = s.gyr_rad_s;
      s.gyr_rad_s = *frozen;
    }
    // A non-zero accelerometer reading held from 20 s; a gyroscope held for 0.9 s of the flex
    // phase (10-10.9 s: before, its segment frames came out 178 deg off, "identified").
    if (s.sensor == held_acc_id && s.has_acc && late) {
      if (!frozen_acc) frozen_acc = s.acc_m_s2;
      s.acc_m_s2 = *frozen_acc;
    }
    if (s.sensor == short_id && s.has_gyr && dt >= 10'000'000'000 && dt < 10'900'000'000) {
      if (!frozen_short) frozen_short = s.gyr_rad_s;
      s.gyr_rad_s = *frozen_short;
    }
    if (s.sensor == acc_id && s.has_acc) s.acc_m_s2.setZero();
    if (s.sensor == mag_id && s.has_mag && late) {
      if (!frozen_mag) frozen_mag = s.mag_ut;
      s.mag_ut = *frozen_mag;
    }
  }
  std::vector<std::string> warnings;
  const CalibRecording rec = recording_warning(r, samples, &warnings);
  for (const std::string& w : warnings) std::printf("%s\n", w.c_str());
  ASSERT_EQ(warnings.size(), 5u);
  auto warned = [&](const std::string& a, const std::string& b) {
    return std::any_of(warnings.begin(), warnings.end(), [&](const std::string& w) {
      return w.find(a) != std::string::npos && w.find(b) != std::string::npos;
    });
  };
  EXPECT_TRUE(warned("'index_medial': gyroscope holds one value", "from 20 s")) << warnings[0];
  EXPECT_TRUE(warned("'middle_distal': accelerometer reads no gravity", "left out of the fit"));
  EXPECT_TRUE(warned("'index_distal': magnetometer holds one value", "magnetometer is left out"));
  EXPECT_TRUE(
      warned("'index_proximal': accelerometer holds one value", "gyroscope turns the chip"));
  EXPECT_TRUE(warned("'middle_proximal': gyroscope holds one value", "for 0.9 s from 10 s"));
  EXPECT_FALSE(rec.has_sensor(gyr_id));
  EXPECT_FALSE(rec.has_sensor(acc_id));
  EXPECT_TRUE(rec.has_sensor(mag_id));
  EXPECT_TRUE(rec.sensors[mag_id].mag_ut.empty());
  EXPECT_FALSE(rec.has_sensor(held_acc_id));
  EXPECT_FALSE(rec.has_sensor(short_id));
  for (SensorId s : {kHandSensor, sensor_id(Finger::kMiddle, 1)})
    EXPECT_TRUE(rec.has_sensor(s)) << sensor_name(s);
  // The same recording untouched: no warning.
  warnings.clear();
  recording_warning(r, r.samples, &warnings);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  // A stuck hand gyroscope: no finger can be fitted, an input error.
  std::vector<ImuSample> hand_stuck = r.samples;
  for (ImuSample& s : hand_stuck)
    if (s.sensor == kHandSensor && s.has_gyr) s.gyr_rad_s.setZero();
  warnings.clear();
  EXPECT_THROW(recording_warning(r, hand_stuck, &warnings), io::InputError);
}

TEST(FaultySensors, ASensorThatStopsEarlyIsNamedAndDoesNotCutTheOthersShort) {
  // The grid spans the time every sensor covers. The index distal sensor stops at 20 s of 51 s:
  // left out, so the others keep their whole recording (before, every sensor was cut to 20 s
  // without a word). The middle distal sensor stops at 45 s: the grid ends there, and a warning
  // says so.
  const sim::SimRecording r = seed3_calibration(0b00110);
  const std::int64_t t0 = r.samples.front().t_ns;
  const SensorId early = sensor_id(Finger::kIndex, 2), late = sensor_id(Finger::kMiddle, 2);
  std::vector<ImuSample> samples;
  for (const ImuSample& s : r.samples) {
    const double t = 1e-9 * static_cast<double>(s.t_ns - t0);
    if ((s.sensor == early && t >= 20.0) || (s.sensor == late && t >= 45.0)) continue;
    samples.push_back(s);
  }
  std::vector<std::string> warnings;
  const CalibRecording rec = recording_warning(r, samples, &warnings);
  for (const std::string& w : warnings) std::printf("%s\n", w.c_str());
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("sensor 'index_distal' has data only from 0 s to 20 s"),
            std::string::npos);
  EXPECT_NE(warnings[1].find("limited by middle_distal (0-45 s)"), std::string::npos);
  EXPECT_FALSE(rec.has_sensor(early));
  EXPECT_TRUE(rec.has_sensor(late));
  EXPECT_NEAR(static_cast<double>(rec.size) * rec.dt_s, 45.0, 0.1);
}

TEST(FaultySensors, AGapInTheSamplesIsNamedAndADaysGapRefused) {
  // Every row after 25 s moved later by 10 s: a warning (the grid interpolates across the gap).
  // By 1e6 s (11.6 days): an input error; before, the grid filled 16.5 GB and the fit ended
  // with std::bad_alloc (exit 1).
  const sim::SimRecording r = seed3_calibration(0b00010);
  const std::int64_t t0 = r.samples.front().t_ns;
  auto shifted = [&](double by_s) {
    std::vector<ImuSample> out = r.samples;
    for (ImuSample& s : out)
      if (s.t_ns - t0 >= 25'000'000'000) s.t_ns += static_cast<std::int64_t>(by_s * 1e9);
    return out;
  };
  std::vector<std::string> warnings;
  recording_warning(r, shifted(10.0), &warnings);
  ASSERT_EQ(warnings.size(), 1u) << ::testing::PrintToString(warnings);
  EXPECT_NE(warnings[0].find("a gap of 10 s in the samples of sensor"), std::string::npos)
      << warnings[0];
  EXPECT_NE(warnings[0].find("after 25 s into the recording (4 sensor(s)"), std::string::npos)
      << warnings[0];
  warnings.clear();
  try {
    recording_warning(r, shifted(1e6), &warnings);
    ADD_FAILURE() << "no error for a gap of 1e6 s";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected one continuous calibration recording"),
              std::string::npos)
        << e.what();
  }
}

TEST(FaultySensors, NoiseFreeSensorsAtRestOrTurningSteadilyAreNotFaulty) {
  // Ideal sensors hold their readings wherever the chip rests (the hand in `flexion`, the
  // fingers that do not flex) and the synthetic recordings turn at constant rates: the
  // accelerometer agrees with the held gyroscope, so nothing is flagged.
  for (const char* protocol : {"flexion", "calibration", "static"}) {
    sim::SimOptions so;
    so.protocol = protocol;
    so.sensor_errors = false;
    so.duration_s = 20.0;
    const sim::SimRecording r = sim::simulate(so);
    std::vector<std::string> warnings;
    const CalibRecording rec = recording_warning(r, r.samples, &warnings);
    EXPECT_TRUE(warnings.empty()) << protocol << ": " << warnings.front();
    for (SensorId s = 0; s < kNumSensors; ++s) EXPECT_TRUE(rec.has_sensor(s)) << protocol;
  }
}

TEST(FlexDetection, TheFingersFlexingTogetherIsAFlexPhase) {
  io::RecordingMeta meta;
  meta.protocol = "calibration";
  const DataOptions o;
  const auto detect = [&](double motion_s, double hand_rad_s, int n_flexing) {
    const CalibRecording r =
        make_recording(meta, hand_and_fingers(motion_s, hand_rad_s, n_flexing), "synthetic");
    return std::make_pair(detect_flexion(r, o), r.dt_s);
  };
  // Every long finger flexing and extending while the hand turns: one span, nearly all of the
  // 8 s (the turn-arounds, |sin| < 1/3 for 0.22 s each, closed).
  const auto [all, dt] = detect(8.0, 0.5, 4);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all.front().label, "flex");
  EXPECT_GT(span_seconds(all, dt), 7.0);
  // Three fingers of four (the fourth stiff): the same span.
  const auto [three, dt3] = detect(8.0, 0.5, 3);
  ASSERT_EQ(three.size(), 1u);
  EXPECT_GT(span_seconds(three, dt3), 7.0);
  // The hand turning alone, two fingers of four, or a burst shorter than min_flex_s: none.
  EXPECT_TRUE(detect(8.0, 1.5, 0).first.empty());
  EXPECT_TRUE(detect(8.0, 0.5, 2).first.empty());
  EXPECT_TRUE(detect(3.0, 0.5, 4).first.empty());
}

TEST(FlexDetection, FindsTheFlexPhaseOfAnUnlabelledCalibration) {
  // The simulated calibration (SPEC §7): its flex phase is found to within the turn-arounds at
  // its ends, and nothing of the free phase (spreads, the fast flexions of 0.3 s each, the
  // thumb's circles and pinches, the hand turning by 50°) is taken for one.
  const testing::SimulatedCalibration c = calibration(1);
  const CalibRecording& r = c.unlabelled;
  const std::vector<PhaseSpan> found = detect_flexion(r, DataOptions{});
  const std::vector<PhaseSpan> truth = c.labelled.spans("flex");
  ASSERT_EQ(truth.size(), 1u);
  ASSERT_EQ(found.size(), 1u);
  const std::size_t b = std::max(found[0].begin, truth[0].begin);
  const std::size_t e = std::min(found[0].end, truth[0].end);
  const double flex_s = span_seconds(truth, r.dt_s);
  EXPECT_GT(static_cast<double>(e - b) * r.dt_s, 0.95 * flex_s);
  EXPECT_LT(span_seconds(found, r.dt_s) - static_cast<double>(e - b) * r.dt_s, 0.2);
}

TEST(Unlabelled, CalibrationWithoutPhasesKeepsEveryFrameTheRightWayUp) {
  // A simulated calibration recording whose recording.yaml has no phases: the flat pose, the
  // motion and the flex phase are detected. Seed 4: one accelerometer reads 0.7 m/s² off g in
  // the flat pose (no flat pose was found before); with the norm-form fallback alone the hand
  // frame came out 179° off, and with relative-rate samples from all the motion (no flex phase
  // detected) 9.5° off, dragged by the thumb CMC's neutral, flipped (174°). Now the hand is 2.6°
  // off and the CMC's neutral 2.6° (docs/calibration.md, "Recordings without phases").
  const testing::SimulatedCalibration c = calibration(4);
  const sim::SimRecording& rec = c.sim;
  const HandModel fit = calib::fit(std::vector<CalibRecording>{c.unlabelled}, FitOptions{});
  EXPECT_LT(fit.hand_q_seg_imu.angularDistance(rec.truth.hand_q_seg_imu) * kDegPerRad, 5.0);
  EXPECT_LT(
      fit.finger(Finger::kThumb)
              .joints[0]
              .q_neutral.angularDistance(rec.truth.finger(Finger::kThumb).joints[0].q_neutral) *
          kDegPerRad,
      10.0);
  for (Finger f : kAllFingers)
    for (int k = 0; k < kSegmentsPerFinger; ++k)
      EXPECT_LT(fit.finger(f).segments[k].q_seg_imu.angularDistance(
                    rec.truth.finger(f).segments[k].q_seg_imu) *
                    kDegPerRad,
                15.0)
          << finger_name(f) << " segment " << k;
}

TEST(Unlabelled, PhasesLabelledOnlyFlatLeaveTheRestToTheMotion) {
  // recording.yaml labels the flat poses only: the time between them and the rests is the
  // motion, as without labels. Before, the fit took no motion from it (72 parameters "not
  // excited", q_seg_imu 87 deg median off on seed 1); now it fits as the labelled recording
  // does (1.18 against 1.26 deg median; docs/calibration.md, "Recordings without phases").
  const testing::SimulatedCalibration c =
      testing::simulated_calibration(1, [](const io::Phase& p) { return p.label != "flat"; });
  ASSERT_FALSE(c.unlabelled.spans("flat").empty());
  ASSERT_FALSE(c.unlabelled.spans("motion").empty());
  FitOptions fo;
  fo.uncertainty = false;
  const HandModel fit = calib::fit(std::vector<CalibRecording>{c.unlabelled}, fo);
  std::vector<double> err;
  for (Finger f : kAllFingers)
    for (int k = 0; k < kSegmentsPerFinger; ++k)
      err.push_back(fit.finger(f).segments[k].q_seg_imu.angularDistance(
                        c.sim.truth.finger(f).segments[k].q_seg_imu) *
                    kDegPerRad);
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 2.5);
  EXPECT_LT(err.back(), 8.0);
}

TEST(Unlabelled, MotionGivesRelativeSamplesOnlyWhereNoRecordingIsLabelled) {
  // The fallback where no flex phase is labelled or detected (collect_joint_samples alone, before
  // fit() labels the detected one).
  const testing::SimulatedCalibration c = calibration(1);
  const CalibRecording& labelled = c.labelled;
  const CalibRecording& unlabelled = c.unlabelled;
  FitOptions o;
  o.max_samples_per_joint = 0;  // every sample, so that the counts compare
  const auto count = [&](std::vector<CalibRecording> recs, Finger f, int k) {
    return collect_joint_samples(recs, f, k, o).relative.size();
  };
  // Without labels the motion gives them (the index PIP, the index MCP), not the thumb CMC.
  EXPECT_GT(count({unlabelled}, Finger::kIndex, 1), count({labelled}, Finger::kIndex, 1));
  EXPECT_GT(count({unlabelled}, Finger::kIndex, 0), 500u);
  EXPECT_EQ(count({unlabelled}, Finger::kThumb, 0), 0u);
  EXPECT_GT(count({labelled}, Finger::kThumb, 0), 500u);
  // A labelled recording beside an unlabelled one: only its flex phases count.
  EXPECT_EQ(count({labelled, unlabelled}, Finger::kIndex, 1), count({labelled}, Finger::kIndex, 1));
}

}  // namespace
}  // namespace handkin::calib
