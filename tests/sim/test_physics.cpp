// Physics of the simulator: the sensors agree with the true motion, the reference with the
// truth model, the protocols with SPEC §7.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "handkin/model/kinematics.h"
#include "handkin/sim/scenario.h"
#include "handkin/sim/simulator.h"
#include "sim_test_util.h"

namespace handkin::sim {
namespace {

using test::col;
using test::ref_q_G_imu;
using test::ref_quat;

SimOptions noise_free(const std::string& protocol, std::optional<double> duration = {},
                      unsigned fingers = 0x1f) {
  SimOptions o;
  o.protocol = protocol;
  o.sensor_errors = false;
  o.duration_s = duration;
  o.fingers = fingers;
  return o;
}

/// q <- q * exp(omega dt) with RK4 on q_dot = q (0, omega) / 2, omega(t) interpolated by the cubic
/// through the neighbouring samples.
Quatd rk4_step(const Quatd& q, const Vec3d& w0, const Vec3d& wm, const Vec3d& w1, double dt) {
  auto f = [](const Quatd& qq, const Vec3d& w) {
    const Quatd d = qq * Quatd(0.0, w.x(), w.y(), w.z());
    return Eigen::Vector4d(0.5 * d.coeffs());
  };
  auto add = [](const Quatd& qq, const Eigen::Vector4d& k, double s) {
    return Quatd(Eigen::Vector4d(qq.coeffs() + s * k));
  };
  const Eigen::Vector4d k1 = f(q, w0);
  const Eigen::Vector4d k2 = f(add(q, k1, dt / 2), wm);
  const Eigen::Vector4d k3 = f(add(q, k2, dt / 2), wm);
  const Eigen::Vector4d k4 = f(add(q, k3, dt), w1);
  return add(q, (k1 + 2 * k2 + 2 * k3 + k4) / 6.0, dt).normalized();
}

/// Largest orientation error (deg) of integrating a sensor's gyroscope from the reference start.
double gyro_integration_error_deg(const SimRecording& r, SensorId s) {
  const std::vector<ImuSample> x = test::sensor_samples(r, s);
  Quatd q = ref_q_G_imu(r, s, 0);
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < x.size(); ++k) {
    const double dt = 1e-9 * static_cast<double>(x[k + 1].t_ns - x[k].t_ns);
    const Vec3d& w0 = x[k].gyr_rad_s;
    const Vec3d& w1 = x[k + 1].gyr_rad_s;
    Vec3d wm = 0.5 * (w0 + w1);
    if (k >= 1 && k + 2 < x.size())
      wm = (-x[k - 1].gyr_rad_s + 9.0 * w0 + 9.0 * w1 - x[k + 2].gyr_rad_s) / 16.0;
    q = rk4_step(q, w0, wm, w1, dt);
    worst = std::max(worst, angle_between(q, ref_q_G_imu(r, s, k + 1)) * kDegPerRad);
  }
  return worst;
}

TEST(SimPhysics, GyroscopeIntegratesToTheReferenceOrientation) {
  for (const char* protocol : {"calibration", "free"}) {
    const SimRecording r = simulate(noise_free(
        protocol, std::string(protocol) == "free" ? std::optional<double>(20.0) : std::nullopt));
    const double minutes = r.reference.t_ns.size() / 200.0 / 60.0;
    double worst = 0.0;
    for (SensorId s = 0; s < kNumSensors; ++s) {
      const double err = gyro_integration_error_deg(r, s);
      worst = std::max(worst, err);
      EXPECT_LT(err, 0.1 * minutes)
          << protocol << " " << sensor_name(s) << ": " << err << " deg after " << minutes << " min";
    }
    std::cout << protocol << ": worst gyroscope integration error " << worst << " deg over "
              << minutes << " min\n";
  }
}

TEST(SimPhysics, AccelerometerIsSecondDerivativeMinusGravityInImuFrame) {
  // Against the scenario's true motion, differentiated here with another step and stencil.
  const SimOptions o = noise_free("free", 8.0);
  const Scenario sc(o);
  const SimRecording r = simulate(o);
  const double h = 1e-3;
  double worst = 0.0;
  int checked = 0;
  for (const ImuSample& x : r.samples) {
    if (!x.has_acc) continue;
    const double t = 1e-9 * static_cast<double>(x.t_ns - r.samples.front().t_ns);
    const HandState sm = sc.state(t - h), s0 = sc.state(t), sp = sc.state(t + h);
    const Vec3d a_G =
        (sp.p_G_imu_m[x.sensor] - 2 * s0.p_G_imu_m[x.sensor] + sm.p_G_imu_m[x.sensor]) / (h * h);
    const Vec3d f = s0.q_G_imu[x.sensor].conjugate() * (a_G - Vec3d(0, 0, -9.81));
    worst = std::max(worst, (f - x.acc_m_s2).norm());
    ++checked;
  }
  EXPECT_GT(checked, 1000);
  EXPECT_LT(worst, 5e-3) << "m/s^2";
  std::cout << "accelerometer vs 3-point second difference: worst " << worst << " m/s^2\n";
}

TEST(SimPhysics, AccelerometerMatchesReferenceKinematicsWithIdealJoints) {
  // Only the files' content: IMU positions from reference.csv and truth.yaml, differentiated with
  // the 5-point stencil at the 200 Hz rows.
  SimOptions o = noise_free("free", 6.0);
  o.ideal_joints = true;
  const SimRecording r = simulate(o);
  double worst = 0.0, peak = 0.0;
  for (const ImuSample& x : r.samples) {
    if (!x.has_acc) continue;
    const std::size_t k = test::row_of(r, x.t_ns);
    if (k < 2 || k + 2 >= r.reference.t_ns.size()) continue;
    const double dt = 0.005;
    Vec3d p[5];
    for (int i = 0; i < 5; ++i) p[i] = test::ref_p_G_imu_m(r, x.sensor, k - 2 + i);
    const Vec3d a_G = (-p[4] + 16 * p[3] - 30 * p[2] + 16 * p[1] - p[0]) / (12 * dt * dt);
    const Vec3d f = ref_q_G_imu(r, x.sensor, k).conjugate() * (a_G - Vec3d(0, 0, -9.81));
    worst = std::max(worst, (f - x.acc_m_s2).norm());
    peak = std::max(peak, (x.acc_m_s2.norm() - 9.81));
  }
  EXPECT_GT(peak, 1.0) << "the motion should accelerate the sensors noticeably";
  EXPECT_LT(worst, 0.02) << "m/s^2";
  std::cout << "accelerometer vs reference kinematics: worst " << worst << " m/s^2 (peak |a|-g "
            << peak << ")\n";
}

TEST(SimPhysics, MagnetometerIsTheEarthFieldInImuFrame) {
  const SimRecording r = simulate(noise_free("calibration", 20.0));
  const double dip = 67.0 * kRadPerDeg;
  const Vec3d B_G = 49.0 * Vec3d(0, std::cos(dip), -std::sin(dip));
  int n = 0;
  for (const ImuSample& x : r.samples) {
    if (!x.has_mag) continue;
    EXPECT_TRUE(sensor_may_have_magnetometer(x.sensor));
    const Vec3d expect = ref_q_G_imu(r, x.sensor, test::row_of(r, x.t_ns)).conjugate() * B_G;
    ASSERT_LT((expect - x.mag_ut).norm(), 1e-6) << sensor_name(x.sensor) << " at " << x.t_ns;
    ++n;
  }
  EXPECT_EQ(n, 6 * 2001);  // hand + 5 fingertips at 100 Hz for 20 s
}

TEST(SimPhysics, MagneticDisturbanceDependsOnDistanceAndTime) {
  SimOptions o = noise_free("calibration", 20.0);
  o.magnetic_disturbance = true;
  const SimRecording r = simulate(o);
  const io::Phase* ph = nullptr;
  for (const io::Phase& p : r.meta.phases)
    if (p.label == "magnetic_disturbance") ph = &p;
  ASSERT_NE(ph, nullptr);
  const double dip = 67.0 * kRadPerDeg;
  const Vec3d B_G = 49.0 * Vec3d(0, std::cos(dip), -std::sin(dip));
  std::array<double, kNumSensors> worst_in{}, worst_out{};
  for (const ImuSample& x : r.samples) {
    if (!x.has_mag) continue;
    const double t = 1e-9 * static_cast<double>(x.t_ns - r.samples.front().t_ns);
    const double dev =
        (ref_q_G_imu(r, x.sensor, test::row_of(r, x.t_ns)).conjugate() * B_G - x.mag_ut).norm();
    if (t >= ph->start_s && t <= ph->end_s)
      worst_in[x.sensor] = std::max(worst_in[x.sensor], dev);
    else
      worst_out[x.sensor] = std::max(worst_out[x.sensor], dev);
  }
  EXPECT_GT(worst_in[kHandSensor], 2.0) << "uT: the object should disturb the hand's field";
  EXPECT_LT(worst_out[kHandSensor], 1e-6);
  // Sensors at different places see different disturbances.
  EXPECT_GT(std::abs(worst_in[kHandSensor] - worst_in[sensor_id(Finger::kIndex, 2)]), 0.1);
}

/// Worst distance between the reference fingertips and the forward kinematics of model m
/// (default: truth.yaml) from the reference orientations.
double max_tip_error_mm(const SimRecording& r, const HandModel* m = nullptr) {
  if (m == nullptr) m = &r.truth;
  double worst = 0.0;
  for (std::size_t k = 0; k < r.reference.t_ns.size(); ++k)
    for (Finger f : kAllFingers) {
      if (!r.truth.has_finger(f)) continue;
      const auto pose =
          forward_kinematics(m->finger(f), relative_orientations(test::ref_q_H_seg(r, f, k)));
      const std::string n(finger_name(f));
      const Vec3d tip = test::ref_vec(r.reference, n + "_tip_", "_mm", k);
      worst = std::max(worst, (pose.tip_mm() - tip).norm());
    }
  return worst;
}

TEST(SimPhysics, FingertipsAreForwardKinematicsOfTruthWithIdealJoints) {
  SimOptions o;  // with sensor errors: they do not touch the kinematics
  o.protocol = "free";
  o.duration_s = 10.0;
  o.ideal_joints = true;
  EXPECT_LT(max_tip_error_mm(simulate(o)), 1e-7);  // the files' decimal grid
}

TEST(SimPhysics, FingertipsDeviateFromTruthWithinTheConfiguredNonIdeality) {
  SimOptions o = noise_free("free", 10.0);
  const Scenario sc(o);
  double bound = 0.0;  // worst finger: the sum of its joints' largest origin shifts
  for (Finger f : kAllFingers) {
    double b = 0.0;
    for (const TrueJoint& j : sc.hand().joints[static_cast<int>(f)]) b += j.max_origin_shift_mm();
    bound = std::max(bound, b);
  }
  const SimRecording r = simulate(o);
  const double err = max_tip_error_mm(r);
  EXPECT_GT(err, 0.1) << "non-ideal joints should move the tips off the ideal model";
  EXPECT_LT(err, bound) << "mm";
  // truth.yaml's centres are the joints' functional ones: closer than the nominal centres the
  // subject was drawn with (the axes' points o_f, o_a left out).
  const double nominal = max_tip_error_mm(r, &sc.hand().model);
  EXPECT_LT(err, 0.25 * nominal) << "mm";
  std::cout << "fingertip vs truth FK: worst " << err << " mm (nominal centres " << nominal
            << " mm, bound " << bound << " mm)\n";
}

TEST(SimPhysics, TruthCentresMoveNoPointOfTheFlatPose) {
  // The functional centres change where each segment's frame origin is, not where anything on
  // the hand is in the flat pose: every IMU and fingertip stays where the nominal model puts it.
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const TrueHand h = draw_subject(seed, Side::kLeft, false, true);
    const HandModel truth = truth_model(h, 0x1f);
    double cmc = 0.0, other = 0.0, worst = 0.0;
    for (Finger f : kAllFingers) {
      const FingerModel &a = truth.finger(f), &b = h.model.finger(f);
      std::array<Quatd, kSegmentsPerFinger> q;
      for (int k = 0; k < kSegmentsPerFinger; ++k) q[k] = b.joints[k].q_neutral;
      const auto pa = forward_kinematics(a, q), pb = forward_kinematics(b, q);
      worst = std::max(worst, (pa.tip_mm() - pb.tip_mm()).norm());
      for (int k = 0; k < kSegmentsPerFinger; ++k) {
        worst = std::max(worst, (imu_position_H_mm(a, pa, k) - imu_position_H_mm(b, pb, k)).norm());
        const double moved = (pa.p_H_centre_mm[k] - pb.p_H_centre_mm[k]).norm();
        double& largest = f == Finger::kThumb && k == 0 ? cmc : other;
        largest = std::max(largest, moved);
      }
    }
    EXPECT_LT(worst, 1e-9) << "mm, seed " << seed;
    EXPECT_EQ(truth.finger(Finger::kMiddle).root_centre_mm.z(), 0.0)
        << "the middle MCP defines H's y (SPEC §2)";
    EXPECT_GT(cmc, 1.0) << "mm, seed " << seed << ": the thumb CMC's centre should move";
    std::cout << "seed " << seed << ": functional centre moved " << cmc
              << " mm at the thumb CMC, at most " << other << " mm elsewhere\n";
  }
}

