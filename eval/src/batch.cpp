#include "handkin/eval/batch.h"

#include <fmt/format.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "handkin/eval/report.h"
#include "handkin/eval/score.h"
#include "handkin/io/atomic_file.h"
#include "handkin/io/errors.h"
#include "handkin/io/model_yaml.h"
#include "handkin/io/recording.h"
#include "handkin/io/table_csv.h"
#include "handkin/io/yaml_util.h"

namespace handkin::eval {

namespace fs = std::filesystem;

namespace {

const std::set<std::string> kMethods = {"functional", "paper", "truth", "model"};

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "'" + n.as<std::string>() + "'";
}

std::string scalar(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n.IsScalar()) io::throw_key_error(file, key, "found " + describe(n) + ", expected a string");
  return n.as<std::string>();
}

std::vector<std::string> scalar_list(const YAML::Node& n, const std::string& file,
                                     const std::string& key) {
  std::vector<std::string> out;
  if (n.IsScalar()) return {n.as<std::string>()};
  if (!n.IsSequence())
    io::throw_key_error(file, key,
                        "found " + describe(n) + ", expected a string or a list of strings");
  for (std::size_t i = 0; i < n.size(); ++i)
    out.push_back(scalar(n[i], file, fmt::format("{}[{}]", key, i)));
  return out;
}

fs::path resolve(const fs::path& base, const std::string& p) {
  const fs::path path(p);
  return path.is_absolute() ? path : (base / path).lexically_normal();
}

std::string subject_of(const fs::path& rec) {
  try {
    const auto meta = io::read_recording_meta(io::find_recording(rec).recording_yaml);
    if (!meta.subject.empty()) return meta.subject;
  } catch (const io::InputError&) {
    // Reported when the recording runs; name the entry after its folder meanwhile.
  }
  return rec.parent_path().filename().string();
}

/// Recording names unique within an entry: the folder name, "-2", "-3" appended on repeats.
std::vector<std::string> recording_names(const std::vector<fs::path>& recs) {
  std::map<std::string, int> seen;
  std::vector<std::string> out;
  for (const auto& r : recs) {
    std::string n = r.filename().string();
    if (n.empty()) n = r.parent_path().filename().string();
    const int k = ++seen[n];
    out.push_back(k == 1 ? n : fmt::format("{}-{}", n, k));
  }
  return out;
}

void parallel_for(std::size_t n, unsigned jobs, const std::function<void(std::size_t)>& fn) {
  if (n == 0) return;
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) fn(i);
  };
  const unsigned t = std::max(1u, std::min<unsigned>(jobs, static_cast<unsigned>(n)));
  std::vector<std::thread> pool;
  for (unsigned i = 1; i < t; ++i) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
}

class ProgressReporter {
 public:
  ProgressReporter(Progress mode, std::size_t total) : total_(total) {
    if (mode == Progress::kAuto) mode = isatty(fileno(stderr)) ? Progress::kBar : Progress::kLines;
    mode_ = mode;
    start_ = std::chrono::steady_clock::now();
  }
  void done(const std::string& what, bool ok, double seconds, const std::string& message) {
    std::lock_guard<std::mutex> lock(mu_);
    ++count_;
    if (!ok) ++failed_;
    const double el = elapsed();
    if (mode_ == Progress::kLines) {
      std::fprintf(stderr, "handkin eval: [%zu/%zu] %s %s (%.1f s)%s%s\n", count_, total_,
                   what.c_str(), ok ? "ok" : "FAILED", seconds, ok ? "" : ": ",
                   ok ? "" : message.c_str());
    } else if (mode_ == Progress::kBar) {
      if (!ok)
        std::fprintf(stderr, "\r\033[Khandkin eval: %s FAILED: %s\n", what.c_str(),
                     message.c_str());
      const int width = 30;
      const int filled = total_ ? static_cast<int>(width * count_ / total_) : width;
      const double eta =
          count_ ? el / static_cast<double>(count_) * static_cast<double>(total_ - count_) : 0.0;
      std::fprintf(stderr, "\r\033[K[%s%s] %zu/%zu  %zu failed  %.0f s elapsed, ~%.0f s left",
                   std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(),
                   count_, total_, failed_, el, eta);
      if (count_ == total_) std::fprintf(stderr, "\n");
    }
    std::fflush(stderr);
  }

