// The identification steps and the whole functional fit recover the truth of exact synthetic
// recordings (tests/calib/synthetic.h) to numerical precision; missing motion gives "not
// excited" verdicts instead of a silently poor fit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "handkin/calib/calibration.h"
#include "handkin/calib/functional.h"
#include "handkin/calib/steps.h"
#include "handkin/model/anthropometry.h"
#include "simulated.h"
#include "synthetic.h"

namespace handkin::calib {
namespace {

using testing::SyntheticOptions;

double angle_deg(const Quatd& a, const Quatd& b) { return angle_between(a, b) * kDegPerRad; }

const ParameterVerdict* find_verdict(const HandModel& m, const std::string& path) {
  for (const ParameterVerdict& v : m.fit->verdicts)
    if (v.parameter == path) return &v;
  return nullptr;
}

/// Compares every identified quantity of a fitted model with the truth.
void expect_model_near(const HandModel& fit, const HandModel& truth, double rot_deg, double mm,
                       bool compare_tips) {
  EXPECT_LT(angle_deg(fit.hand_q_seg_imu, truth.hand_q_seg_imu), rot_deg) << "hand";
  for (Finger f : kAllFingers) {
    if (!truth.has_finger(f)) continue;
    ASSERT_TRUE(fit.has_finger(f)) << finger_name(f);
    const FingerModel &a = fit.finger(f), &b = truth.finger(f);
    EXPECT_LT((a.root_centre_mm - b.root_centre_mm).norm(), mm) << finger_name(f) << " root";
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const std::string what = segment_name(f, k);
      EXPECT_LT(angle_deg(a.segments[k].q_seg_imu, b.segments[k].q_seg_imu), rot_deg) << what;
      EXPECT_LT((a.segments[k].p_seg_imu_mm - b.segments[k].p_seg_imu_mm).norm(), mm) << what;
      if (k < 2 || compare_tips) {
        EXPECT_LT((a.segments[k].next_centre_mm - b.segments[k].next_centre_mm).norm(), mm) << what;
      }
      EXPECT_LT(angle_deg(a.joints[k].q_neutral, b.joints[k].q_neutral), rot_deg)
          << joint_name(f, k);
    }
  }
}

class ExactRecovery : public ::testing::TestWithParam<std::tuple<Side, std::uint64_t>> {};

TEST_P(ExactRecovery, IdentificationStepsRecoverTheTruth) {
  SyntheticOptions o;
  o.side = std::get<0>(GetParam());
  o.seed = std::get<1>(GetParam());
  const HandModel truth = testing::synthetic_truth(o);
  const CalibRecording rec = testing::synthetic_recording(truth, o);
  // The steps' centre fit carries a weak axis prior (σ 50 mm at a root joint) whose pull on the
  // middle MCP centre, hence on H, scales with 1 / samples: 1500 samples keep it below 1e-3°
  // (with the default 500 it is 2e-3°).
  FitOptions fo;
  fo.max_samples_per_joint = 1500;
  const FunctionalParams p = initialise_functional({rec}, fo);
  const HandModel m = assemble_model(p);
  expect_model_near(m, truth, 1e-3, 1e-2, false);
}

TEST_P(ExactRecovery, RefinedFitRecoversTheTruth) {
  SyntheticOptions o;
  o.side = std::get<0>(GetParam());
  o.seed = std::get<1>(GetParam());
  const HandModel truth = testing::synthetic_truth(o);
  const CalibRecording rec = testing::synthetic_recording(truth, o);
  // Ideal sensors: the flat pose gives each IMU's up exactly (no accelerometer bias), so the
  // priors must not move it.
  FitOptions fo;
  fo.flat_sigma_rad = 1e-8;
  fo.systematic_in_covariance = false;  // ideal sensors: no systematic errors to propagate
  const HandModel m = fit({rec}, fo);
  ASSERT_TRUE(m.fit.has_value());
  EXPECT_EQ(m.fit->method, "functional");
  ASSERT_TRUE(m.uncertainty.has_value());
  EXPECT_TRUE(validate(m).empty());
  // What the data determine is exact: every IMU's rotation, and every centre up to its position
  // along a hinge axis (not observable; the priors place it, so that component is left out).
  // The root centres and the hand frame that follows from the middle MCP are weakly observed in
  // the hand IMU's dorsal direction; the priors pull them, within the reported uncertainty. With
  // the residual spread measured from exact data the priors still move the centres by ~0.02 mm.
  const ModelUncertainty& u = *m.uncertainty;
  EXPECT_LT(angle_deg(m.hand_q_seg_imu, truth.hand_q_seg_imu),
            std::max(1e-3, 3.0 * u.hand_q_seg_imu_deg->norm()));
  for (Finger f : kAllFingers) {
    const FingerModel &a = m.finger(f), &b = truth.finger(f);
    const FingerUncertainty& fu = *u.fingers[static_cast<int>(f)];
    const Vec3d root_err = a.root_centre_mm - b.root_centre_mm;
    for (int c = 0; c < 3; ++c)
      EXPECT_LT(std::abs(root_err[c]), std::max(1e-2, 3.0 * (*fu.root_centre_mm)[c]))
          << finger_name(f) << " root " << c;
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const std::string what = segment_name(f, k);
      EXPECT_LT(angle_deg(a.segments[k].q_seg_imu, b.segments[k].q_seg_imu), 1e-3) << what;
      Vec3d dp = a.segments[k].p_seg_imu_mm - b.segments[k].p_seg_imu_mm;
      if (k > 0) dp.z() = 0.0;  // along this segment's own hinge axis
      EXPECT_LT(dp.norm(), 5e-2) << what;
      if (k < 2) {
        const Vec3d axis = b.joints[k + 1].q_neutral * Vec3d::UnitZ();  // next hinge, this frame
        Vec3d dn = a.segments[k].next_centre_mm - b.segments[k].next_centre_mm;
        dn -= dn.dot(axis) * axis;
        EXPECT_LT(dn.norm(), 5e-2) << what;
      }
      if (k > 0) {
        EXPECT_LT(angle_deg(a.joints[k].q_neutral, b.joints[k].q_neutral), 1e-3)
            << joint_name(f, k);
      }
    }
  }
  // Exact data: the axes and centres are identified.
  const ParameterVerdict* v = find_verdict(m, "fingers.index.segments.proximal.q_seg_imu");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->verdict, Verdict::kIdentified) << v->reason;
  v = find_verdict(m, "fingers.index.joints.mcp.abduction_axis");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->verdict, Verdict::kIdentified) << v->reason;
}