TEST(SimPhysics, HsYPointsAtTheMiddleMcpsFunctionalCentre) {
  // SPEC §2: H's y points from the hand IMU toward the middle MCP centre, and the centre truth.yaml
  // gives is the functional one, the ball joint that best reproduces the true joint's motion. So
  // that centre, fitted here by least squares from the motion itself (hand_state over the
  // functional grid, 0-60° flexion by ±20° abduction), must lie in H's xy plane, where
  // truth.yaml puts it. Before H was turned to it, it lay up to 0.65 mm off the plane (seeds
  // 1-5), and a fit on ideal sensors found H turned by up to 0.8° about x against truth.yaml's.
  const int mi = static_cast<int>(Finger::kMiddle);
  double off_plane = 0.0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const TrueHand h = draw_subject(seed, Side::kLeft, false, true);
    const HandModel truth = truth_model(h, 0x1f);
    const Vec3d c = h.model.finger(Finger::kMiddle).root_centre_mm;  // nominal centre, in H
    const Quatd N = h.joints[mi][0].q_neutral;
    // The child's origin moves by N s; a ball joint at c + N d moves it by N (I - R) d.
    Mat3d AtA = Mat3d::Zero();
    Vec3d Atb = Vec3d::Zero();
    for (int i = 0; i <= 12; ++i)
      for (int j = 0; j <= 8; ++j) {
        ChannelValues ch{};
        ch[flex_channel(Finger::kMiddle, 0)] = 60.0 * kRadPerDeg * i / 12.0;
        ch[abd_channel(Finger::kMiddle, 0)] = 20.0 * kRadPerDeg * (j / 4.0 - 1.0);
        const HandState s = hand_state(h, 1u << mi, ch, false);
        const Mat3d R = (N.conjugate() * s.fingers[mi].q_H_seg[0]).toRotationMatrix();
        const Vec3d sv = N.conjugate() * (s.fingers[mi].p_H_origin_mm[0] - c);
        const Mat3d A = Mat3d::Identity() - R;
        AtA += A.transpose() * A;
        Atb += A.transpose() * sv;
      }
    const Vec3d centre = c + N * AtA.ldlt().solve(Atb);
    EXPECT_LT(std::abs(centre.z()), 1e-6) << "mm, seed " << seed;
    EXPECT_LT((centre - truth.finger(Finger::kMiddle).root_centre_mm).norm(), 1e-6)
        << "mm, seed " << seed;
    off_plane = std::max(off_plane, std::abs((N * AtA.ldlt().solve(Atb)).z()));
  }
  // The nominal centre, drawn on H's y before H was turned, is now off the plane by the shift.
  std::cout << "nominal middle MCP centre off H's xy plane: up to " << off_plane << " mm\n";
  EXPECT_GT(off_plane, 0.3);
}

