// A bench calibration of the chips (FitOptions::chips, `handkin fit --chip-calibration`): T is
// applied to every raw gyroscope and accelerometer sample before anything else, the biases are
// written back in the raw frame (T⁻¹ b), the matrices are written to the model, and identity
// matrices change nothing but the matrices written.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "handkin/calib/calibration.h"
#include "handkin/calib/data.h"
#include "handkin/io/errors.h"
#include "handkin/io/model_yaml.h"
#include "handkin/sim/simulator.h"

namespace handkin::calib {
namespace {

sim::SimRecording simulated_calibration(std::uint64_t seed, unsigned fingers = 0x1f) {
  sim::SimOptions so;
  so.protocol = "calibration";
  so.seed = seed;
  so.fingers = fingers;
  return sim::simulate(so);
}

/// The truth's matrices of every sensor, as a bench calibration would give them.
std::map<SensorId, ImuIntrinsics> chips_of(const HandModel& truth) {
  std::map<SensorId, ImuIntrinsics> chips;
  for (const auto& [s, in] : truth.intrinsics) {
    if (!in.gyr_scale_misalignment && !in.acc_scale_misalignment) continue;
    chips[s].gyr_scale_misalignment = in.gyr_scale_misalignment;
    chips[s].acc_scale_misalignment = in.acc_scale_misalignment;
  }
  return chips;
}

TEST(ChipCalibration, AppliedToTheRawSamplesGridAndRestBias) {
  const sim::SimRecording sr = simulated_calibration(3);
  const CalibRecording plain = make_recording(sr.meta, sr.samples, "sim");
  // A chip's T is close to I (1-3 % scale, 0.5-1° misalignment): the rests stay rests.
  Mat3d T;
  T << 1.03, 0.01, 0.0, -0.015, 0.98, 0.02, 0.0, 0.012, 1.01;
  std::map<SensorId, ImuIntrinsics> chips;
  chips[kHandSensor].gyr_scale_misalignment = T;
  chips[kHandSensor].acc_scale_misalignment = T.transpose();
  CalibRecording rec = plain;
  apply_chip_calibration(rec, chips);
  EXPECT_TRUE(rec.chip_calibrated);
  const RawSensor &a = plain.raw[kHandSensor], &b = rec.raw[kHandSensor];
  ASSERT_EQ(a.gyr.v.size(), b.gyr.v.size());
  for (std::size_t i = 0; i < a.gyr.v.size(); i += 97)
    EXPECT_LT((b.gyr.v[i] - T * a.gyr.v[i]).norm(), 1e-12);
  for (std::size_t i = 0; i < a.acc.v.size(); i += 97)
    EXPECT_LT((b.acc.v[i] - T.transpose() * a.acc.v[i]).norm(), 1e-12);
  // Magnetometer and the other sensors untouched.
  EXPECT_EQ(a.mag.v, b.mag.v);
  const SensorId ip = *parse_sensor_name("index_proximal");
  EXPECT_EQ(plain.raw[ip].gyr.v, rec.raw[ip].gyr.v);
  // The grid is linear in the raw samples, and so is the rest bias (same phases: the rests are
  // detected on the corrected data, here with the same result).
  ASSERT_EQ(rec.size, plain.size);
  ASSERT_EQ(rec.phases.size(), plain.phases.size());
  ASSERT_TRUE(rec.gyr_bias_rad_s[kHandSensor] && plain.gyr_bias_rad_s[kHandSensor]);
  EXPECT_LT((*rec.gyr_bias_rad_s[kHandSensor] - T * *plain.gyr_bias_rad_s[kHandSensor]).norm(),
            1e-12);
  for (std::size_t n = 0; n < rec.size; n += 101) {
    EXPECT_LT((rec.sensors[kHandSensor].gyr_rad_s[n] - T * plain.sensors[kHandSensor].gyr_rad_s[n])
                  .norm(),
              1e-9);
    EXPECT_LT((rec.sensors[kHandSensor].acc_m_s2[n] -
               T.transpose() * plain.sensors[kHandSensor].acc_m_s2[n])
                  .norm(),
              1e-9);
  }
  // Applying twice is applying once.
  CalibRecording again = rec;
  apply_chip_calibration(again, chips);
  EXPECT_EQ(again.raw[kHandSensor].gyr.v, rec.raw[kHandSensor].gyr.v);
  // A second, different calibration is refused, not skipped.
  std::map<SensorId, ImuIntrinsics> other = chips;
  other.begin()->second.gyr_scale_misalignment = Mat3d::Identity();
  EXPECT_THROW(apply_chip_calibration(again, other), io::InputError);
  EXPECT_EQ(again.raw[kHandSensor].gyr.v, rec.raw[kHandSensor].gyr.v);
}

TEST(ChipCalibration, IdentityMatricesChangeNothingButTheMatricesWritten) {
  const sim::SimRecording sr = simulated_calibration(4, 0x2);  // index only: fast
  const CalibRecording rec = make_recording(sr.meta, sr.samples, "sim");
  FitOptions fo;
  fo.acc_bias_full_model = true;  // the accelerometer bias is written too
  // A chip with a bench matrix gets no fitted scale (FitOptions::fit_acc_scale): the fit without
  // chips to compare with does not fit it either.
  FitOptions no_scale = fo;
  no_scale.fit_acc_scale = false;
  const HandModel m0 = fit({rec}, no_scale);
  std::map<SensorId, ImuIntrinsics> chips;
  for (SensorId s = 0; s < kNumSensors; ++s) {
    if (!rec.has_sensor(s)) continue;
    chips[s].gyr_scale_misalignment = Mat3d::Identity();
    chips[s].acc_scale_misalignment = Mat3d::Identity();
  }
  fo.chips = chips;
  HandModel m1 = fit({rec}, fo);
  ASSERT_TRUE(m0.uncertainty && m1.uncertainty);
  int biases = 0;
  for (const auto& [s, chip] : chips) {
    ASSERT_TRUE(m1.intrinsics.count(s));
    ImuIntrinsics& in = m1.intrinsics.at(s);
    ASSERT_TRUE(in.gyr_scale_misalignment && in.acc_scale_misalignment) << sensor_name(s);
    EXPECT_EQ(*in.gyr_scale_misalignment, Mat3d::Identity());
    EXPECT_EQ(*in.acc_scale_misalignment, Mat3d::Identity());
    in.gyr_scale_misalignment.reset();
    in.acc_scale_misalignment.reset();
    // The sd goes through √diag(T⁻¹ diag(sd²) T⁻ᵀ): equal to rounding.
    auto& u1 = m1.uncertainty->intrinsics;
    const auto& u0 = m0.uncertainty->intrinsics;
    if (!u0.count(s)) continue;
    for (auto member :
         {&IntrinsicsUncertainty::gyr_bias_rad_s, &IntrinsicsUncertainty::acc_bias_m_s2}) {
      const auto &a = u0.at(s).*member, &b = u1.at(s).*member;
      ASSERT_EQ(a.has_value(), b.has_value());
      if (!a) continue;
      ++biases;
      for (int c = 0; c < 3; ++c) EXPECT_NEAR((*b)[c], (*a)[c], 1e-12 * std::abs((*a)[c]));
      u1.at(s).*member = a;
    }
  }
  EXPECT_GE(biases, 8);  // gyroscope and accelerometer sd of the 4 IMUs
  // Everything else bitwise (the writer prints the shortest round-trip digits).
  EXPECT_EQ(io::model_to_yaml(m1), io::model_to_yaml(m0));
}

TEST(ChipCalibration, TruthMatricesGiveTheRawFrameGyroscopeBias) {
  const sim::SimRecording sr = simulated_calibration(2);
  const CalibRecording rec = make_recording(sr.meta, sr.samples, "sim");
  FitOptions fo;
  const HandModel m0 = fit({rec}, fo);
  fo.chips = chips_of(sr.truth);
  ASSERT_GE(fo.chips.size(), 16u);
  const HandModel m1 = fit({rec}, fo);
  double worst0 = 0.0, worst1 = 0.0, sum0 = 0.0, sum1 = 0.0;
  int n = 0;
  for (const auto& [s, t] : sr.truth.intrinsics) {
    if (!t.gyr_bias_rad_s) continue;
    ASSERT_TRUE(m1.intrinsics.count(s) && m0.intrinsics.count(s)) << sensor_name(s);
    const ImuIntrinsics &a = m0.intrinsics.at(s), &b = m1.intrinsics.at(s);
    ASSERT_TRUE(a.gyr_bias_rad_s && b.gyr_bias_rad_s) << sensor_name(s);
    // The matrices are written as given.
    ASSERT_TRUE(b.gyr_scale_misalignment && b.acc_scale_misalignment);
    EXPECT_EQ(*b.gyr_scale_misalignment, *t.gyr_scale_misalignment);
    EXPECT_EQ(*b.acc_scale_misalignment, *t.acc_scale_misalignment);
    // Without chips the fit writes no gyroscope matrix, and an accelerometer matrix (its fitted
    // scale and misalignment, FitOptions::fit_acc_scale) for the finger IMUs only.
    EXPECT_FALSE(a.gyr_scale_misalignment);
    EXPECT_EQ(a.acc_scale_misalignment.has_value(), s != kHandSensor) << sensor_name(s);
    const double e0 = (*a.gyr_bias_rad_s - *t.gyr_bias_rad_s).norm();
    const double e1 = (*b.gyr_bias_rad_s - *t.gyr_bias_rad_s).norm();
    worst0 = std::max(worst0, e0);
    worst1 = std::max(worst1, e1);
    sum0 += e0 * e0;
    sum1 += e1 * e1;
    ++n;
    // Within 3 of its reported sd per axis (the sd transformed with T⁻¹).
    ASSERT_TRUE(m1.uncertainty && m1.uncertainty->intrinsics.count(s));
    const Vec3d sd = *m1.uncertainty->intrinsics.at(s).gyr_bias_rad_s;
    for (int c = 0; c < 3; ++c)
      EXPECT_LE(std::abs((*b.gyr_bias_rad_s - *t.gyr_bias_rad_s)[c]), 3.0 * sd[c] + 1e-5)
          << sensor_name(s) << " axis " << c;
  }
  ASSERT_EQ(n, 16);
  const double rms0 = std::sqrt(sum0 / n), rms1 = std::sqrt(sum1 / n);
  // At rest the raw rate is the raw-frame bias whatever T is, so T⁻¹ (T b) gives it back: as
  // close as without the matrices (to the rounding of the rest detection on corrected data).
  EXPECT_LE(rms1, rms0 * 1.001 + 1e-7) << "rms without " << rms0;
  EXPECT_LT(worst1, 2e-3) << "worst without " << worst0;
  std::printf(
      "gyroscope bias error rms / worst: with the truth's matrices %.2e / %.2e rad/s, "
      "without %.2e / %.2e rad/s\n",
      rms1, worst1, rms0, worst0);
}

}  // namespace
}  // namespace handkin::calib