 private:
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  Progress mode_;
  std::size_t total_, count_ = 0, failed_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::mutex mu_;
};

/// What in a reference would silently change or drop a score: columns that are not SPEC §3's
/// names (a misspelt one drops its metric) and hand quaternions that are not unit (their
/// orientation error is then another rotation's). One warning each, naming the recording.
void warn_reference(const fs::path& dir, const io::Table& ref) {
  std::string unknown;
  int n_unknown = 0;
  for (const std::string& c : ref.columns)
    if (!io::is_reference_column(c) && n_unknown++ < 5)
      unknown += (unknown.empty() ? "" : ", ") + c;
  if (n_unknown > 0)
    io::warn((dir / "reference.csv").string() + ": " + std::to_string(n_unknown) +
             " column(s) not of SPEC §3 (" + unknown + (n_unknown > 5 ? ", ..." : "") +
             "): not scored; expected names such as index_tip_x_mm, index_pip_flex_deg, hand_qw");
  std::size_t repeated = 0, first_repeat = 0;
  for (std::size_t r = 1; r < ref.t_ns.size(); ++r)
    if (ref.t_ns[r] == ref.t_ns[r - 1] && repeated++ == 0) first_repeat = r;
  if (repeated > 0)
    io::warn((dir / "reference.csv").string() + ": " + std::to_string(repeated) +
             " row(s) repeat the timestamp_ns of the row before (the first " +
             std::to_string(ref.t_ns[first_repeat]) +
             "): expected one reference row per instant; the scores use the last of each");
  std::array<std::optional<std::size_t>, 4> q;
  const char* names[] = {"hand_qw", "hand_qx", "hand_qy", "hand_qz"};
  for (int i = 0; i < 4; ++i)
    for (std::size_t c = 0; c < ref.columns.size(); ++c)
      if (ref.columns[c] == names[i]) q[i] = c;
  if (!q[0] || !q[1] || !q[2] || !q[3]) return;
  std::size_t off = 0, first = 0;
  for (std::size_t r = 0; r < ref.t_ns.size(); ++r) {
    double n2 = 0.0;
    for (int i = 0; i < 4; ++i) n2 += ref.data[*q[i]][r] * ref.data[*q[i]][r];
    if (std::isfinite(n2) && std::abs(std::sqrt(n2) - 1.0) > 1e-3 && off++ == 0) first = r;
  }
  if (off > 0)
    io::warn((dir / "reference.csv").string() + ": hand_qw..hand_qz not a unit quaternion in " +
             std::to_string(off) + " of " + std::to_string(ref.t_ns.size()) +
             " rows (the first at timestamp_ns " + std::to_string(ref.t_ns[first]) +
             "): expected norm 1 within 1e-3 (SPEC §2); the orientation scores use them as read");
}

StatusRow make_status(const ManifestEntry& e, const std::string& recording,
                      const std::string& protocol, const std::string& stage) {
  StatusRow s;
  s.entry = e.name;
  s.subject = e.subject;
  s.method = e.method;
  s.recording = recording;
  s.protocol = protocol;
  s.stage = stage;
  return s;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

/// An entry's name becomes file and folder names under --out (models/NAME.yaml,
/// estimates/NAME/): it must stay there.
void check_entry_name(const std::string& name, const std::string& file, const std::string& key) {
  if (name.empty() || name == "." || name == ".." || name.front() == '.' ||
      name.find_first_of("/\\") != std::string::npos)
    io::throw_key_error(file, key,
                        "found '" + name +
                            "' as an entry name, expected a name without '/' or '\\' that does "
                            "not start with '.' (it names files under --out)");
}

}  // namespace