TEST(SimPhysics, ReferenceJointAnglesFollowSpecDefinition) {
  const SimRecording r = simulate(noise_free("free", 5.0));
  for (std::size_t k = 0; k < r.reference.t_ns.size(); k += 37)
    for (Finger f : kAllFingers) {
      const auto rel = relative_orientations(test::ref_q_H_seg(r, f, k));
      for (int j = 0; j < kSegmentsPerFinger; ++j) {
        const auto a = joint_angles(r.truth.finger(f).joints[j].q_neutral, rel[j]);
        const std::string n = joint_name(f, j);
        EXPECT_NEAR(a.flex * kDegPerRad, r.reference.data[col(r.reference, n + "_flex_deg")][k],
                    1e-6);
        EXPECT_NEAR(a.abd * kDegPerRad, r.reference.data[col(r.reference, n + "_abd_deg")][k],
                    1e-6);
        EXPECT_NEAR(a.pro * kDegPerRad, r.reference.data[col(r.reference, n + "_pro_deg")][k],
                    1e-6);
      }
    }
}

TEST(SimPhysics, FlatPhaseHasHandXUpAndZeroJointAngles) {
  for (const char* protocol : {"calibration", "flat_repeat"}) {
    SimOptions o;
    o.protocol = protocol;
    o.duration_s =
        std::string(protocol) == "flat_repeat" ? std::optional<double>(30.0) : std::nullopt;
    const SimRecording r = simulate(o);
    int flat_rows = 0, phases = 0;
    for (const io::Phase& ph : r.meta.phases) {
      if (ph.label != "flat") continue;
      ++phases;
      for (std::size_t k = 0; k < r.reference.t_ns.size(); ++k) {
        const double t = 1e-9 * static_cast<double>(r.reference.t_ns[k] - r.reference.t_ns[0]);
        if (t < ph.start_s + 0.01 || t > ph.end_s - 0.01) continue;
        ++flat_rows;
        const Vec3d x_G = ref_quat(r.reference, "hand", k) * Vec3d::UnitX();
        ASSERT_GT(x_G.z(), std::cos(0.01 * kRadPerDeg)) << protocol << " t=" << t;
        for (std::size_t c = 0; c < r.reference.columns.size(); ++c)
          if (r.reference.columns[c].ends_with("_deg")) {
            ASSERT_NEAR(r.reference.data[c][k], 0.0, 1e-9) << r.reference.columns[c] << " t=" << t;
          }
      }
    }
    EXPECT_GE(phases, 2) << protocol;
    EXPECT_GT(flat_rows, 5 * 200) << protocol;
  }
}

