// HandEstimator on noise-free synthetic motion (synthetic_motion.h): tracked almost exactly,
// streaming equals batch, split-and-resume equals one run, magnetometer-free, clipping,
// hand-only recordings.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>

#include "handkin/estimator/hand_estimator.h"
#include "synthetic_motion.h"

namespace handkin {
namespace {

struct TipError {
  double rms_mm = 0;
  double max_mm = 0;
  int rows = 0;
};

TipError tip_error(const std::vector<HandEstimate>& rows, const test::SynthTruth& truth, Finger f,
                   double from_s = 0.0, double to_s = 1e9) {
  TipError e;
  double sum = 0;
  std::size_t it = 0;
  for (const auto& r : rows) {
    while (it < truth.t_ns.size() && truth.t_ns[it] < r.t_ns) ++it;
    if (it == truth.t_ns.size() || truth.t_ns[it] != r.t_ns) continue;
    const double t = (r.t_ns - truth.t_ns[0]) * 1e-9;
    if (t < from_s || t > to_s) continue;
    const auto& fe = r.fingers[static_cast<int>(f)];
    if (!fe.valid) {
      e.max_mm = 1e9;
      continue;
    }
    const double d = (fe.tip_mm - truth.tip_mm[it][static_cast<int>(f)]).norm();
    sum += d * d;
    e.max_mm = std::max(e.max_mm, d);
    ++e.rows;
  }
  e.rms_mm = e.rows ? std::sqrt(sum / e.rows) : 1e9;
  return e;
}

/// The defaults without the abduction prior at the MCP: the prior is a deliberate pull toward
/// the neutral, so with noise-free data of abducting fingers it is the one inexact term. The
/// exactness tests below run without it; AbductionPriorCostIsBounded measures its cost.
EstimatorParams exact_params() {
  EstimatorParams p;
  p.finger.mcp_abd_sigma_deg = 0.0;
  p.finger.magfree_abd_sigma_deg = 0.0;
  return p;
}

TEST(HandEstimator, NoiseFreeSyntheticMotionIsTrackedAlmostExactly) {
  const HandModel model = test::synth_model();
  test::SynthOptions o;
  o.duration_s = 4.0;
  test::SynthTruth truth;
  const auto samples = test::synth_samples(model, o, &truth);
  HandEstimator est(model, exact_params());
  const auto rows = test::run_all(est, samples);
  ASSERT_EQ(rows.size(), truth.t_ns.size());
  for (Finger f : kAllFingers) {
    const TipError e = tip_error(rows, truth, f);
    EXPECT_LT(e.rms_mm, 0.5) << finger_name(f) << " max " << e.max_mm;
    EXPECT_LT(e.max_mm, 2.0) << finger_name(f);
  }
}

TEST(HandEstimator, MagnetometerFreeKeepsTracking) {
  const HandModel model = test::synth_model();
  test::SynthOptions o;
  o.duration_s = 4.0;
  o.magnetometers = false;
  test::SynthTruth truth;
  const auto samples = test::synth_samples(model, o, &truth);
  HandEstimator est(model, exact_params());
  const auto rows = test::run_all(est, samples);
  for (Finger f : kAllFingers) EXPECT_LT(tip_error(rows, truth, f).rms_mm, 0.5) << finger_name(f);
}

// The abduction prior's cost where it is wrong: the noise-free synthetic fingers abduct
// +-10 deg (thumb MCP 0) all the time, and the prior pulls toward 0. Bounded, with and without
// magnetometers (measured 0.67-1.32 mm with, up to 2.17 mm without; < 0.5 mm without the
// prior, tests above).
TEST(HandEstimator, AbductionPriorCostIsBounded) {
  const HandModel model = test::synth_model();
  for (bool mags : {true, false}) {
    test::SynthOptions o;
    o.duration_s = 4.0;
    o.magnetometers = mags;
    test::SynthTruth truth;
    const auto samples = test::synth_samples(model, o, &truth);
    HandEstimator est(model, EstimatorParams{});
    const auto rows = test::run_all(est, samples);
    for (Finger f : kAllFingers) {
      const TipError e = tip_error(rows, truth, f);
      EXPECT_LT(e.rms_mm, 2.5) << finger_name(f) << (mags ? "" : " magnetometer-free");
      std::printf("%s%s: tip %.2f mm RMS with the abduction prior\n", finger_name(f).data(),
                  mags ? "" : " (no magnetometers)", e.rms_mm);
    }
  }
}

TEST(HandEstimator, StreamingEqualsBatch) {
  const HandModel model = test::synth_model();
  test::SynthOptions o;
  o.duration_s = 1.0;
  const auto samples = test::synth_samples(model, o, nullptr);
  HandEstimator streaming(model, EstimatorParams{});
  const auto a = test::run_all(streaming, samples);
  HandEstimator batch(model, EstimatorParams{});
  for (const auto& s : samples) batch.push(s);  // no pop until the end
  batch.finish();
  std::vector<double> va(batch.columns().size()), vb(batch.columns().size());
  HandEstimate e;
  std::size_t i = 0;
  while (batch.pop(&e)) {
    ASSERT_LT(i, a.size());
    streaming.values(a[i], va.data());
    batch.values(e, vb.data());
    for (std::size_t c = 0; c < va.size(); ++c) {
      if (std::isnan(va[c])) {
        EXPECT_TRUE(std::isnan(vb[c]));
      } else {
        EXPECT_EQ(va[c], vb[c]) << batch.columns()[c] << " row " << i;
      }
    }
    ++i;
  }
  EXPECT_EQ(i, a.size());
}

TEST(HandEstimator, SplitAndResumeEqualsOneRun) {
  const HandModel model = test::synth_model();
  test::SynthOptions o;
  o.duration_s = 1.5;
  const auto samples = test::synth_samples(model, o, nullptr);
  HandEstimator one(model, EstimatorParams{});
  const auto full = test::run_all(one, samples);
  // Split in the middle of an instant (odd index), resume in a fresh estimator.
  const std::size_t cut = samples.size() / 2 + 3;
  std::vector<HandEstimate> rows;
  HandEstimate e;
  HandEstimatorState st;
  {
    HandEstimator first(model, EstimatorParams{});
    for (std::size_t i = 0; i < cut; ++i) {
      first.push(samples[i]);
      while (first.pop(&e)) rows.push_back(e);
    }
    st = first.state();
  }
  HandEstimator second(model, EstimatorParams{});
  second.set_state(st);
  for (std::size_t i = cut; i < samples.size(); ++i) {
    second.push(samples[i]);
    while (second.pop(&e)) rows.push_back(e);
  }
  second.finish();
  while (second.pop(&e)) rows.push_back(e);
  ASSERT_EQ(rows.size(), full.size());
  std::vector<double> va(one.columns().size()), vb(one.columns().size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    one.values(full[i], va.data());
    second.values(rows[i], vb.data());
    for (std::size_t c = 0; c < va.size(); ++c) {
      ASSERT_EQ(std::isnan(va[c]), std::isnan(vb[c])) << one.columns()[c] << " row " << i;
      if (!std::isnan(va[c])) {
        ASSERT_EQ(va[c], vb[c]) << one.columns()[c] << " row " << i;
      }
    }
  }
}

TEST(HandEstimator, RecoversFromGyroscopeClipping) {
  const HandModel model = test::synth_model();
  test::SynthOptions o;
  o.duration_s = 4.0;
  o.rate_scale = 2.0;
  test::SynthTruth truth;
  auto samples = test::synth_samples(model, o, &truth);
  // Clip every gyroscope at 4 rad/s between 1.0 s and 1.6 s (the rest is unclipped).
  const double range = 4.0;
  const std::int64_t t0 = samples.front().t_ns;
  int clipped = 0;
  for (auto& s : samples) {
    const double t = (s.t_ns - t0) * 1e-9;
    if (t < 1.0 || t > 1.6 || !s.has_gyr) continue;
    for (int i = 0; i < 3; ++i) {
      if (std::abs(s.gyr_rad_s[i]) > range) ++clipped;
      s.gyr_rad_s[i] = std::clamp(s.gyr_rad_s[i], -range, range);
    }
  }
  ASSERT_GT(clipped, 50);
  RecordingInfo info;
  info.gyr_range_dps = range * kDegPerRad * 1.0001;
  HandEstimator est(model, exact_params(), info);
  const auto rows = test::run_all(est, samples);
  int flagged = 0;
  for (const auto& r : rows) flagged += r.fingers[1].gyr_clipped;
  EXPECT_GT(flagged, 10);
  for (Finger f : kAllFingers) {
    // Within a second of unclipped data the estimate is back.
    const TipError late = tip_error(rows, truth, f, 2.6, 4.0);
    EXPECT_LT(late.rms_mm, 2.0) << finger_name(f) << " max " << late.max_mm;
  }
}

TEST(HandEstimator, HandOnlyRecordingGivesRowsWithoutFingers) {
  const HandModel model = test::synth_model();
  test::SynthOptions o;
  o.duration_s = 1.0;
  auto samples = test::synth_samples(model, o, nullptr);
  std::vector<ImuSample> hand_only;
  for (const auto& s : samples)
    if (s.sensor == kHandSensor) hand_only.push_back(s);
  HandEstimator est(model, EstimatorParams{});
  const auto rows = test::run_all(est, hand_only);
  EXPECT_EQ(rows.size(), 200u);
  for (const auto& r : rows)
    for (const auto& f : r.fingers) EXPECT_FALSE(f.valid);
}

TEST(HandEstimator, RejectsTimeGoingBackwardsAndDuplicateChannels) {
  const HandModel model = test::synth_model();
  HandEstimator est(model, EstimatorParams{});
  ImuSample s;
  s.t_ns = 1000;
  s.has_gyr = true;
  est.push(s);
  EXPECT_THROW(est.push(s), std::invalid_argument);  // gyr twice at one instant
  s.t_ns = 500;
  EXPECT_THROW(est.push(s), std::invalid_argument);
}

}  // namespace
}  // namespace handkin