INSTANTIATE_TEST_SUITE_P(Subjects, ExactRecovery,
                         ::testing::Values(std::make_tuple(Side::kLeft, 7u),
                                           std::make_tuple(Side::kRight, 11u)));

/// Worst p_seg_imu error over the finger segments (mm).
double worst_p_seg_imu_mm(const HandModel& m, const HandModel& truth) {
  double w = 0.0;
  for (Finger f : kAllFingers)
    if (truth.has_finger(f))
      for (int k = 0; k < kSegmentsPerFinger; ++k)
        w = std::max(
            w, (m.finger(f).segments[k].p_seg_imu_mm - truth.finger(f).segments[k].p_seg_imu_mm)
                   .norm());
  return w;
}

TEST(AccelerometerBias, RecoveredOnExactData) {
  // Every IMU's accelerometer carries a bias of 0.1 m/s² sd per axis (the population's). With
  // the bias in the flat pose and in every lever arm (acc_bias_full_model) the lever arm over the
  // turning hand separates tilt and bias: biases, rotations and positions come out exact.
  SyntheticOptions o;
  o.fingers = 0b00110;  // index, middle
  o.acc_bias_sd_m_s2 = 0.1;
  const HandModel truth = testing::synthetic_truth(o);
  const CalibRecording rec = testing::synthetic_recording(truth, o);
  FitOptions fo;
  fo.acc_bias_full_model = true;
  // Accelerometers whose only error is a bias: their scale is not fitted (fit_acc_scale), which
  // on this motion trades against the bias (worst bias error 0.03 m/s² with it).
  fo.fit_acc_scale = false;
  const HandModel m = fit({rec}, fo);
  double worst_bias = 0.0, worst_rot = 0.0, largest = 0.0;
  for (const auto& [s, in] : truth.intrinsics) {
    ASSERT_TRUE(in.acc_bias_m_s2.has_value());
    ASSERT_TRUE(m.intrinsics.count(s) && m.intrinsics.at(s).acc_bias_m_s2) << sensor_name(s);
    // Its sd is in the uncertainty block, positive.
    ASSERT_TRUE(m.uncertainty && m.uncertainty->intrinsics.count(s) &&
                m.uncertainty->intrinsics.at(s).acc_bias_m_s2)
        << sensor_name(s);
    EXPECT_GT(m.uncertainty->intrinsics.at(s).acc_bias_m_s2->minCoeff(), 0.0) << sensor_name(s);
    worst_bias =
        std::max(worst_bias, (*m.intrinsics.at(s).acc_bias_m_s2 - *in.acc_bias_m_s2).norm());
    largest = std::max(largest, in.acc_bias_m_s2->norm());
    if (s == kHandSensor) continue;
    worst_rot = std::max(worst_rot, angle_deg(m.q_seg_imu(s), truth.q_seg_imu(s)));
    const ParameterVerdict* v = find_verdict(m, "intrinsics." + sensor_name(s) + ".acc_bias_m_s2");
    ASSERT_NE(v, nullptr) << sensor_name(s);
    EXPECT_EQ(v->verdict, Verdict::kIdentified) << sensor_name(s) << ": " << v->reason;
  }
  EXPECT_GT(largest, 0.1);  // the test can fail: the biases are not small
  EXPECT_LT(worst_bias, 5e-3);
  EXPECT_LT(worst_rot, 0.05);
  const double p_err = worst_p_seg_imu_mm(m, truth);
  // The same data without the bias in the model: the lever arms read it as geometry.
  FitOptions none = fo;
  none.acc_bias_sigma_m_s2 = 0.0;
  none.uncertainty = false;
  const HandModel m0 = fit({rec}, none);
  const double p_err0 = worst_p_seg_imu_mm(m0, truth);
  EXPECT_GT(p_err0, 3.0 * p_err);
  // The default (nuisance offset in the finger joints' lever arms) writes no bias and says why.
  FitOptions nuisance;
  nuisance.uncertainty = false;
  const HandModel mn = fit({rec}, nuisance);
  const SensorId ip = sensor_id(Finger::kIndex, 0);
  EXPECT_FALSE(mn.intrinsics.count(ip) && mn.intrinsics.at(ip).acc_bias_m_s2);
  EXPECT_EQ(find_verdict(mn, "intrinsics.index_proximal.acc_bias_m_s2"), nullptr);
  const ParameterVerdict* v = find_verdict(mn, "intrinsics.acc_bias_m_s2");
  ASSERT_NE(v, nullptr);
  EXPECT_NE(v->reason.find("not written"), std::string::npos) << v->reason;
  std::printf(
      "acc bias: worst error %.4f m/s2 (biases up to %.3f), rotations %.4f deg; worst "
      "p_seg_imu %.3f mm (%.3f mm without the bias, %.3f mm as a nuisance offset)\n",
      worst_bias, largest, worst_rot, p_err, p_err0, worst_p_seg_imu_mm(mn, truth));
}

