// handkin eval — batch evaluation (SPEC §8): fit or load each entry's model, run the estimator on
// its recordings, score them, write tables and an HTML report. See docs/eval.md.
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "handkin/eval/batch.h"
#include "handkin/eval/results.h"
#include "handkin/io/atomic_file.h"
#include "handkin/io/errors.h"

namespace handkin::apps {

namespace {

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

Action add_eval_command(CLI::App& root) {
  struct Opts {
    std::string manifest, tree, out, methods = "functional", shard, progress = "auto",
                                     estimator_config;
    bool merge = false, no_report = false;
    unsigned jobs = 0;
    std::vector<std::string> shard_dirs;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = root.add_subcommand(
      "eval",
      "Batch evaluation: for each entry of a manifest or folder tree fit or load the hand model, "
      "run the estimator on every recording and score it against reference.csv / truth.yaml "
      "(fingertip RMS, pinch, dynamic range, repeatability, joint angles, hand orientation, "
      "calibration errors). Writes results.csv, status.csv, summary.csv, summary.md and "
      "report.html into --out.");
  auto* man = c->add_option("--manifest", o->manifest,
                            "manifest YAML (format: handkin-eval/1; docs/eval.md)")
                  ->check(CLI::ExistingFile);
  auto* tree = c->add_option("--tree", o->tree,
                             "folder tree of recordings, grouped by subject; each subject's "
                             "'calibration' recordings fit its model")
                   ->check(CLI::ExistingDirectory);
  c->add_option("--method", o->methods,
                "with --tree: comma-separated methods: functional, paper, truth (truth.yaml as the "
                "model)")
      ->capture_default_str();
  auto* merge =
      c->add_flag("--merge", o->merge,
                  "merge the result folders of shards (positional SHARD_DIR...) into --out");
  c->add_option("shard_dirs", o->shard_dirs, "with --merge: the shards' --out folders");
  c->add_option("--out", o->out, "output folder")->required();
  c->add_option("-j,--jobs", o->jobs, "worker threads (0: all cores)")->capture_default_str();
  c->add_option("--shard", o->shard,
                "K/N: run only every N-th entry starting at the K-th (1-based), e.g. a cluster "
                "job array; combine with --merge");
  c->add_option("--progress", o->progress,
                "auto (a bar on a terminal, lines otherwise), bar, lines, none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}))
      ->capture_default_str();
  c->add_option("--estimator-config", o->estimator_config,
                "estimator tunables YAML (default: built-in)");
  c->add_flag("--no-report", o->no_report, "skip report.html");
  man->excludes(tree);
  merge->excludes(man);
  merge->excludes(tree);

  return [o]() -> int {
    using namespace handkin::eval;
    io::check_output_folder(o->out, "--out");
    if (o->merge) {
      if (o->shard_dirs.empty())
        io::throw_input_error("--merge", 0, "no shard folders given: expected SHARD_DIR ...");
      const Results r = merge_results(
          std::vector<std::filesystem::path>(o->shard_dirs.begin(), o->shard_dirs.end()));
      write_outputs(r, o->out, !o->no_report);
      std::cerr << "handkin eval: merged " << o->shard_dirs.size()
                << " shards: " << throughput_line(r) << "; results in " << o->out << "\n";
      for (const auto& s : r.status)
        if (!s.ok) return 1;
      return 0;
    }
    Manifest m;
    if (!o->manifest.empty()) {
      m = read_manifest(o->manifest);
    } else if (!o->tree.empty()) {
      m = manifest_from_tree(o->tree, split_commas(o->methods));
    } else {
      io::throw_input_error("handkin eval", 0,
                            "nothing to evaluate: expected --manifest, --tree or --merge");
    }
    if (!o->shard.empty()) {
      const auto [k, n] = parse_shard(o->shard);
      m = shard(m, k, n);
    }
    BatchOptions opt;
    opt.out_dir = o->out;
    opt.jobs = o->jobs;
    opt.progress = o->progress == "bar"     ? Progress::kBar
                   : o->progress == "lines" ? Progress::kLines
                   : o->progress == "none"  ? Progress::kNone
                                            : Progress::kAuto;
    const Results r = run_batch(m, default_pipeline(o->estimator_config), opt);
    write_outputs(r, o->out, !o->no_report);
    std::size_t failed = 0;
    for (const auto& s : r.status)
      if (!s.ok) ++failed;
    std::cerr << "handkin eval: " << throughput_line(r) << "; results in " << o->out << "\n";
    if (failed) {
      std::cerr << "handkin eval: " << failed << " of " << r.status.size() << " units failed (see "
                << o->out << "/status.csv)\n";
      return 1;
    }
    return 0;
  };
}

}  // namespace handkin::apps