namespace handkin {
namespace {

// Both covariance updates (Joseph and the symmetric short form) track the noise-free motion and
// keep every finger's covariance symmetric positive definite.
class CovarianceForm : public ::testing::TestWithParam<bool> {};

TEST_P(CovarianceForm, TracksAndKeepsCovarianceSymmetricPositive) {
  const HandModel model = test::synth_model();
  test::SynthOptions o;
  o.duration_s = 3.0;
  test::SynthTruth truth;
  const auto samples = test::synth_samples(model, o, &truth);
  EstimatorParams p = exact_params();
  p.finger.joseph_form = GetParam();
  p.finger.constraints_every_instant = GetParam();
  HandEstimator est(model, p);
  const auto rows = test::run_all(est, samples);
  for (Finger f : kAllFingers) {
    EXPECT_LT(tip_error(rows, truth, f).rms_mm, 0.5) << finger_name(f);
    const FingerMat& P = est.finger_filter(f)->state().P;
    EXPECT_EQ((P - P.transpose()).cwiseAbs().maxCoeff(), 0.0);
    Eigen::SelfAdjointEigenSolver<FingerMat> es(P);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << finger_name(f);
  }
}

INSTANTIATE_TEST_SUITE_P(JosephAndShort, CovarianceForm, ::testing::Values(false, true));

}  // namespace
}  // namespace handkin