/// Errors of q_seg_imu (right-perturbation components, deg), p_seg_imu and root centres (mm)
/// against 3 reported sd: counts within and in all, and the largest |error| / sd of q_seg_imu.
struct Coverage {
  int q_within = 0, q_total = 0, mm_within = 0, mm_total = 0;
  double q_worst_ratio = 0.0;
};
Coverage coverage(const HandModel& m, const HandModel& truth) {
  Coverage c;
  const ModelUncertainty& u = *m.uncertainty;
  for (Finger f : kAllFingers) {
    if (!truth.has_finger(f)) continue;
    const FingerUncertainty& fu = *u.fingers[static_cast<int>(f)];
    const FingerModel &a = m.finger(f), &b = truth.finger(f);
    const Vec3d dr = a.root_centre_mm - b.root_centre_mm;
    for (int i = 0; i < 3; ++i) {
      ++c.mm_total;
      c.mm_within += std::abs(dr[i]) <= 3.0 * (*fu.root_centre_mm)[i];
    }
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const Vec3d d =
          quat_log<double>(b.segments[k].q_seg_imu.conjugate() * a.segments[k].q_seg_imu) *
          kDegPerRad;
      const Vec3d dp = a.segments[k].p_seg_imu_mm - b.segments[k].p_seg_imu_mm;
      for (int i = 0; i < 3; ++i) {
        const double sd = (*fu.segments[k].q_seg_imu_deg)[i];
        ++c.q_total;
        c.q_within += std::abs(d[i]) <= 3.0 * sd;
        c.q_worst_ratio = std::max(c.q_worst_ratio, std::abs(d[i]) / sd);
        ++c.mm_total;
        c.mm_within += std::abs(dp[i]) <= 3.0 * (*fu.segments[k].p_seg_imu_mm)[i];
      }
    }
  }
  return c;
}

/// The glove's sensor errors (docs/simulator.md): bias 0.1 m/s², scale 1 %, misalignment 0.5°,
/// white noise, on exact synthetic kinematics (index and middle finger).
SyntheticOptions glove_like(std::uint64_t seed) {
  SyntheticOptions o;
  o.seed = seed;
  o.fingers = 0b00110;
  o.acc_bias_sd_m_s2 = 0.1;
  o.acc_scale_sd = o.gyr_scale_sd = 0.01;
  o.acc_misalignment_sd = o.gyr_misalignment_sd = 0.0087;
  o.gyr_noise_rad_s = 5e-3;
  o.acc_noise_m_s2 = 0.02;
  return o;
}

