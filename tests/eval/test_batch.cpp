// The batch runner with a substituted pipeline: recordings written with the io writers, a "fit"
// that returns the truth with a known mounting error and a "run" that writes the reference with a
// known fingertip offset, so every score is known in advance.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "handkin/eval/batch.h"
#include "handkin/io/errors.h"
#include "handkin/io/imu_csv.h"
#include "handkin/io/model_yaml.h"
#include "handkin/io/recording.h"
#include "handkin/io/table_csv.h"
#include "handkin/model/anthropometry.h"
#include "temp_dir.h"

namespace handkin::eval {
namespace {

namespace fs = std::filesystem;

/// A folder of its own per test and process, removed at the end of the test (ctest runs the
/// tests of this program in parallel).
struct TempDir : test::ScopedTempDir {
  explicit TempDir(const std::string& name) : ScopedTempDir("handkin_test_batch", name) {}
};

HandModel truth_model() {
  HandModel m = anthropometric_model(Side::kLeft, HandDimensions{}, 0b00011);
  m.subject = "s01";
  return m;
}

/// A recording of 2 s at 200 Hz: hand IMU samples, index and thumb tips in the reference, phases.
void write_rec(const fs::path& dir, const std::string& protocol, const std::string& subject,
               std::vector<io::Phase> phases = {}) {
  fs::create_directories(dir);
  io::RecordingMeta meta;
  meta.protocol = protocol;
  meta.subject = subject;
  meta.gyr_range_dps = 2000.0;
  meta.phases = std::move(phases);
  io::write_recording_meta(meta, dir / "recording.yaml");
  io::ImuCsvWriter imu(dir / "imu.csv");
  io::TableCsvWriter ref(dir / "reference.csv",
                         {"index_tip_x_mm", "index_tip_y_mm", "index_tip_z_mm", "thumb_tip_x_mm",
                          "thumb_tip_y_mm", "thumb_tip_z_mm", "index_pip_flex_deg"});
  for (int i = 0; i < 400; ++i) {
    ImuSample s;
    s.t_ns = 1'000'000'000 + i * 5'000'000LL;
    s.sensor = kHandSensor;
    s.has_gyr = s.has_acc = true;
    s.gyr_rad_s = Vec3d(0.01, 0.0, i % 100 == 0 ? 40.0 : 0.0);  // 4 clipped instants (> 2000 dps)
    s.acc_m_s2 = Vec3d(9.81, 0, 0);
    imu.write(s);
    const double ph = 2.0 * kPi * i / 100.0;
    const double v[] = {5.0 * std::sin(ph),       90.0, -20.0 * (1 - std::cos(ph)), 30, 60, 10,
                        40.0 * (1 - std::cos(ph))};
    ref.write(s.t_ns, v);
  }
  imu.commit();
  ref.commit();
  io::write_model(truth_model(), dir / "truth.yaml");
}

Pipeline fake_pipeline() {
  Pipeline p;
  p.fit = [](const std::vector<fs::path>& dirs, const std::string& method) {
    HandModel m = io::read_model(dirs.front() / "truth.yaml");
    const double err_deg = method == "paper" ? 3.0 : 1.0;
    auto& q = m.finger(Finger::kIndex).segments[0].q_seg_imu;
    q = q * quat_exp(Vec3d(0, 0, err_deg * kRadPerDeg));
    return m;
  };
  p.run = [](const HandModel&, const fs::path& rec, const fs::path& out) {
    const io::Table ref = io::read_table(rec / "reference.csv");
    io::TableCsvWriter w(out, ref.columns);
    std::vector<double> row(ref.columns.size());
    for (std::size_t i = 0; i < ref.t_ns.size(); ++i) {
      for (std::size_t c = 0; c < row.size(); ++c) row[c] = ref.data[c][i];
      row[0] += 3.0;  // index tip x + 3 mm
      row[2] += 4.0;  // index tip z + 4 mm: norm 5 mm
      w.write(ref.t_ns[i], row.data());
    }
    w.commit();
  };
  return p;
}

std::string manifest_text() {
  return R"(format: handkin-eval/1
entries:
  - subject: s01
    method: [functional, paper, truth]
    calibration: [s01/calibration]
    recordings: [s01/flexion, s01/pinch, s01/rapid]
  - subject: s02
    method: functional
    calibration: [s02/calibration]
    recordings: [s02/flexion, s02/broken]
)";
}

/// Two subjects' recordings under `root`, one of them broken.
void make_tree(const fs::path& root) {
  for (const std::string s : {"s01", "s02"}) {
    write_rec(root / s / "calibration", "calibration", s);
    write_rec(root / s / "flexion", "flexion", s);
  }
  write_rec(root / "s01" / "pinch", "pinch", "s01", {{"contact", 0.2, 0.3}, {"contact", 1.2, 1.3}});
  write_rec(root / "s01" / "rapid", "rapid", "s01");
  fs::create_directories(root / "s02" / "broken");
  fs::copy_file(root / "s02" / "flexion" / "imu.csv", root / "s02" / "broken" / "imu.csv");
  std::ofstream(root / "s02" / "broken" / "recording.yaml")
      << "format: handkin-recording/1\nside: up\n";
}

const ResultRow* find_row(const Results& r, const std::string& entry, const std::string& rec,
                          const std::string& metric) {
  for (const auto& x : r.rows)
    if (x.entry == entry && x.recording == rec && x.metric == metric) return &x;
  return nullptr;
}

TEST(Manifest, ParsesEntriesAndExpandsMethods) {
  const Manifest m = parse_manifest(manifest_text(), "m.yaml", "/data");
  ASSERT_EQ(m.entries.size(), 4u);
  EXPECT_EQ(m.entries[0].name, "s01-functional");
  EXPECT_EQ(m.entries[2].name, "s01-truth");
  EXPECT_EQ(m.entries[3].name, "s02");
  EXPECT_EQ(m.entries[0].recordings[1], fs::path("/data/s01/pinch"));
  EXPECT_EQ(m.entries[0].calibration[0], fs::path("/data/s01/calibration"));
}

TEST(Manifest, ErrorsNameTheKey) {
  auto message = [](const std::string& text) {
    try {
      parse_manifest(text, "m.yaml", "/d");
    } catch (const io::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("format: handkin-eval/1\nentries:\n  - recordings: [a]\n    colour: red\n")
                .find("entries[0].colour"),
            std::string::npos);
  EXPECT_NE(message("format: handkin-eval/1\nentries:\n  - recordings: [a]\n    method: magic\n")
                .find("found 'magic'"),
            std::string::npos);
  EXPECT_NE(message("format: handkin-eval/1\nentries:\n  - recordings: [a]\n    method: paper\n")
                .find("entries[0].calibration"),
            std::string::npos);
  EXPECT_NE(message("format: other\nentries: []\n").find("expected handkin-eval/1"),
            std::string::npos);
  EXPECT_NE(
      message("format: handkin-eval/1\nentries:\n  - {name: a, recordings: [x], method: truth}\n"
              "  - {name: a, recordings: [y], method: truth}\n")
          .find("twice"),
      std::string::npos);
  EXPECT_NE(message("entries: [").find("m.yaml"), std::string::npos);
  // Entry names become paths under --out: nothing that leaves it or hides there.
  for (const char* name : {"../../escape", "a/b", "..", ".hidden", "''"})
    EXPECT_NE(message(std::string("format: handkin-eval/1\nentries:\n  - {name: ") + name +
                      ", recordings: [x], method: truth}\n")
                  .find("entries[0].name: found"),
              std::string::npos)
        << name;
  // A folder listed twice would count twice; an empty method list would do nothing.
  EXPECT_NE(message("format: handkin-eval/1\nentries:\n  - {recordings: [x, ./x/], method: "
                    "truth}\n")
                .find("entries[0].recordings: '/d/x/' twice"),
            std::string::npos)
      << message("format: handkin-eval/1\nentries:\n  - {recordings: [x, ./x/], method: truth}\n");
  EXPECT_NE(message("format: handkin-eval/1\nentries:\n  - {recordings: [x], method: []}\n")
                .find("entries[0].method: empty"),
            std::string::npos);
}

TEST(Shard, EveryEntryInExactlyOneShard) {
  const Manifest m = parse_manifest(manifest_text(), "m.yaml", "/d");
  std::multiset<std::string> seen;
  for (int k = 1; k <= 3; ++k)
    for (const auto& e : shard(m, k, 3).entries) seen.insert(e.name);
  EXPECT_EQ(seen.size(), m.entries.size());
  for (const auto& e : m.entries) EXPECT_EQ(seen.count(e.name), 1u);
  EXPECT_EQ(parse_shard("2/5"), (std::pair<int, int>{2, 5}));
  EXPECT_THROW(parse_shard("0/5"), io::InputError);
  EXPECT_THROW(parse_shard("6/5"), io::InputError);
  EXPECT_THROW(parse_shard("2-5"), io::InputError);
}

TEST(Batch, ScoresEveryEntryAndIsolatesFailures) {
  const TempDir root("tree");
  make_tree(root);
  std::ofstream(root / "manifest.yaml") << manifest_text();
  const Manifest m = read_manifest(root / "manifest.yaml");
  BatchOptions opt;
  opt.out_dir = root / "out";
  opt.jobs = 2;
  opt.progress = Progress::kNone;
  const Results r = run_batch(m, fake_pipeline(), opt);

  // 3 models (functional, paper for s01; functional for s02) + 3*3 + 2 recordings.
  EXPECT_EQ(r.status.size(), 3u + 9u + 2u);
  int failed = 0;
  for (const auto& s : r.status)
    if (!s.ok) {
      ++failed;
      EXPECT_EQ(s.recording, "broken");
      EXPECT_NE(s.message.find("side"), std::string::npos) << s.message;
    }
  EXPECT_EQ(failed, 1);
  for (const std::string e : {"s01-functional", "s01-paper", "s01-truth", "s02"}) {
    const auto* n = find_row(r, e, "flexion", "index_tip_rms_norm_mm");
    ASSERT_NE(n, nullptr) << e;
    EXPECT_NEAR(n->value, 5.0, 1e-6);
    EXPECT_NEAR(find_row(r, e, "flexion", "index_tip_rms_y_mm")->value, 0.0, 1e-9);
  }
  EXPECT_NEAR(find_row(r, "s01-functional", "calibration", "calib_q_seg_imu_err_max_deg")->value,
              1.0, 1e-6);
  EXPECT_NEAR(find_row(r, "s01-paper", "calibration", "calib_q_seg_imu_err_max_deg")->value, 3.0,
              1e-6);
  EXPECT_EQ(find_row(r, "s01-truth", "calibration", "calib_q_seg_imu_err_max_deg"), nullptr);
  // Pinch: reference tips (5 sin, 90, -20(1-cos)) and (30, 60, 10) are far apart; the estimate
  // has the offset: the metric is the estimated distance during the two contacts.
  const auto* p = find_row(r, "s01-functional", "pinch", "pinch_contact_rms_mm");
  ASSERT_NE(p, nullptr);
  EXPECT_GT(p->value, 30.0);
  EXPECT_NEAR(find_row(r, "s01-functional", "pinch", "pinch_contacts_count")->value, 2.0, 0.0);
  // Rapid: 4 cycles of the reference PIP, the estimate equal -> no range difference; 4 of 400
  // instants clipped.
  EXPECT_NEAR(find_row(r, "s01-truth", "rapid", "pip_range_abs_diff_deg")->value, 0.0, 1e-9);
  EXPECT_NEAR(find_row(r, "s01-truth", "rapid", "gyr_saturated_share")->value, 0.01, 1e-12);

  write_outputs(r, opt.out_dir);
  for (const char* f : {"results.csv", "status.csv", "summary.csv", "summary.md", "report.html"})
    EXPECT_TRUE(fs::exists(opt.out_dir / f)) << f;
  std::ifstream html(opt.out_dir / "report.html");
  const std::string h((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_NE(h.find("data:image/png;base64,iVBOR"), std::string::npos);
  EXPECT_NE(h.find("Table 2"), std::string::npos);

  // Shards 1/2 and 2/2, merged, give the same rows.
  BatchOptions o1 = opt, o2 = opt;
  o1.out_dir = root / "shard1";
  o2.out_dir = root / "shard2";
  write_results(run_batch(shard(m, 1, 2), fake_pipeline(), o1), o1.out_dir);
  write_results(run_batch(shard(m, 2, 2), fake_pipeline(), o2), o2.out_dir);
  const Results merged = merge_results({o1.out_dir, o2.out_dir});
  EXPECT_EQ(merged.status.size(), r.status.size());
  // More jobs than tasks: the report says how many threads ran (one entry, one recording).
  Manifest one;
  one.entries.push_back(m.entries.back());
  one.entries.back().method = "truth";
  one.entries.back().recordings.resize(1);
  BatchOptions many = opt;
  many.jobs = 64;
  many.out_dir = root / "many";
  EXPECT_EQ(run_batch(one, fake_pipeline(), many).jobs, 1u);
  std::size_t scored = 0, scored_merged = 0;
  for (const auto& x : r.rows) scored += x.metric != "eval_seconds" && x.metric != "fit_seconds";
  for (const auto& x : merged.rows)
    scored_merged += x.metric != "eval_seconds" && x.metric != "fit_seconds";
  EXPECT_EQ(scored, scored_merged);
}

TEST(Batch, ARecordingWithNothingToScoreFailsAndSaysWhy) {
  // No reference.csv; reference times in seconds (no row matches); reference columns that are
  // not SPEC §3's names: each is a failed unit naming the reason (before: "ok", no scores).
  const TempDir root("nothing");
  for (const char* n : {"good", "noref", "seconds", "misspelt"})
    write_rec(root / n, "flexion", "s01");
  fs::remove(root / "noref" / "reference.csv");
  auto rewrite = [&](const char* n, std::vector<std::string> cols, double t_scale) {
    io::TableCsvWriter w(root / n / "reference.csv", cols);
    std::vector<double> v(cols.size(), 1.0);
    for (int i = 0; i < 400; ++i)
      w.write(static_cast<std::int64_t>((1'000'000'000 + i * 5'000'000LL) * t_scale), v.data());
    w.commit();
  };
  rewrite("seconds", {"index_tip_x_mm", "index_tip_y_mm", "index_tip_z_mm"}, 1e-9);
  rewrite("misspelt", {"index_tip_x", "index_tip_y", "index_tip_z"}, 1.0);
  Pipeline p;
  p.run = [](const HandModel&, const fs::path&, const fs::path& out) {
    io::TableCsvWriter w(out, {"index_tip_x_mm", "index_tip_y_mm", "index_tip_z_mm"});
    const double v[] = {1.0, 2.0, 3.0};
    for (int i = 0; i < 400; ++i) w.write(1'000'000'000 + i * 5'000'000LL, v);
    w.commit();
  };
  Manifest m;
  ManifestEntry e;
  e.name = e.subject = "s01";
  e.method = "truth";
  for (const char* n : {"good", "noref", "seconds", "misspelt"}) e.recordings.push_back(root / n);
  m.entries.push_back(e);
  BatchOptions opt;
  opt.out_dir = root / "out";
  opt.jobs = 1;
  opt.progress = Progress::kNone;
  const Results r = run_batch(m, p, opt);
  std::map<std::string, std::string> failed;
  for (const auto& st : r.status)
    if (!st.ok) failed[st.recording] = st.message;
  ASSERT_EQ(failed.size(), 3u);
  EXPECT_NE(failed["noref"].find("nothing to score: no reference.csv"), std::string::npos)
      << failed["noref"];
  EXPECT_NE(failed["seconds"].find("none of the 400 estimate rows has a reference row"),
            std::string::npos)
      << failed["seconds"];
  EXPECT_NE(failed["misspelt"].find("has none of the columns the metrics compare"),
            std::string::npos)
      << failed["misspelt"];
  EXPECT_NE(find_row(r, "s01", "good", "index_tip_rms_norm_mm"), nullptr);
}

std::vector<std::string>* g_warnings = nullptr;
void collect_warning(const std::string& m) { g_warnings->push_back(m); }

TEST(Batch, AReferenceWithUnknownColumnsOrNonUnitQuaternionsIsNamed) {
  // A misspelt column beside right ones drops only its metric, a hand quaternion of norm 2 is
  // another rotation, a repeated instant is scored once: scored as before, with a warning each
  // (before: no word).
  const TempDir root("refwarn");
  write_rec(root / "odd", "flexion", "s01");
  {
    io::TableCsvWriter w(root / "odd" / "reference.csv",
                         {"index_tip_x_mm", "index_tip_y_mm", "index_tip_z_mm", "index_pip_flex",
                          "hand_qw", "hand_qx", "hand_qy", "hand_qz"});
    const double v[] = {1.0, 2.0, 3.0, 4.0, 2.0, 0.0, 0.0, 0.0};
    for (int i = 0; i < 400; ++i) w.write(1'000'000'000 + i * 5'000'000LL, v);
    w.write(1'000'000'000 + 399 * 5'000'000LL, v);  // the last instant twice
    w.commit();
  }
  Pipeline p = fake_pipeline();
  Manifest m;
  ManifestEntry e;
  e.name = e.subject = "s01";
  e.method = "truth";
  e.recordings.push_back(root / "odd");
  m.entries.push_back(e);
  BatchOptions opt;
  opt.out_dir = root / "out";
  opt.jobs = 1;
  opt.progress = Progress::kNone;
  std::vector<std::string> warnings;
  g_warnings = &warnings;
  io::set_warning_sink(&collect_warning);
  const Results r = run_batch(m, p, opt);
  io::set_warning_sink(nullptr);
  ASSERT_EQ(warnings.size(), 3u) << ::testing::PrintToString(warnings);
  EXPECT_NE(warnings[0].find("1 column(s) not of SPEC §3 (index_pip_flex)"), std::string::npos)
      << warnings[0];
  EXPECT_NE(warnings[1].find("1 row(s) repeat the timestamp_ns of the row before"),
            std::string::npos)
      << warnings[1];
  EXPECT_NE(warnings[2].find("not a unit quaternion in 401 of 401 rows"), std::string::npos)
      << warnings[2];
  EXPECT_NE(find_row(r, "s01", "odd", "index_tip_rms_norm_mm"), nullptr);
}

TEST(Batch, TreeGroupsBySubjectWithCalibrationFittingTheModel) {
  const TempDir root("tree");
  make_tree(root);
  fs::remove_all(root / "s02" / "broken");
  const Manifest m = manifest_from_tree(root, {"functional", "truth"});
  ASSERT_EQ(m.entries.size(), 4u);
  EXPECT_EQ(m.entries[0].name, "s01-functional");
  EXPECT_EQ(m.entries[0].calibration.size(), 1u);
  EXPECT_EQ(m.entries[0].recordings.size(), 3u);
  EXPECT_THROW(manifest_from_tree(root / "nothing", {"functional"}), io::InputError);
}

std::vector<std::string>& warnings() {
  static std::vector<std::string> w;
  return w;
}

TEST(Batch, TreeWithOnlyCalibrationsIsAnErrorAndASubjectWithoutTrialsIsNamed) {
  const TempDir root("tree");
  write_rec(root / "s01" / "calibration", "calibration", "s01");
  write_rec(root / "s02" / "calibration", "calibration", "s02");
  // Nothing to score: an error (exit 2 from the command), not "0 recordings scored".
  try {
    manifest_from_tree(root, {"functional"});
    ADD_FAILURE() << "expected an InputError";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("found only calibration recordings"), std::string::npos)
        << e.what();
  }
  // One subject with a trial: s02, which has none, is skipped with a warning naming it.
  write_rec(root / "s01" / "flexion", "flexion", "s01");
  warnings().clear();
  io::set_warning_sink([](const std::string& m) { warnings().push_back(m); });
  const Manifest m = manifest_from_tree(root, {"functional"});
  io::set_warning_sink(nullptr);
  ASSERT_EQ(m.entries.size(), 1u);
  EXPECT_EQ(m.entries[0].subject, "s01");
  ASSERT_EQ(warnings().size(), 1u);
  EXPECT_NE(warnings()[0].find("subject 's02' has only calibration recordings"), std::string::npos)
      << warnings()[0];
}

}  // namespace
}  // namespace handkin::eval