Manifest parse_manifest(const std::string& text, const std::string& file, const fs::path& base) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    io::throw_input_error(file, e.mark.line + 1, std::string("not valid YAML: ") + e.msg);
  }
  if (!root.IsMap())
    io::throw_input_error(
        file, 0, "found " + describe(root) + ", expected a mapping with format and entries");
  for (const auto& kv : root) {
    const auto k = kv.first.as<std::string>();
    if (k != "format" && k != "entries")
      io::throw_key_error(file, k, "unknown key: expected format or entries");
  }
  if (scalar(root["format"], file, "format") != "handkin-eval/1")
    io::throw_key_error(
        file, "format",
        "found '" + root["format"].as<std::string>() + "', expected handkin-eval/1");
  const YAML::Node entries = root["entries"];
  if (!entries.IsSequence() || entries.size() == 0)
    io::throw_key_error(file, "entries",
                        "found " + describe(entries) + ", expected a non-empty list");
  Manifest m;
  std::set<std::string> names;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const std::string at = fmt::format("entries[{}]", i);
    const YAML::Node e = entries[i];
    if (!e.IsMap()) io::throw_key_error(file, at, "found " + describe(e) + ", expected a mapping");
    for (const auto& kv : e) {
      const auto k = kv.first.as<std::string>();
      static const std::set<std::string> allowed = {"name",        "subject", "method",
                                                    "calibration", "model",   "recordings"};
      if (!allowed.count(k))
        io::throw_key_error(
            file, at + "." + k,
            "unknown key: expected name, subject, method, calibration, model or recordings");
    }
    ManifestEntry base_entry;
    if (!e["recordings"])
      io::throw_key_error(file, at + ".recordings",
                          "missing: expected a list of recording folders");
    for (const auto& r : scalar_list(e["recordings"], file, at + ".recordings"))
      base_entry.recordings.push_back(resolve(base, r));
    if (base_entry.recordings.empty())
      io::throw_key_error(file, at + ".recordings",
                          "empty: expected at least one recording folder");
    if (e["calibration"])
      for (const auto& r : scalar_list(e["calibration"], file, at + ".calibration"))
        base_entry.calibration.push_back(resolve(base, r));
    // A folder listed twice would count as two trials (or fit twice its weight).
    for (const char* key : {"recordings", "calibration"}) {
      const auto& list =
          std::string(key) == "recordings" ? base_entry.recordings : base_entry.calibration;
      std::set<fs::path> seen;
      for (const auto& r : list) {
        fs::path norm = r.lexically_normal();
        if (norm.has_parent_path() && norm.filename().empty()) norm = norm.parent_path();  // a/
        if (!seen.insert(norm).second)
          io::throw_key_error(file, at + "." + key,
                              "'" + r.string() + "' twice: expected each folder once");
      }
    }
    if (e["model"]) base_entry.model = resolve(base, scalar(e["model"], file, at + ".model"));
    base_entry.subject = e["subject"] ? scalar(e["subject"], file, at + ".subject")
                                      : subject_of(base_entry.recordings.front());
    std::vector<std::string> methods;
    if (e["method"]) {
      methods = scalar_list(e["method"], file, at + ".method");
      if (methods.empty())
        io::throw_key_error(file, at + ".method",
                            "empty: expected one or more of functional, paper, truth, model");
    } else {
      methods = {base_entry.model.empty() ? "functional" : "model"};
    }
    const std::string name = e["name"] ? scalar(e["name"], file, at + ".name") : base_entry.subject;
    for (const auto& method : methods) {
      if (!kMethods.count(method))
        io::throw_key_error(file, at + ".method",
                            "found '" + method + "', expected functional, paper, truth or model");
      if ((method == "functional" || method == "paper") && base_entry.calibration.empty())
        io::throw_key_error(
            file, at + ".calibration",
            "missing: method " + method + " needs the calibration recordings to fit");
      if (method == "model" && base_entry.model.empty())
        io::throw_key_error(file, at + ".model", "missing: method model needs a model file");
      ManifestEntry x = base_entry;
      x.method = method;
      x.name = methods.size() > 1 ? name + "-" + method : name;
      check_entry_name(x.name, file, at + (e["name"] ? ".name" : ".subject"));
      if (!names.insert(x.name).second)
        io::throw_key_error(file, at + ".name",
                            "'" + x.name + "' twice: expected unique entry names");
      m.entries.push_back(std::move(x));
    }
  }
  return m;
}