TEST(Covariance, SystematicSensorErrorsAreInTheReportedSd) {
  // The accelerometer and gyroscope errors the fit does not model: the covariance of the data
  // noise alone misses what they do to the rotations (the flat pose's tilt, the hinge axes) and
  // to the positions; with FitOptions::systematic_in_covariance (the default) the errors lie
  // within 3 reported sd. Measured: q_seg_imu 35/36 within (noise only 22/36), root centres and
  // p_seg_imu 48/48 (41/48).
  Coverage with, without;
  for (std::uint64_t seed : {7u, 12u}) {
    const SyntheticOptions o = glove_like(seed);
    const HandModel truth = testing::synthetic_truth(o);
    const CalibRecording rec = testing::synthetic_recording(truth, o);
    const HandModel m = fit({rec}, FitOptions{});
    FitOptions noise_only;
    noise_only.systematic_in_covariance = false;
    const HandModel m0 = fit({rec}, noise_only);
    ASSERT_TRUE(m.uncertainty && m0.uncertainty);
    const Coverage c = coverage(m, truth), c0 = coverage(m0, truth);
    std::printf(
        "seed %d: q_seg_imu within 3 sd %d/%d (noise only %d/%d), worst |err|/sd %.2f (%.2f); "
        "root centres and p_seg_imu %d/%d (%d/%d)\n",
        static_cast<int>(seed), c.q_within, c.q_total, c0.q_within, c0.q_total, c.q_worst_ratio,
        c0.q_worst_ratio, c.mm_within, c.mm_total, c0.mm_within, c0.mm_total);
    for (Coverage* acc : {&with, &without}) {
      const Coverage& x = acc == &with ? c : c0;
      acc->q_within += x.q_within;
      acc->q_total += x.q_total;
      acc->mm_within += x.mm_within;
      acc->mm_total += x.mm_total;
    }
    // A root centre the lever arm sees through accelerometers this wrong is not better known
    // than the regression prior says (the middle MCP's z is 0 by H's definition).
    for (Finger f : {Finger::kIndex, Finger::kMiddle}) {
      const Vec3d sd = *m.uncertainty->fingers[static_cast<int>(f)]->root_centre_mm;
      const Vec3d prior = root_centre_sd_mm(f, FitOptions{}.prior_dims);
      for (int i = 0; i < (f == Finger::kMiddle ? 2 : 3); ++i)
        EXPECT_GT(sd[i], 0.9 * prior[i]) << finger_name(f) << " root centre axis " << i;
    }
  }
  EXPECT_GE(with.q_within, 0.9 * with.q_total);
  EXPECT_GE(with.mm_within, 0.9 * with.mm_total);
  EXPECT_LE(without.q_within, 0.75 * without.q_total);  // the test can fail: the term matters
}

TEST(Covariance, FlatPoseTiltOfTheAccelerometerBiasIsInTheSd) {
  // The nuisance mode fits no bias in the flat pose, so each IMU's measured up is tilted by
  // b⊥/g, σ_b/g per axis perpendicular to x. The gyroscopes fix the IMUs' relative orientations
  // (the relative rate while the parent turns in 3D), so what the biases tilt is the hand's
  // common up, their mean over the N IMUs: per segment the q_seg_imu variance summed over the
  // three axes must grow by between 2 (σ_b/g)² / N and 2 (σ_b/g)² (the bias term alone; the
  // other systematic terms set to 0). Measured: 0.13-0.26 deg² against 0.097 and 0.68.
  const SyntheticOptions o = glove_like(7);
  const HandModel truth = testing::synthetic_truth(o);
  const CalibRecording rec = testing::synthetic_recording(truth, o);
  FitOptions bias_only;
  bias_only.acc_scale_sd = bias_only.acc_misalignment_sd_rad = 0.0;
  bias_only.gyr_scale_sd = bias_only.gyr_misalignment_sd_rad = 0.0;
  bias_only.tissue_rotation_sd = {0.0, 0.0};
  FitOptions none = bias_only;
  none.systematic_in_covariance = false;
  const HandModel m = fit({rec}, bias_only), m0 = fit({rec}, none);
  ASSERT_TRUE(m.uncertainty && m0.uncertainty);
  const double tilt_deg = bias_only.acc_bias_sigma_m_s2 / bias_only.data.gravity_m_s2 * kDegPerRad;
  const double n_imus = 7.0;  // hand, index, middle
  for (Finger f : {Finger::kIndex, Finger::kMiddle})
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const Vec3d a = *m.uncertainty->fingers[static_cast<int>(f)]->segments[k].q_seg_imu_deg;
      const Vec3d b = *m0.uncertainty->fingers[static_cast<int>(f)]->segments[k].q_seg_imu_deg;
      const double added = a.squaredNorm() - b.squaredNorm();
      std::printf("%s: added q_seg_imu variance %.3f deg^2, 2 (sd_b/g)^2 = %.3f\n",
                  segment_name(f, k).c_str(), added, 2 * tilt_deg * tilt_deg);
      EXPECT_GT(added, 2 * tilt_deg * tilt_deg / n_imus) << segment_name(f, k);
      EXPECT_LT(added, 2 * tilt_deg * tilt_deg) << segment_name(f, k);
    }
}

