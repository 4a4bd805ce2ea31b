// The pinch step (pinch.h): fingertip lengths and the thumb CMC centre from the `contact`
// phases, on noise-free simulated calibration recordings with joints that are the model's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "handkin/calib/calibration.h"
#include "handkin/calib/data.h"
#include "handkin/calib/pinch.h"
#include "handkin/sim/simulator.h"
#include "simulated.h"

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

TEST(Pinch, FitPlacesTheThumbCmcFromTheContactsAndSaysSo) {
  // A simulated glove (sensor errors, non-ideal joints), all fingers (the middle MCP fixes H).
  sim::SimOptions so;
  so.protocol = "calibration";
  so.seed = 6;
  const sim::SimRecording sr = sim::simulate(so);
  const CalibRecording rec = make_recording(sr.meta, sr.samples, "sim");
  FitOptions with;
  FitOptions without;
  without.pinch_root_centres = false;
  const HandModel a = fit({rec}, with);
  const HandModel b = fit({rec}, without);
  const Vec3d truth = sr.truth.finger(Finger::kThumb).root_centre_mm;
  const double err_with = (a.finger(Finger::kThumb).root_centre_mm - truth).norm();
  const double err_without = (b.finger(Finger::kThumb).root_centre_mm - truth).norm();
  std::printf("thumb cmc centre error: %.2f mm with the pinch, %.2f mm without\n", err_with,
              err_without);
  EXPECT_LT(err_with, err_without);
  // The index MCP is held by the pinch step.
  EXPECT_EQ(a.finger(Finger::kIndex).root_centre_mm, b.finger(Finger::kIndex).root_centre_mm);
  ASSERT_TRUE(a.fit && a.uncertainty);
  bool said = false;
  for (const ParameterVerdict& v : a.fit->verdicts)
    if (v.parameter == "fingers.thumb.root_centre_mm")
      said = v.reason.find("pinch contacts") != std::string::npos;
  EXPECT_TRUE(said);
  // Its sd includes the index MCP centre's, against which the contacts place it.
  const auto& ut = a.uncertainty->fingers[static_cast<int>(Finger::kThumb)];
  const auto& ui = a.uncertainty->fingers[static_cast<int>(Finger::kIndex)];
  ASSERT_TRUE(ut && ui && ut->root_centre_mm && ui->root_centre_mm);
  for (int k = 0; k < 3; ++k) EXPECT_GE((*ut->root_centre_mm)[k], (*ui->root_centre_mm)[k]);
}

/// The simulated calibration of `seed`, and the same without its `contact` phases.
testing::SimulatedCalibration without_contacts(int seed) {
  return testing::simulated_calibration(seed,
                                        [](const io::Phase& p) { return p.label == "contact"; });
}

TEST(Pinch, ContactsWithoutLabelsAreFoundByTheModel) {
  // The three pinches of the calibration, found with the true chain and fingertips 10 mm too
  // long or too short (the regression's tips are 10-20 mm apart at a contact): each detected
  // span lies within a labelled contact but for 0.2 s, covers 80 % of it, and nothing else is
  // taken for one (the tips pass each other, come near in the fist).
  const testing::SimulatedCalibration w = without_contacts(6);
  const std::vector<PhaseSpan> labels = w.labelled.spans("contact");
  ASSERT_EQ(labels.size(), 3u);
  const HandModel& m = w.sim.truth;
  const std::array<double, 2> tips{tip_length(m, Finger::kThumb), tip_length(m, Finger::kIndex)};
  const std::size_t slack = static_cast<std::size_t>(0.2 / w.unlabelled.dt_s);
  for (double off : {-10.0, 10.0}) {
    const std::vector<PhaseSpan> found =
        detect_contacts(w.unlabelled, m, {tips[0] + off, tips[1] + off});
    ASSERT_EQ(found.size(), labels.size()) << "tips off by " << off << " mm";
    for (std::size_t i = 0; i < found.size(); ++i) {
      EXPECT_EQ(found[i].label, "contact");
      EXPECT_GE(found[i].begin + slack, labels[i].begin);
      EXPECT_LE(found[i].end, labels[i].end + slack);
      const std::size_t b = std::max(found[i].begin, labels[i].begin);
      const std::size_t e = std::min(found[i].end, labels[i].end);
      EXPECT_GT(static_cast<double>(e - b),
                0.8 * static_cast<double>(labels[i].end - labels[i].begin));
    }
  }
}

TEST(Pinch, FitWithoutContactLabelsPlacesTheThumbCmcAsWithThem) {
  // Without the contacts the thumb CMC centre is the prior's (10 mm off on seed 1); the detected
  // contacts give the labelled fit's to within 0.5 mm, and the verdict says where it came from.
  const testing::SimulatedCalibration w = without_contacts(1);
  const HandModel a = fit({w.labelled}, FitOptions{});
  const HandModel b = fit({w.unlabelled}, FitOptions{});
  const Vec3d ca = a.finger(Finger::kThumb).root_centre_mm;
  const Vec3d cb = b.finger(Finger::kThumb).root_centre_mm;
  EXPECT_LT((ca - cb).norm(), 0.5)
      << "labelled " << ca.transpose() << ", detected " << cb.transpose();
  EXPECT_NEAR(tip_length(a, Finger::kThumb), tip_length(b, Finger::kThumb), 0.5);
  EXPECT_NEAR(tip_length(a, Finger::kIndex), tip_length(b, Finger::kIndex), 0.5);
  ASSERT_TRUE(b.fit);
  bool said = false;
  for (const ParameterVerdict& v : b.fit->verdicts)
    if (v.parameter == "fingers.thumb.root_centre_mm")
      said = v.reason.find("3 detected pinch contacts") != std::string::npos;
  EXPECT_TRUE(said);
}

}  // namespace
}  // namespace handkin::calib