Manifest read_manifest(const fs::path& file) {
  return parse_manifest(io::read_text_file(file), file.string(), file.parent_path());
}

Manifest manifest_from_tree(const fs::path& root, const std::vector<std::string>& methods) {
  if (!fs::is_directory(root))
    io::throw_input_error(root.string(), 0, "not a folder: expected a tree of recording folders");
  std::vector<fs::path> recs;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it)
    if (it->is_regular_file() && it->path().filename() == "recording.yaml")
      recs.push_back(it->path().parent_path());
  std::sort(recs.begin(), recs.end());
  if (recs.empty())
    io::throw_input_error(root.string(), 0,
                          "no recording.yaml below it: expected recording folders");
  std::map<std::string, std::pair<std::vector<fs::path>, std::vector<fs::path>>> by_subject;
  for (const auto& r : recs) {
    const auto meta = io::read_recording_meta(r / "recording.yaml");
    const std::string s = meta.subject.empty() ? r.parent_path().filename().string() : meta.subject;
    (meta.protocol == "calibration" ? by_subject[s].first : by_subject[s].second).push_back(r);
  }
  Manifest m;
  std::vector<std::string> skipped;  // subjects with calibration recordings only
  for (const auto& [subject, cr] : by_subject) {
    const auto& [calib, trials] = cr;
    if (trials.empty()) {
      skipped.push_back(subject);
      continue;
    }
    for (const auto& method : methods) {
      if (!kMethods.count(method) || method == "model")
        io::throw_input_error(
            root.string(), 0,
            "method '" + method + "': expected functional, paper or truth for a folder tree");
      ManifestEntry e;
      e.subject = subject;
      e.method = method;
      e.name = methods.size() > 1 ? subject + "-" + method : subject;
      check_entry_name(e.name, (trials.front() / "recording.yaml").string(), "subject");
      e.calibration = calib;
      e.recordings = trials;
      if (method != "truth" && calib.empty())
        io::throw_input_error(root.string(), 0,
                              "subject '" + subject + "' has no calibration recording: method " +
                                  method + " needs one");
      m.entries.push_back(std::move(e));
    }
  }
  if (m.entries.empty())
    io::throw_input_error(root.string(), 0,
                          "found only calibration recordings: expected recordings to score "
                          "(any protocol but calibration) beside them");
  for (const auto& subject : skipped)
    io::warn(root.string() + ": subject '" + subject +
             "' has only calibration recordings, nothing to score: skipped");
  return m;
}

std::pair<int, int> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  int k = 0, n = 0;
  bool ok = slash != std::string::npos;
  if (ok) {
    try {
      std::size_t a = 0, b = 0;
      k = std::stoi(text.substr(0, slash), &a);
      n = std::stoi(text.substr(slash + 1), &b);
      ok = a == slash && b == text.size() - slash - 1 && n >= 1 && k >= 1 && k <= n;
    } catch (const std::exception&) {
      ok = false;
    }
  }
  if (!ok)
    io::throw_input_error("--shard", 0, "found '" + text + "', expected K/N with 1 <= K <= N");
  return {k, n};
}

