// The protocols of SPEC §7: phases, ranges, contact, clipping, determinism, input errors.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>

#include "handkin/io/errors.h"
#include "handkin/sim/scenario.h"
#include "handkin/sim/simulator.h"
#include "sim_test_util.h"

namespace handkin::sim {
namespace {

std::map<std::string, int> phase_counts(const io::RecordingMeta& m) {
  std::map<std::string, int> n;
  for (const io::Phase& p : m.phases) {
    EXPECT_LE(p.start_s, p.end_s) << p.label;
    ++n[p.label];
  }
  return n;
}

TEST(SimProtocols, PhasesPerProtocol) {
  // Scenario only: motion and phases without sampling the sensors.
  auto phases = [](const std::string& p) {
    SimOptions o;
    o.protocol = p;
    const Scenario sc(o);
    io::RecordingMeta m;
    m.phases = sc.phases();
    return std::make_pair(phase_counts(m), sc.duration_s());
  };
  {
    auto n = phases("calibration").first;
    EXPECT_GE(n["flat"], 1);
    EXPECT_EQ(n["flex"], 1);
    EXPECT_EQ(n["free"], 1);
    EXPECT_EQ(n["contact"], 3);                     // thumb-index contacts in the free part
    EXPECT_LE(phases("calibration").second, 60.0);  // the calibration's ≤ 60 s (with the shake)
  }
  {
    SimOptions o;
    o.protocol = "calibration";
    const Scenario sc(o);
    ASSERT_FALSE(sc.phases().empty());
    EXPECT_EQ(sc.phases()[0].label, "flat");
    EXPECT_GE(sc.phases()[0].end_s - sc.phases()[0].start_s, 5.0);
  }
  EXPECT_EQ(phases("pinch").first["contact"], 10);
  EXPECT_GE(phases("flat_repeat").first["flat"], 10);
  EXPECT_EQ(phases("mold_repeat").first["clench"], 10);
  EXPECT_NEAR(phases("rapid").second, 8.0 + 30 * 60.0 / 116.0, 0.1);
  EXPECT_NEAR(phases("free").second, 60.0, 1e-9);
  EXPECT_NEAR(phases("static").second, 300.0, 1e-9);
  EXPECT_NEAR(phases("flat_repeat").second, 124.0, 1e-6);
}

TEST(SimProtocols, EveryProtocolRunsForManySubjectsAndBothSides) {
  for (const std::string& p : protocol_names())
    for (Side side : {Side::kLeft, Side::kRight})
      for (std::uint64_t seed = 1; seed <= 12; ++seed) {
        SimOptions o;
        o.protocol = p;
        o.side = side;
        o.seed = seed;
        ASSERT_NO_THROW(Scenario sc(o)) << p << " seed " << seed;
      }
  for (const std::string& p : protocol_names()) {
    SimOptions o;
    o.protocol = p;
    o.duration_s = 2.0;
    o.fingers = 0x3;
    const SimRecording r = simulate(o);
    EXPECT_EQ(r.reference.t_ns.size(), 401u) << p;
    EXPECT_EQ(r.samples.size(), 7u * 401u) << p;
    EXPECT_EQ(r.meta.protocol, p);
    EXPECT_TRUE(validate(r.truth).empty());
  }
}

TEST(SimProtocols, JointAnglesStayInAnatomicalRanges) {
  for (const std::string& p : protocol_names()) {
    if (p == "static") continue;
    SimOptions o;
    o.protocol = p;
    o.seed = 3;
    o.side = Side::kRight;
    const Scenario sc(o);
    double lo_flex = 0, hi_flex = 0, hi_abd = 0, hi_pro = 0, hi_pro_cmc = 0;
    for (double t = 0; t < sc.duration_s(); t += 0.01) {
      const HandState s = sc.state(t);
      for (Finger f : kAllFingers)
        for (int k = 0; k < kSegmentsPerFinger; ++k) {
          const Vec3d a = s.fingers[static_cast<int>(f)].angles_rad[k] * kDegPerRad;
          lo_flex = std::min(lo_flex, a[0]);
          hi_flex = std::max(hi_flex, a[0]);
          hi_abd = std::max(hi_abd, std::abs(a[1]));
          // The thumb CMC's non-orthogonal saddle axes show up as more pronation.
          if (f == Finger::kThumb && k == 0)
            hi_pro_cmc = std::max(hi_pro_cmc, std::abs(a[2]));
          else
            hi_pro = std::max(hi_pro, std::abs(a[2]));
        }
    }
    EXPECT_GT(lo_flex, -30.0) << p;
    EXPECT_LT(hi_flex, 115.0) << p;
    EXPECT_LT(hi_abd, 70.0) << p;  // thumb CMC abduction is the largest
    EXPECT_LT(hi_pro, 15.0) << p;  // coupled pronation only
    EXPECT_LT(hi_pro_cmc, 30.0) << p;
    EXPECT_GT(hi_flex, 20.0) << p;  // every protocol but static moves the fingers
  }
}

TEST(SimProtocols, MotionIsSmooth) {
  // C2: the second derivative of every channel is continuous, so its change over a short step
  // shrinks with the step (a jump would not).
  SimOptions o;
  o.protocol = "calibration";
  const Scenario sc(o);
  const double h = 1e-4;
  double worst = 0.0;
  for (double t = 2 * h; t < sc.duration_s() - 2 * h; t += 0.0013) {
    const ChannelValues a = sc.channels(t - h), b = sc.channels(t), c = sc.channels(t + h);
    const ChannelValues d = sc.channels(t + 2 * h);
    for (int i = 0; i < kNumChannels; ++i) {
      const double acc0 = (a[i] - 2 * b[i] + c[i]) / (h * h);
      const double acc1 = (b[i] - 2 * c[i] + d[i]) / (h * h);
      worst = std::max(worst, std::abs(acc1 - acc0));
    }
  }
  EXPECT_LT(worst, 1.0) << "rad/s^2 change of acceleration over 0.1 ms";
}

TEST(SimProtocols, PinchTipsCoincideDuringContact) {
  SimOptions o;
  o.protocol = "pinch";
  o.duration_s = 14.0;
  o.fingers = 0x3;
  o.side = Side::kRight;
  const SimRecording r = simulate(o);
  int rows = 0;
  for (const io::Phase& ph : r.meta.phases) {
    if (ph.label != "contact") continue;
    for (std::size_t k = 0; k < r.reference.t_ns.size(); ++k) {
      const double t = 1e-9 * static_cast<double>(r.reference.t_ns[k] - r.reference.t_ns[0]);
      if (t < ph.start_s + 0.01 || t > ph.end_s - 0.01) continue;
      const Vec3d a = test::ref_vec(r.reference, "thumb_tip_", "_mm", k);
      const Vec3d b = test::ref_vec(r.reference, "index_tip_", "_mm", k);
      ASSERT_LT((a - b).norm(), 1e-3) << "t=" << t;
      ++rows;
    }
  }
  EXPECT_GT(rows, 2 * 190);  // two cycles fit in 14 s
}

TEST(SimProtocols, RapidMotionClipsTheGyroscope) {
  for (bool errors : {true, false}) {
    SimOptions o;
    o.protocol = "rapid";
    o.fingers = 0x2;
    o.sensor_errors = errors;
    const SimRecording r = simulate(o);
    const double range = 2000.0 * kRadPerDeg;
    int clipped = 0;
    double peak = 0.0;
    for (const ImuSample& x : r.samples) {
      peak = std::max(peak, x.gyr_rad_s.cwiseAbs().maxCoeff());
      if (x.gyr_rad_s.cwiseAbs().maxCoeff() >= range - 1e-9) ++clipped;
    }
    EXPECT_LE(peak, range + 1e-9);
    EXPECT_GT(clipped, 10) << "errors=" << errors;
    std::cout << "rapid (errors " << errors << "): " << clipped << " clipped gyroscope rows\n";
  }
}

TEST(SimProtocols, SameSeedSameOutputOtherSeedOtherSubject) {
  SimOptions o;
  o.protocol = "pinch";
  o.duration_s = 4.0;
  const SimRecording a = simulate(o), b = simulate(o);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    ASSERT_EQ(a.samples[i].t_ns, b.samples[i].t_ns);
    ASSERT_EQ(a.samples[i].gyr_rad_s, b.samples[i].gyr_rad_s);
    ASSERT_EQ(a.samples[i].acc_m_s2, b.samples[i].acc_m_s2);
    ASSERT_EQ(a.samples[i].mag_ut, b.samples[i].mag_ut);
  }
  EXPECT_EQ(a.reference.data, b.reference.data);
  o.seed = 2;
  const SimRecording c = simulate(o);
  EXPECT_NE(a.truth.finger(Finger::kIndex).root_centre_mm,
            c.truth.finger(Finger::kIndex).root_centre_mm);
  EXPECT_NE(a.truth.finger(Finger::kIndex).segments[0].next_centre_mm,
            c.truth.finger(Finger::kIndex).segments[0].next_centre_mm);
  // Another trial: the same subject and glove, another performance.
  o.seed = 1;
  o.trial = 3;
  const SimRecording e = simulate(o);
  EXPECT_EQ(a.truth.finger(Finger::kIndex).root_centre_mm,
            e.truth.finger(Finger::kIndex).root_centre_mm);
  EXPECT_EQ(a.truth.finger(Finger::kIndex).segments[2].q_seg_imu.coeffs(),
            e.truth.finger(Finger::kIndex).segments[2].q_seg_imu.coeffs());
  EXPECT_EQ(a.truth.intrinsics.at(2).mag_hard_iron_ut, e.truth.intrinsics.at(2).mag_hard_iron_ut);
  EXPECT_NE(a.truth.intrinsics.at(2).gyr_bias_rad_s, e.truth.intrinsics.at(2).gyr_bias_rad_s);
  EXPECT_NE(a.reference.data, e.reference.data);
  o.trial = 0;
  // The subject does not depend on the finger selection or on the flags.
  o.fingers = 0x2;
  o.sensor_errors = false;
  const SimRecording d = simulate(o);
  EXPECT_EQ(a.truth.finger(Finger::kIndex).segments[1].next_centre_mm,
            d.truth.finger(Finger::kIndex).segments[1].next_centre_mm);
  EXPECT_FALSE(d.truth.has_finger(Finger::kThumb));
  // Ideal joints draw the same subject; only truth.yaml's functional centres (which ideal joints
  // put at the nominal ones) differ.
  const TrueHand h = draw_subject(1, Side::kLeft, false, true);
  const TrueHand hi = draw_subject(1, Side::kLeft, true, true);
  EXPECT_EQ(h.model.finger(Finger::kIndex).segments[1].next_centre_mm,
            hi.model.finger(Finger::kIndex).segments[1].next_centre_mm);
  EXPECT_EQ(truth_model(hi, 0x1f).finger(Finger::kIndex).segments[1].next_centre_mm,
            hi.model.finger(Finger::kIndex).segments[1].next_centre_mm);
}

TEST(SimProtocols, TruthHasMountingRotationsOfAFewToFifteenDegrees) {
  double lo = 1e9, hi = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const TrueHand h = draw_subject(seed, Side::kLeft, false, true);
    for (SensorId s = 0; s < kNumSensors; ++s) {
      const double a = angle_between(Quatd::Identity(), h.model.q_seg_imu(s)) * kDegPerRad;
      lo = std::min(lo, a);
      hi = std::max(hi, a);
    }
  }
  EXPECT_LE(hi, 15.0 + 1e-9);
  EXPECT_GT(hi, 10.0);
  EXPECT_LT(lo, 5.0);
}