TEST(Verdicts, FingerThatNeverMovesIsNotExcited) {
  SyntheticOptions o;
  o.fingers = 0b00110;        // index, middle
  o.still_fingers = 0b00100;  // the middle finger stays still
  const HandModel truth = testing::synthetic_truth(o);
  const HandModel m = fit({testing::synthetic_recording(truth, o)}, FitOptions{});
  const ParameterVerdict* v = find_verdict(m, "fingers.middle.segments.medial.q_seg_imu");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->verdict, Verdict::kNotExcited) << v->reason;
  EXPECT_NE(v->reason.find("no flexion of middle pip"), std::string::npos) << v->reason;
  v = find_verdict(m, "fingers.index.segments.medial.q_seg_imu");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->verdict, Verdict::kIdentified) << v->reason;
}

TEST(Verdicts, ARecordingWithoutTheCalibrationMotionGivesThePriorsNotAFailure) {
  // Recordings of other protocols (a flat pose, the hand never turning fast, joints that do not
  // flex in a motion phase): the joints without lever-arm samples start from the anthropometric
  // placement, so the fit is a valid model of the priors with "not excited" verdicts (it was an
  // internal error: zero centres, whose direction the hand frame and the norms need, gave NaN).
  for (const char* protocol : {"flat_repeat", "flexion"}) {
    sim::SimOptions so;
    so.protocol = protocol;
    so.seed = 3;
    so.duration_s = 12.0;
    const sim::SimRecording r = sim::simulate(so);
    FitOptions fo;
    fo.uncertainty = false;
    const HandModel m = fit({make_recording(r.meta, r.samples, protocol)}, fo);
    EXPECT_TRUE(validate(m).empty()) << protocol;
    const Vec3d prior = root_centre_mm(Finger::kRing, Side::kLeft, fo.prior_dims);
    const Vec3d fitted = m.finger(Finger::kRing).root_centre_mm;
    EXPECT_TRUE(fitted.allFinite()) << protocol;
    EXPECT_LT((fitted - prior).norm(), 5.0) << protocol << ": " << fitted.transpose();
    const ParameterVerdict* v = find_verdict(m, "fingers.ring.root_centre_mm");
    ASSERT_NE(v, nullptr) << protocol;
    EXPECT_EQ(v->verdict, Verdict::kNotExcited) << protocol << ": " << v->reason;
    for (Finger f : kAllFingers)
      for (int k = 0; k < 2; ++k)
        EXPECT_GT(m.finger(f).segments[k].next_centre_mm.norm(), 10.0)
            << protocol << " " << segment_name(f, k);
  }
}

TEST(Verdicts, WithoutAMiddleFingerTheHandFrameIsTheLayoutsAndSaysSo) {
  // H's y points at the middle MCP centre (SPEC §2). A glove without middle-finger sensors
  // cannot measure it: the fit places it by the anthropometric layout of the other MCP centres,
  // marks hand.q_seg_imu weak and carries the layout's spread in its sd. Before, y pointed at
  // the mean of the other centres, 19° off on this subject, with "identified, sd 0.27 deg".
  sim::SimOptions so;
  so.protocol = "calibration";
  so.seed = 2;
  so.fingers = 0b11011;  // thumb, index, ring, little
  const sim::SimRecording r = sim::simulate(so);
  const HandModel m = fit({make_recording(r.meta, r.samples, "no_middle")}, FitOptions{});
  ASSERT_FALSE(m.has_finger(Finger::kMiddle));
  const ParameterVerdict* v = find_verdict(m, "hand.q_seg_imu");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->verdict, Verdict::kWeak) << v->reason;
  EXPECT_NE(v->reason.find("no middle finger"), std::string::npos) << v->reason;
  ASSERT_TRUE(m.uncertainty && m.uncertainty->hand_q_seg_imu_deg);
  const Vec3d sd = *m.uncertainty->hand_q_seg_imu_deg;
  // The error in the IMU's axes (as eval's calibration quality takes it) within 3 sd per axis.
  const Vec3d e =
      quat_log(Quatd(m.hand_q_seg_imu.conjugate() * r.truth.hand_q_seg_imu)) * kDegPerRad;
  for (int c = 0; c < 3; ++c) EXPECT_LT(std::abs(e[c]), 3.0 * sd[c]) << c << ": " << e.transpose();
  EXPECT_LT(e.norm(), 8.0) << e.transpose();
  EXPECT_GT(sd.norm(), 3.0) << sd.transpose();
  // The recording cut at 25 s, before the hand turns fast: no MCP centre is excited, the layout
  // rests on the priors alone, and the hand's heading is not determined (it came out 42-104 deg
  // off with "weak, sd 4 deg" on other subjects).
  std::vector<ImuSample> cut;
  for (const ImuSample& smp : r.samples)
    if (smp.t_ns - r.samples.front().t_ns < 25'000'000'000) cut.push_back(smp);
  const HandModel mc = fit({make_recording(r.meta, cut, "no_middle_cut")}, FitOptions{});
  v = find_verdict(mc, "hand.q_seg_imu");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->verdict, Verdict::kNotExcited) << v->reason;
  ASSERT_TRUE(mc.uncertainty && mc.uncertainty->hand_q_seg_imu_deg);
  EXPECT_GT(mc.uncertainty->hand_q_seg_imu_deg->norm(), 90.0);
}

