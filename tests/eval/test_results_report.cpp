// Results files, summaries, Markdown, plots and figures.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "handkin/eval/paper.h"
#include "handkin/eval/plot.h"
#include "handkin/eval/report.h"
#include "handkin/eval/results.h"
#include "handkin/io/errors.h"
#include "handkin/model/anthropometry.h"
#include "handkin/model/kinematics.h"
#include "temp_dir.h"

namespace handkin::eval {
namespace {

namespace fs = std::filesystem;

/// A folder of its own per test and process, removed at the end of the test (ctest runs the
/// tests of this program in parallel).
struct TempDir : test::ScopedTempDir {
  explicit TempDir(const std::string& name) : ScopedTempDir("handkin_test_eval", name) {}
};

Results sample_results() {
  Results r;
  r.jobs = 2;
  r.wall_s = 30.0;
  // Two subjects, flexion trials with known norms; one failed recording with a comma message.
  const double norms[] = {4.0, 6.0, 5.0};
  const char* subj[] = {"s01", "s01", "s02"};
  for (int i = 0; i < 3; ++i) {
    const std::string rec = "flexion_" + std::to_string(i);
    r.rows.push_back({std::string(subj[i]) + "-functional", subj[i], "functional", rec, "flexion",
                      "index_tip_rms_norm_mm", norms[i]});
    r.rows.push_back({std::string(subj[i]) + "-functional", subj[i], "functional", rec, "flexion",
                      "index_tip_rms_x_mm", norms[i] / 2});
    StatusRow s;
    s.entry = std::string(subj[i]) + "-functional";
    s.subject = subj[i];
    s.method = "functional";
    s.recording = rec;
    s.protocol = "flexion";
    s.stage = "recording";
    s.seconds = 1.5;
    r.status.push_back(s);
  }
  StatusRow bad;
  bad.entry = "s02-functional";
  bad.subject = "s02";
  bad.method = "functional";
  bad.recording = "pinch_0";
  bad.stage = "recording";
  bad.ok = false;
  bad.message = "s02/pinch/imu.csv:12: column gyr_x: found 'abc', expected a number, \"quoted\"";
  r.status.push_back(bad);
  return r;
}

TEST(Results, CsvRoundTripKeepsEveryField) {
  const TempDir dir("roundtrip");
  const Results r = sample_results();
  write_results(r, dir);
  const Results back = read_results(dir);
  ASSERT_EQ(back.rows.size(), r.rows.size());
  ASSERT_EQ(back.status.size(), r.status.size());
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    EXPECT_EQ(back.rows[i].entry, r.rows[i].entry);
    EXPECT_EQ(back.rows[i].metric, r.rows[i].metric);
    EXPECT_DOUBLE_EQ(back.rows[i].value, r.rows[i].value);
  }
  EXPECT_FALSE(back.status.back().ok);
  EXPECT_EQ(back.status.back().message, r.status.back().message);
  EXPECT_DOUBLE_EQ(back.status[0].seconds, 1.5);
}

TEST(Results, BadFilesAreInputErrorsNamingFileAndLine) {
  const TempDir dir("bad");
  write_results(sample_results(), dir);
  {
    std::ofstream f(dir / "results.csv", std::ios::app);
    f << "e,s,m,r,p,metric,abc\n";
  }
  try {
    read_results(dir);
    FAIL() << "expected an InputError";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("results.csv:8"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("found 'abc', expected a number"), std::string::npos);
  }
  EXPECT_THROW(read_results(TempDir("missing")), io::InputError);
}

TEST(Results, MergeConcatenatesShardsAndRejectsAnEntryInTwo) {
  const TempDir a("shard_a"), b("shard_b");
  Results r = sample_results();
  Results ra, rb;
  for (const auto& x : r.rows) (x.subject == "s01" ? ra : rb).rows.push_back(x);
  for (const auto& x : r.status) (x.subject == "s01" ? ra : rb).status.push_back(x);
  write_results(ra, a);
  write_results(rb, b);
  const Results m = merge_results({a, b});
  EXPECT_EQ(m.rows.size(), r.rows.size());
  EXPECT_EQ(m.status.size(), r.status.size());
  EXPECT_THROW(merge_results({a, a}), io::InputError);
}

TEST(Summary, MeanSdPerSubjectAndOverall) {
  const auto s = summarize(sample_results().rows);
  bool all = false, s01 = false;
  for (const auto& row : s) {
    if (row.metric != "index_tip_rms_norm_mm") continue;
    if (row.group == "all") {
      all = true;
      EXPECT_EQ(row.stat.n, 3u);
      EXPECT_DOUBLE_EQ(row.stat.mean, 5.0);
      EXPECT_DOUBLE_EQ(row.stat.sd, 1.0);
    }
    if (row.group == "s01") {
      s01 = true;
      EXPECT_DOUBLE_EQ(row.stat.mean, 5.0);
      EXPECT_NEAR(row.stat.sd, std::sqrt(2.0), 1e-12);
    }
  }
  EXPECT_TRUE(all && s01);
}

TEST(Summary, MarkdownHasThePaperRowHandkinRowAndFailures) {
  const std::string md = summary_markdown(sample_results());
  EXPECT_NE(md.find("Table 2"), std::string::npos);
  EXPECT_NE(
      md.find(
          "| paper (Kortier et al. 2014) | 10 | 2.2 ± 0.4 | 2.0 ± 0.5 | 3.3 ± 0.6 | 5.0 ± 0.5 |"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("| handkin, functional calibration | 3 | 2.5 ± 0.5 | – | – | 5.0 ± 1.0 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("s02-functional / pinch_0 (recording)"), std::string::npos);
  EXPECT_NE(md.find("8.0 recordings per minute"), std::string::npos) << md;
  const std::string html = markdown_to_html(md);
  EXPECT_NE(html.find("<table>"), std::string::npos);
  EXPECT_NE(html.find("<td>5.0 ± 1.0</td>"), std::string::npos);
  EXPECT_EQ(html.find("---"), std::string::npos);
}

TEST(Summary, ComparisonTextPutsThePaperBesideHandkin) {
  const std::string t = comparison_text(sample_results());
  const auto line_start = t.find("Table 2 flexion");
  ASSERT_NE(line_start, std::string::npos) << t;
  const std::string line = t.substr(line_start, t.find('\n', line_start) - line_start);
  EXPECT_NE(line.find("5.0 ± 0.5"), std::string::npos) << line;  // paper
  EXPECT_NE(line.find("5.0 ± 1.0"), std::string::npos) << line;  // handkin over 3 trials
  EXPECT_NE(t.find("handkin, functional fit"), std::string::npos) << t;
  EXPECT_EQ(t.find("Table 2 circles"), std::string::npos) << "no circles trials: no row";
}

TEST(Plot, TicksAndBase64) {
  const auto t = plot::nice_ticks(0.0, 97.0, 5);
  ASSERT_FALSE(t.empty());
  EXPECT_DOUBLE_EQ(t.front(), 0.0);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 20.0);
  EXPECT_EQ(plot::base64({'M', 'a', 'n'}), "TWFu");
  EXPECT_EQ(plot::base64({'M', 'a'}), "TWE=");
  EXPECT_EQ(plot::base64({'M'}), "TQ==");
  plot::Axes ax;
  ax.title = "t";
  ax.series.push_back({{0, 1, 2}, {0, 1, 0}, plot::kBlue, true, 2, "a"});
  const cv::Mat img = plot::render(ax, 300, 200);
  ASSERT_EQ(img.cols, 300);
  ASSERT_EQ(img.rows, 200);
  // Something blue was drawn.
  int blue = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const auto p = img.at<cv::Vec3b>(y, x);
      if (p[0] > 150 && p[2] < 80) ++blue;
    }
  EXPECT_GT(blue, 50);
  EXPECT_EQ(plot::png_base64(img).substr(0, 8), "iVBORw0K");  // PNG signature
}

Trial synthetic_trial() {
  // A flexion-like index tip trajectory and a flat_repeat-like posture table.
  Trial t;
  t.t0_ns = 0;
  t.meta.protocol = "flat_repeat";
  t.meta.gyr_range_dps = 2000.0;
  t.meta.phases = {{"flat", 0.0, 1.0}, {"flat", 2.0, 3.0}};
  const HandModel m = anthropometric_model(Side::kLeft, HandDimensions{}, 0b11111);
  std::vector<std::string> cols = {"index_tip_x_mm", "index_tip_y_mm", "index_tip_z_mm",
                                   "index_pip_flex_deg"};
  for (Finger f : kAllFingers)
    for (int k = 0; k < 3; ++k)
      for (const char* c : {"_qw", "_qx", "_qy", "_qz"}) cols.push_back(segment_name(f, k) + c);
  io::Table est;
  est.columns = cols;
  est.data.assign(cols.size(), {});
  const int n = 600;
  for (int i = 0; i < n; ++i) {
    const double ts = i * 0.005;
    est.t_ns.push_back(static_cast<std::int64_t>(std::llround(ts * 1e9)));
    const bool flat = ts <= 1.0 || (ts >= 2.0);
    const double flex = flat ? 0.0 : 60.0 * std::sin(kPi * (ts - 1.0));
    std::size_t c = 0;
    est.data[c++].push_back(10.0 * std::sin(ts));
    est.data[c++].push_back(90.0 - flex * 0.5);
    est.data[c++].push_back(-flex);
    est.data[c++].push_back(flex);
    for (Finger f : kAllFingers) {
      Quatd q = Quatd::Identity();
      for (int k = 0; k < 3; ++k) {
        q = q * m.finger(f).joints[k].q_neutral * quat_exp(Vec3d(0, 0, -flex * kRadPerDeg));
        for (double v : {q.w(), q.x(), q.y(), q.z()}) est.data[c++].push_back(v);
      }
    }
  }
  t.ref = est;
  t.est = est;
  for (auto& v : t.est.data[2]) v += 2.0;  // 2 mm in z
  t.alignment = align_by_timestamp(t.est, *t.ref);
  return t;
}

TEST(Figures, DrawnFromATrial) {
  const Trial t = synthetic_trial();
  const cv::Mat f5 = figure_fingertip(t, Finger::kIndex, "flexion");
  ASSERT_FALSE(f5.empty());
  EXPECT_EQ(f5.cols, 640);
  const auto e = tip_error_norms(t, Finger::kIndex);
  ASSERT_EQ(e.size(), 600u);
  EXPECT_NEAR(e[17], 2.0, 1e-12);
  EXPECT_FALSE(figure_pip_rapid(t, "rapid").empty());
  const HandModel m = anthropometric_model(Side::kLeft, HandDimensions{}, 0b11111);
  const cv::Mat f7 = figure_postures(t, m, nullptr, "flat_repeat");
  ASSERT_FALSE(f7.empty());
  EXPECT_EQ(f7.cols, 2 * 420);  // flat and flexed side by side
  EXPECT_FALSE(figure_error_distribution({{"functional", e}}, "d", "mm").empty());
  EXPECT_TRUE(figure_fingertip(t, Finger::kThumb, "none").empty());
}

TEST(Score, TrialMetricsByName) {
  const Trial t = synthetic_trial();
  const auto m = score_trial(t);
  auto get = [&](const std::string& n) -> std::optional<double> {
    for (const auto& x : m)
      if (x.name == n) return x.value;
    return std::nullopt;
  };
  EXPECT_NEAR(*get("index_tip_rms_z_mm"), 2.0, 1e-12);
  EXPECT_NEAR(*get("index_tip_rms_x_mm"), 0.0, 1e-12);
  EXPECT_NEAR(*get("index_tip_rms_norm_mm"), 2.0, 1e-12);
  EXPECT_NEAR(*get("joint_rms_mean_deg"), 0.0, 1e-12);
  EXPECT_NEAR(*get("index_pip_flex_rms_deg"), 0.0, 1e-12);
  EXPECT_EQ(*get("repeat_phases_count"), 2.0);
  EXPECT_NEAR(*get("repeat_range_deg"), 0.0, 1e-12);
  EXPECT_EQ(*get("unmatched_count"), 0.0);
  EXPECT_FALSE(get("pinch_contact_rms_mm"));  // no contact phases
  EXPECT_FALSE(get("pip_cycles_count"));      // not a rapid trial
  EXPECT_FALSE(get("thumb_tip_rms_norm_mm"));
  // The same motion labelled flexion: its two flat phases (start and end on the table) are no
  // repeated cycles, so repeatability does not apply.
  Trial f = t;
  f.meta.protocol = "flexion";
  for (const auto& x : score_trial(f)) EXPECT_NE(x.name.rfind("repeat_", 0), 0u) << x.name;
}

}  // namespace
}  // namespace handkin::eval