TEST(SimPhysics, RatesAre200And100Hz) {
  const SimRecording r = simulate(noise_free("flexion", 3.0, 0x2));
  ASSERT_EQ(r.reference.t_ns.size(), 601u);
  for (SensorId s : {kHandSensor, sensor_id(Finger::kIndex, 0), sensor_id(Finger::kIndex, 1),
                     sensor_id(Finger::kIndex, 2)}) {
    const auto x = test::sensor_samples(r, s);
    ASSERT_EQ(x.size(), 601u) << sensor_name(s);
    for (std::size_t k = 0; k < x.size(); ++k) {
      EXPECT_TRUE(x[k].has_gyr);
      EXPECT_EQ(x[k].has_acc, k % 2 == 0);
      EXPECT_EQ(x[k].has_mag, k % 2 == 0 && sensor_may_have_magnetometer(s));
      if (k > 0) {
        EXPECT_EQ(x[k].t_ns - x[k - 1].t_ns, 5'000'000);
      }
      EXPECT_EQ(x[k].t_ns, r.reference.t_ns[k]);
    }
  }
  EXPECT_EQ(r.samples.size(), 4u * 601u);  // only the hand and the index
}

TEST(SimPhysics, TimestampsJitterWithSensorErrors) {
  SimOptions o;
  o.protocol = "static";
  o.duration_s = 2.0;
  const SimRecording r = simulate(o);
  double sum = 0, sum2 = 0;
  const auto& t = r.reference.t_ns;
  for (std::size_t k = 1; k < t.size(); ++k) {
    ASSERT_GT(t[k], t[k - 1]);
    const double d = 1e-9 * static_cast<double>(t[k] - t[k - 1]) - 0.005;
    sum += d;
    sum2 += d * d;
  }
  const double sd = std::sqrt(sum2 / (t.size() - 1));
  EXPECT_GT(sd, 20e-6);  // interval jitter = sqrt(2) * 50 us
  EXPECT_LT(sd, 120e-6);
}

}  // namespace
}  // namespace handkin::sim