TEST(Verdicts, NoAbductionMeansTheAbductionAxisIsNotExcited) {
  SyntheticOptions o;
  o.fingers = 0b00110;
  o.abduction = false;
  const HandModel truth = testing::synthetic_truth(o);
  const HandModel m = fit({testing::synthetic_recording(truth, o)}, FitOptions{});
  const ParameterVerdict* v = find_verdict(m, "fingers.index.joints.mcp.abduction_axis");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->verdict, Verdict::kNotExcited);
  EXPECT_NE(
      v->reason.find("no abduction in the recording: index mcp abduction axis not identified"),
      std::string::npos)
      << v->reason;
}

TEST(Verdicts, StaticHandLeavesRootCentresToThePrior) {
  SyntheticOptions o;
  o.fingers = 0b00110;
  o.hand_rotates = false;
  const HandModel truth = testing::synthetic_truth(o);
  const HandModel m = fit({testing::synthetic_recording(truth, o)}, FitOptions{});
  const ParameterVerdict* v = find_verdict(m, "fingers.index.root_centre_mm");
  ASSERT_NE(v, nullptr);
  EXPECT_NE(v->verdict, Verdict::kIdentified) << v->reason;
}

/// The RMS |Γ_H| (s⁻²) the accelerometer-offset verdict reports, or -1.
double reported_gamma_rms(const HandModel& m) {
  const ParameterVerdict* v = find_verdict(m, "intrinsics.acc_bias_m_s2");
  if (v == nullptr) return -1.0;
  const auto at = v->reason.find("RMS |Gamma_H| ");
  return at == std::string::npos ? -1.0 : std::atof(v->reason.c_str() + at + 14);
}

TEST(AccelerometerScale, TheFitWritesMatricesNearerTheChipsThanNone) {
  // SPEC §7's calibration as simulated (every chip with 1 % scale and 0.5° misalignment errors):
  // in the full bias model the fit also takes each finger IMU's accelerometer scale and
  // misalignment, the symmetric part S of its correction, and writes T = I + S with the bias in
  // the raw axes (corrected = T (raw - bias)). The written matrices are nearer the chips' than
  // the identity is, every finger IMU has its verdict, the hand IMU gets none, and the IMU
  // positions come out nearer the truth than without S.
  const testing::SimulatedCalibration c =
      testing::simulated_calibration(2, [](const io::Phase&) { return false; });
  const HandModel m = fit({c.labelled}, FitOptions{});
  FitOptions off;
  off.fit_acc_scale = false;
  off.uncertainty = false;
  const HandModel m0 = fit({c.labelled}, off);
  auto sym = [](const Mat3d& a) { return Mat3d(0.5 * (a + a.transpose())); };
  std::vector<double> fitted, none, bias, bias0;
  for (const auto& [s, t] : c.sim.truth.intrinsics) {
    ASSERT_TRUE(t.acc_scale_misalignment && t.acc_bias_m_s2) << sensor_name(s);
    ASSERT_TRUE(m.intrinsics.count(s) && m0.intrinsics.count(s)) << sensor_name(s);
    const ImuIntrinsics& in = m.intrinsics.at(s);
    if (s == kHandSensor) {
      EXPECT_FALSE(in.acc_scale_misalignment);
      EXPECT_EQ(find_verdict(m, "intrinsics.hand.acc_scale_misalignment"), nullptr);
      continue;
    }
    ASSERT_TRUE(in.acc_scale_misalignment && in.acc_bias_m_s2) << sensor_name(s);
    EXPECT_TRUE(in.acc_scale_misalignment->isApprox(in.acc_scale_misalignment->transpose()));
    fitted.push_back(sym(*in.acc_scale_misalignment - *t.acc_scale_misalignment).norm());
    none.push_back(sym(Mat3d::Identity() - *t.acc_scale_misalignment).norm());
    bias.push_back((*in.acc_bias_m_s2 - *t.acc_bias_m_s2).norm());
    bias0.push_back((*m0.intrinsics.at(s).acc_bias_m_s2 - *t.acc_bias_m_s2).norm());
    EXPECT_NE(find_verdict(m, "intrinsics." + sensor_name(s) + ".acc_scale_misalignment"), nullptr)
        << sensor_name(s);
  }
  ASSERT_EQ(fitted.size(), 15u);
  std::vector<double> p, p0;
  for (Finger f : kAllFingers)
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const Vec3d t = c.sim.truth.finger(f).segments[k].p_seg_imu_mm;
      p.push_back((m.finger(f).segments[k].p_seg_imu_mm - t).norm());
      p0.push_back((m0.finger(f).segments[k].p_seg_imu_mm - t).norm());
    }
  auto median_of = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  const double mf = median_of(fitted), mn = median_of(none), mb = median_of(bias),
               mb0 = median_of(bias0), mp = median_of(p), mp0 = median_of(p0);
  std::printf(
      "accelerometer matrix error median %.4f (identity %.4f); bias error median %.3f m/s^2 "
      "(%.3f without S); p_seg_imu error median %.2f mm (%.2f without S)\n",
      mf, mn, mb, mb0, mp, mp0);
  EXPECT_LT(mf, mn);
  EXPECT_LT(mb, mb0);
  EXPECT_LT(mp, mp0);
}