TEST(SimProtocols, BadOptionsAreInputErrors) {
  SimOptions o;
  o.protocol = "jogging";
  EXPECT_THROW(simulate(o), io::InputError);
  try {
    simulate(o);
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("jogging"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("calibration"), std::string::npos);
  }
  o.protocol = "flexion";
  o.duration_s = -1.0;
  EXPECT_THROW(simulate(o), io::InputError);
  o.duration_s.reset();
  o.fingers = 0x40;
  EXPECT_THROW(simulate(o), io::InputError);
}

TEST(SimProtocols, SensorNoiseMatchesThePreset) {
  SimOptions o;
  o.protocol = "static";
  o.duration_s = 20.0;
  o.fingers = 0x2;
  const SimRecording r = simulate(o);
  const SensorPreset p;
  const auto x = test::sensor_samples(r, sensor_id(Finger::kIndex, 1));
  Vec3d mean = Vec3d::Zero();
  for (const auto& s : x) mean += s.gyr_rad_s;
  mean /= x.size();
  Vec3d var = Vec3d::Zero();
  for (const auto& s : x) var += (s.gyr_rad_s - mean).cwiseAbs2();
  var /= x.size();
  const double expect_sd = p.gyr_noise_density * std::sqrt(p.gyr_rate_hz);
  for (int i = 0; i < 3; ++i) {
    // At rest the gyroscope reads bias + noise (+ a slow random walk).
    EXPECT_NEAR(std::sqrt(var[i]), expect_sd, 0.15 * expect_sd) << i;
    const Vec3d b = *r.truth.intrinsics.at(sensor_id(Finger::kIndex, 1)).gyr_bias_rad_s;
    EXPECT_NEAR(mean[i], b[i], 0.1 * expect_sd + 3 * p.gyr_random_walk * std::sqrt(20.0)) << i;
  }
  ASSERT_TRUE(r.truth.imu_noise.has_value());
  EXPECT_EQ(r.truth.imu_noise->gyroscope_noise_density, p.gyr_noise_density);
}

}  // namespace
}  // namespace handkin::sim
