// The pinch step (pinch.h): fingertip lengths and the thumb CMC centre from the `contact`
// phases, on noise-free simulated calibration recordings with joints that are the model's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "handkin/calib/data.h"
#include "handkin/calib/pinch.h"
#include "handkin/sim/simulator.h"

namespace handkin::calib {
namespace {

struct Exact {
  sim::SimRecording sim;
  CalibRecording rec;
};

const Exact& exact_recording() {
  static const Exact e = [] {
    sim::SimOptions so;
    so.protocol = "calibration";
    so.seed = 5;
    so.fingers = 0x3;  // thumb and index
    so.sensor_errors = false;
    so.ideal_joints = true;
    Exact x;
    x.sim = sim::simulate(so);
    x.rec = make_recording(x.sim.meta, x.sim.samples, "sim");
    return x;
  }();
  return e;
}

double tip_length(const HandModel& m, Finger f) {
  return m.finger(f).segments[2].next_centre_mm.norm();
}

TEST(Pinch, FingertipLengthsFromTheContactsOfExactData) {
  const Exact& e = exact_recording();
  const HandModel& truth = e.sim.truth;
  const std::array<double, 2> true_mm{tip_length(truth, Finger::kThumb),
                                      tip_length(truth, Finger::kIndex)};
  // Priors 6 mm off and wide: the contacts alone decide.
  const std::array<double, 2> prior{true_mm[0] + 6.0, true_mm[1] - 6.0};
  const auto fit = fit_pinch_tips({e.rec}, truth, prior, {1e3, 1e3});
  ASSERT_TRUE(fit);
  EXPECT_GE(fit->contacts, 1);
  std::printf("tips: thumb %.5f (true %.5f), index %.5f (true %.5f) mm, contact RMS %.5f mm\n",
              fit->tip_mm[0], true_mm[0], fit->tip_mm[1], true_mm[1], fit->residual_rms_mm);
  // Exact to the strapdown's integration error (noise-free rates at 200 Hz).
  EXPECT_NEAR(fit->tip_mm[0], true_mm[0], 0.01);
  EXPECT_NEAR(fit->tip_mm[1], true_mm[1], 0.01);
  EXPECT_LT(fit->residual_rms_mm, 0.01);
  EXPECT_TRUE(fit->consistent);
  EXPECT_FALSE(fit->cmc_fitted);
}

TEST(Pinch, ThumbCmcCentreShiftRecovered) {
  const Exact& e = exact_recording();
  const HandModel& truth = e.sim.truth;
  HandModel wrong = truth;
  const Vec3d offset(2.0, -4.0, 3.0);
  wrong.finger(Finger::kThumb).root_centre_mm += offset;
  const std::array<double, 2> true_mm{tip_length(truth, Finger::kThumb),
                                      tip_length(truth, Finger::kIndex)};
  // Lengths held at the truth by tight priors; the CMC's prior wide.
  const auto fit = fit_pinch_tips({e.rec}, wrong, true_mm, {1e-3, 1e-3}, 3.0, Vec3d(1e3, 1e3, 1e3));
  ASSERT_TRUE(fit);
  ASSERT_TRUE(fit->cmc_fitted);
  std::printf("cmc shift [%.5f %.5f %.5f] mm (expected [%.1f %.1f %.1f])\n", fit->cmc_shift_mm.x(),
              fit->cmc_shift_mm.y(), fit->cmc_shift_mm.z(), -offset.x(), -offset.y(), -offset.z());
  EXPECT_LT((fit->cmc_shift_mm + offset).norm(), 0.01);
  EXPECT_TRUE(fit->consistent);
  // Without the CMC unknown the same contacts cannot be met.
  const auto held = fit_pinch_tips({e.rec}, wrong, true_mm, {1e-3, 1e-3});
  ASSERT_TRUE(held);
  EXPECT_GT(held->residual_rms_mm, 3.0);
}

TEST(Pinch, CmcShiftBeyondThreePriorSdIsInconsistent) {
  const Exact& e = exact_recording();
  HandModel wrong = e.sim.truth;
  wrong.finger(Finger::kThumb).root_centre_mm += Vec3d(0.0, 20.0, 0.0);
  const std::array<double, 2> true_mm{tip_length(e.sim.truth, Finger::kThumb),
                                      tip_length(e.sim.truth, Finger::kIndex)};
  // A 20 mm shift against a 5 mm prior: the contacts pull the CMC more than 3 sd away.
  const auto fit = fit_pinch_tips({e.rec}, wrong, true_mm, {1e-3, 1e-3}, 3.0, Vec3d(5, 5, 5));
  ASSERT_TRUE(fit);
  ASSERT_TRUE(fit->cmc_fitted);
  EXPECT_GT(std::abs(fit->cmc_shift_mm.y()), 15.0);
  EXPECT_FALSE(fit->consistent);
  // The same shift within its prior's reach is consistent.
  const auto loose = fit_pinch_tips({e.rec}, wrong, true_mm, {1e-3, 1e-3}, 3.0, Vec3d(10, 10, 10));
  ASSERT_TRUE(loose);
  EXPECT_TRUE(loose->consistent);
}

}  // namespace
}  // namespace handkin::calib