TEST(RootCentres, ASlowlyTurningHandGetsNoHandOffset) {
  // The synthetic recording's hand turns at 0.2-0.4 Hz: too slowly for the root lever arms to
  // tell the hand accelerometer's bias from the root centres, so the nuisance mode is kept (no
  // hand offset, no bias written) and the verdict says why.
  SyntheticOptions o;
  o.fingers = 0b00110;
  const HandModel truth = testing::synthetic_truth(o);
  const HandModel m = fit({testing::synthetic_recording(truth, o)}, FitOptions{});
  const ParameterVerdict* v = find_verdict(m, "intrinsics.acc_bias_m_s2");
  ASSERT_NE(v, nullptr);
  EXPECT_NE(v->reason.find("turned too slowly"), std::string::npos) << v->reason;
  const double gamma = reported_gamma_rms(m);
  EXPECT_GT(gamma, 0.0) << v->reason;
  EXPECT_LT(gamma, FitOptions{}.full_bias_min_gamma_s2) << v->reason;
  EXPECT_EQ(v->verdict, Verdict::kNotExcited);
  for (const auto& [s, in] : m.intrinsics) EXPECT_FALSE(in.acc_bias_m_s2) << sensor_name(s);
}

TEST(RootCentres, TheHandShakeLetsTheLeverArmsPlaceThem) {
  // SPEC §7's calibration as simulated (sensor errors, non-ideal joints) ends its free part
  // with a hand shake: the root joints' lever arms then see the root centres along and across
  // the hand far better than the regression prior knows them (seed 2: sd 1.4-2.6 mm against
  // 3.4-7.6), the fit takes the accelerometer offsets for the biases (the hand's included) and
  // writes them, and the errors lie within 3 reported sd. (Without
  // the shake every sd stays at 0.9 of the prior or more, test
  // Covariance.SystematicSensorErrorsAreInTheReportedSd.) The bound is 2/3 of the prior: since
  // the angular acceleration is a cubic Savitzky-Golay derivative
  // (DataOptions::angular_acc_half_window) its noise no longer counts as excitation, and the sd
  // across the hand (z) reads 0.59-0.61 of the prior where it read 0.56-0.59 with the central
  // difference, while the z errors of the ring and little MCP fell (−2.24 → −1.00 and −2.74 →
  // −1.25 mm; index 0.64 → 0.70), which the test asks for below.
  // The accelerometers' scale and misalignment are not fitted here (FitOptions::fit_acc_scale;
  // test AccelerometerScale.TheFitWritesMatricesNearerTheChipsThanNone): with those six more
  // parameters per IMU the root centres' sd rise to 0.70 of the prior along the middle MCP's y
  // (the errors stay within 3 sd) and the bound is about the shake, not about them.
  const testing::SimulatedCalibration c =
      testing::simulated_calibration(2, [](const io::Phase&) { return false; });
  FitOptions fo;
  fo.fit_acc_scale = false;
  const HandModel m = fit({c.labelled}, fo);
  ASSERT_TRUE(m.fit && m.uncertainty);
  const double gamma = reported_gamma_rms(m);
  EXPECT_GT(gamma, FitOptions{}.full_bias_min_gamma_s2);
  const ParameterVerdict* v = find_verdict(m, "intrinsics.acc_bias_m_s2");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->verdict, Verdict::kIdentified) << v->reason;
  EXPECT_NE(v->reason.find("turned fast enough"), std::string::npos) << v->reason;
  // The biases are then written, and nearer the truth than none (the fit's own figure: 0.118
  // against 0.159 m/s² per IMU over seeds 1-15).
  std::vector<double> fitted, uncorrected;
  for (const auto& [s, in] : m.intrinsics) {
    if (!in.acc_bias_m_s2) continue;
    const Vec3d truth_b = c.sim.truth.intrinsics.at(s).acc_bias_m_s2.value_or(Vec3d::Zero());
    fitted.push_back((*in.acc_bias_m_s2 - truth_b).norm());
    uncorrected.push_back(truth_b.norm());
  }
  ASSERT_EQ(fitted.size(), 16u);
  std::sort(fitted.begin(), fitted.end());
  std::sort(uncorrected.begin(), uncorrected.end());
  std::printf("accelerometer bias error median %.3f m/s^2, uncorrected %.3f\n", fitted[8],
              uncorrected[8]);
  EXPECT_LT(fitted[8], uncorrected[8]);
  double z_ss = 0.0;  // the index, ring and little MCP centres across the hand
  for (Finger f : kAllFingers) {
    const Vec3d err = m.finger(f).root_centre_mm - c.sim.truth.finger(f).root_centre_mm;
    const Vec3d sd = *m.uncertainty->fingers[static_cast<int>(f)]->root_centre_mm;
    if (f == Finger::kIndex || f == Finger::kRing || f == Finger::kLittle)
      z_ss += err.z() * err.z();
    const Vec3d prior = root_centre_sd_mm(f, FitOptions{}.prior_dims);
    std::printf(
        "%s root centre error [%.2f %.2f %.2f] mm, sd [%.2f %.2f %.2f], prior sd "
        "[%.2f %.2f %.2f]\n",
        finger_name(f).data(), err[0], err[1], err[2], sd[0], sd[1], sd[2], prior[0], prior[1],
        prior[2]);
    for (int i = 0; i < 3; ++i) {
      if (f == Finger::kMiddle && i == 2) continue;  // 0 by H's definition
      EXPECT_LT(std::abs(err[i]), 3.0 * sd[i]) << finger_name(f) << " axis " << i;
      // Along the hand (y) and across it (z); the dorsal x's prior is narrow (2 mm) already.
      if (i > 0) {
        EXPECT_LT(sd[i], (2.0 / 3.0) * prior[i]) << finger_name(f) << " axis " << i;
      }
    }
  }
  // Across the hand the lever arms now place those three centres to 1.0 mm RMS (2.1 mm with the
  // central difference's angular acceleration, whose noise shrank the lever arms).
  const double z_rms = std::sqrt(z_ss / 3.0);
  std::printf("index, ring, little MCP z error RMS %.2f mm\n", z_rms);
  EXPECT_LT(z_rms, 1.5);
  std::printf("RMS |Gamma_H| %.1f s^-2\n", gamma);
}