Manifest shard(const Manifest& m, int k, int n) {
  Manifest s;
  for (std::size_t i = 0; i < m.entries.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(n)) == k - 1)
      s.entries.push_back(m.entries[i]);
  return s;
}

Results run_batch(const Manifest& manifest, const Pipeline& pipeline, const BatchOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  Results res;
  res.jobs = opt.jobs ? opt.jobs : std::max(1u, std::thread::hardware_concurrency());
  const auto& E = manifest.entries;

  struct RecTask {
    std::size_t entry;
    fs::path dir;
    std::string name;
  };
  std::vector<RecTask> rec_tasks;
  for (std::size_t i = 0; i < E.size(); ++i) {
    const auto names = recording_names(E[i].recordings);
    for (std::size_t j = 0; j < E[i].recordings.size(); ++j)
      rec_tasks.push_back({i, E[i].recordings[j], names[j]});
  }
  std::vector<std::size_t> model_tasks;
  for (std::size_t i = 0; i < E.size(); ++i)
    if (E[i].method != "truth") model_tasks.push_back(i);
  // The threads that run (parallel_for starts no more than it has tasks), as reported.
  res.jobs =
      std::max(1u, std::min<unsigned>(res.jobs, static_cast<unsigned>(std::max<std::size_t>(
                                                    {model_tasks.size(), rec_tasks.size(), 1}))));
  ProgressReporter progress(opt.progress, model_tasks.size() + rec_tasks.size());

  // Stage 1: models.
  std::vector<std::optional<HandModel>> models(E.size());
  std::vector<std::string> model_error(E.size());
  std::vector<std::vector<ResultRow>> model_rows(E.size());
  std::vector<StatusRow> model_status(E.size());
  parallel_for(model_tasks.size(), res.jobs, [&](std::size_t t) {
    const std::size_t i = model_tasks[t];
    const ManifestEntry& e = E[i];
    StatusRow s = make_status(e, "", "calibration", "model");
    std::vector<std::string> calib_names;
    for (const auto& c : e.calibration) calib_names.push_back(c.filename().string());
    for (std::size_t k = 0; k < calib_names.size(); ++k)
      s.recording += (k ? "+" : "") + calib_names[k];
    const auto t0 = std::chrono::steady_clock::now();
    try {
      HandModel model;
      if (e.method == "model") {
        s.recording = e.model.filename().string();
        s.model = e.model.string();
        model = io::read_model(e.model);
      } else {
        if (!pipeline.fit) throw std::runtime_error("no calibration in this pipeline");
        model = pipeline.fit(e.calibration, e.method);
        const fs::path out = opt.out_dir / "models" / (e.name + ".yaml");
        fs::create_directories(out.parent_path());
        io::write_model(model, out);
        s.model = out.string();
      }
      s.seconds = seconds_since(t0);
      std::optional<HandModel> truth;
      if (!e.calibration.empty()) {
        const auto files = io::find_recording(e.calibration.front());
        if (files.truth) truth = io::read_model(*files.truth);
        s.rec_dir = e.calibration.front().string();
      }
      for (const auto& mtr : score_model(model, truth ? &*truth : nullptr))
        model_rows[i].push_back(
            {e.name, e.subject, e.method, s.recording, "calibration", mtr.name, mtr.value});
      if (e.method != "model")
        model_rows[i].push_back(
            {e.name, e.subject, e.method, s.recording, "calibration", "fit_seconds", s.seconds});
      models[i] = std::move(model);
    } catch (const std::exception& ex) {
      s.ok = false;
      s.seconds = seconds_since(t0);
      s.message = ex.what();
      model_error[i] = ex.what();
    }
    model_status[i] = s;
    progress.done(e.name + " model (" + e.method + ")", s.ok, s.seconds, s.message);
  });

  // Stage 2: recordings.
  std::vector<std::vector<ResultRow>> rec_rows(rec_tasks.size());
  std::vector<StatusRow> rec_status(rec_tasks.size());
  parallel_for(rec_tasks.size(), res.jobs, [&](std::size_t t) {
    const RecTask& task = rec_tasks[t];
    const ManifestEntry& e = E[task.entry];
    StatusRow s = make_status(e, task.name, "", "recording");
    s.rec_dir = task.dir.string();
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const auto files = io::find_recording(task.dir);
      s.protocol = io::read_recording_meta(files.recording_yaml).protocol;
      HandModel model;
      if (e.method == "truth") {
        if (!files.truth)
          io::throw_input_error(task.dir.string(), 0,
                                "no truth.yaml: method truth needs the simulator's truth");
        model = io::read_model(*files.truth);
        s.model = files.truth->string();
      } else if (!models[task.entry]) {
        throw std::runtime_error("no model (its fit failed: " + model_error[task.entry] + ")");
      } else {
        model = *models[task.entry];
        s.model = model_status[task.entry].model;
      }
      if (!pipeline.run) throw std::runtime_error("no estimator in this pipeline");
      const fs::path est = opt.out_dir / "estimates" / e.name / (task.name + ".csv");
      fs::create_directories(est.parent_path());
      pipeline.run(model, task.dir, est);
      s.estimates = est.string();
      const Trial trial = load_trial(task.dir, est);
      const std::vector<Metric> scores = score_trial(trial);
      // A recording with nothing to score is not "scored": say why (before, it counted as ok).
      const bool scored = std::any_of(scores.begin(), scores.end(), [](const Metric& m) {
        return m.name != "samples_count" && m.name != "gyr_saturated_share" &&
               m.name != "unmatched_count";
      });
      if (!scored) {
        std::string why;
        if (!trial.ref)
          why = "no reference.csv, and the protocol's phases give nothing to score without one";
        else if (trial.alignment.size() == 0)
          why = "none of the " + std::to_string(trial.est.t_ns.size()) +
                " estimate rows has a reference row with its timestamp_ns (reference.csv's "
                "times in another unit or clock?)";
        else
          why =
              "reference.csv has none of the columns the metrics compare (SPEC §3 names: "
              "<finger>_tip_x_mm, <joint>_flex_deg, hand_qw, ...)";
        io::throw_input_error(task.dir.string(), 0,
                              "nothing to score: " + why +
                                  "; expected a reference the estimates can be compared with");
      }
      if (trial.ref) warn_reference(task.dir, *trial.ref);
      for (const auto& m : scores)
        rec_rows[t].push_back(
            {e.name, e.subject, e.method, task.name, s.protocol, m.name, m.value});
      s.seconds = seconds_since(t0);
      rec_rows[t].push_back(
          {e.name, e.subject, e.method, task.name, s.protocol, "eval_seconds", s.seconds});
    } catch (const std::exception& ex) {
      s.ok = false;
      s.seconds = seconds_since(t0);
      s.message = ex.what();
    }
    rec_status[t] = s;
    progress.done(e.name + "/" + task.name, s.ok, s.seconds, s.message);
  });

  for (std::size_t i : model_tasks) {
    res.status.push_back(model_status[i]);
    res.rows.insert(res.rows.end(), model_rows[i].begin(), model_rows[i].end());
  }
  for (std::size_t t = 0; t < rec_tasks.size(); ++t) {
    res.status.push_back(rec_status[t]);
    res.rows.insert(res.rows.end(), rec_rows[t].begin(), rec_rows[t].end());
  }
  res.wall_s = seconds_since(t_start);
  return res;
}

void write_outputs(const Results& r, const fs::path& dir, bool with_report) {
  fs::create_directories(dir);
  write_results(r, dir);
  write_summary_csv(summarize(r.rows), dir / "summary.csv");
  io::write_file_atomic(dir / "summary.md", summary_markdown(r));
  if (with_report) write_report(r, dir / "report.html");
}

}  // namespace handkin::eval