TEST(Paper, FlatAxisExactAndGeometryFromTheRegression) {
  SyntheticOptions o;
  const HandModel truth = testing::synthetic_truth(o);
  const CalibRecording rec = testing::synthetic_recording(truth, o);
  FitOptions fo;
  fo.method = Method::kPaper;
  const HandModel m = fit({rec}, fo);
  ASSERT_TRUE(m.fit.has_value());
  EXPECT_EQ(m.fit->method, "paper");
  // The dorsal axis is exact (flat pose); the flexion axis from the gyroscope's principal axis
  // is within a few degrees for the segments that flex about one axis relative to a turning
  // hand only approximately.
  for (Finger f : kAllFingers)
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const Quatd qa = m.finger(f).segments[k].q_seg_imu,
                  qb = truth.finger(f).segments[k].q_seg_imu;
      const Vec3d xa = qa.conjugate() * Vec3d::UnitX(), xb = qb.conjugate() * Vec3d::UnitX();
      EXPECT_LT(std::acos(std::min(1.0, xa.dot(xb))) * kDegPerRad, 1e-5) << segment_name(f, k);
    }
  EXPECT_TRUE(validate(m).empty());
}

// The soft tissue's neighbour terms (FitOptions::neighbour_tissue_sigma): on exact data whose
// medial IMUs turn on their segments with the DIP (IP) flexion (0.02 rad/rad per axis; the
// joints flex with a lag that varies their ratio), the medial segments' axes, which come from
// the PIP, where that turning is the child's neighbour term, must lose at least a third of
// their q_seg_imu error (the mean over the five) with the terms. Measured: 0.135 against
// 0.616°.
TEST(SoftTissue, TheNeighbourTermsTakeTheNextJointsTissueOutOfTheAxes) {
  SyntheticOptions o;
  o.seed = 7;
  o.medial_tissue_sd = 0.02;
  const HandModel truth = testing::synthetic_truth(o);
  const CalibRecording rec = testing::synthetic_recording(truth, o);
  FitOptions fo;
  fo.flat_sigma_rad = 1e-8;
  fo.systematic_in_covariance = false;
  ASSERT_GT(fo.neighbour_tissue_sigma, 0.0);
  FitOptions off = fo;
  off.neighbour_tissue_sigma = 0.0;
  auto medial_error = [&](const HandModel& m) {
    double sum = 0.0;
    for (Finger f : kAllFingers)
      sum += angle_deg(m.finger(f).segments[1].q_seg_imu, truth.finger(f).segments[1].q_seg_imu);
    return sum / kNumFingers;
  };
  const double with = medial_error(fit({rec}, fo)), without = medial_error(fit({rec}, off));
  std::printf("medial q_seg_imu error, mean: with the terms %.3f deg, without %.3f\n", with,
              without);
  EXPECT_LT(with, 2.0 / 3.0 * without);
}

}  // namespace
}  // namespace handkin::calib
