// handkin demo — the README's first command: simulate a subject (calibration, flexion, circles,
// pinch, rapid, flat_repeat; short), fit its hand model, run the estimator, evaluate, and print
// the paper's figures beside handkin's. Everything lands in --out (recordings, models,
// estimates, summary.md, report.html).
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "commands.h"
#include "handkin/eval/batch.h"
#include "handkin/eval/results.h"
#include "handkin/sim/simulator.h"

namespace handkin::apps {

namespace {

struct DemoProtocol {
  const char* name;
  double duration_s;  ///< 0: the protocol's natural length
};

// Short versions of the paper's experiments; flat_repeat keeps 4 flat phases.
const std::vector<DemoProtocol> kShort = {{"calibration", 0.0}, {"flexion", 0.0},
                                          {"circles", 0.0},     {"pinch", 0.0},
                                          {"rapid", 0.0},       {"flat_repeat", 48.0}};
// --full: every experiment of the paper at its natural length (the study of docs/results.md).
const std::vector<DemoProtocol> kFull = {
    {"calibration", 0.0}, {"flexion", 0.0},     {"circles", 0.0},    {"pinch", 0.0},
    {"rapid", 0.0},       {"flat_repeat", 0.0}, {"mold_repeat", 0.0}};

}  // namespace

Action add_demo_command(CLI::App& root) {
  struct Opts {
    std::string out = "handkin-demo";
    std::uint64_t seed = 1;
    int subjects = 1;
    unsigned jobs = 0;
    bool full = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = root.add_subcommand(
      "demo",
      "End-to-end demo: simulate a subject (calibration, flexion, circles, pinch, rapid, "
      "flat_repeat), fit the hand model (functional and the paper's method), run the estimator, "
      "evaluate against the simulator's truth and print the paper's figures beside handkin's.");
  c->add_option("--out", o->out, "output folder")->capture_default_str();
  c->add_option("--seed", o->seed, "simulator seed of the first subject")->capture_default_str();
  c->add_option("--subjects", o->subjects, "number of simulated subjects (seeds seed, seed+1, ...)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  c->add_option("-j,--jobs", o->jobs, "worker threads (0: all cores)")->capture_default_str();
  c->add_flag("--full", o->full,
              "every experiment of the paper (adds mold_repeat) at its natural length, as in "
              "docs/results.md, instead of the short demo");

  return [o]() -> int {
    namespace fs = std::filesystem;
    using namespace handkin::eval;
    const auto t_start = std::chrono::steady_clock::now();
    const fs::path out(o->out);
    const fs::path recs = out / "recordings";
    const std::vector<DemoProtocol>& kProtocols = o->full ? kFull : kShort;
    const unsigned jobs = o->jobs ? o->jobs : std::max(1u, std::thread::hardware_concurrency());

    // 1. Simulate.
    struct Job {
      std::uint64_t seed;
      DemoProtocol p;
      fs::path dir;
    };
    std::vector<Job> sims;
    for (int s = 0; s < o->subjects; ++s)
      for (const auto& p : kProtocols) {
        const std::uint64_t seed = o->seed + static_cast<std::uint64_t>(s);
        const fs::path dir = recs / fmt::format("s{:02d}", seed) / p.name;
        if (fs::exists(dir / "recording.yaml")) continue;  // made by an earlier run: keep it
        sims.push_back({seed, p, dir});
      }
    std::cerr << fmt::format(
        "handkin demo: simulating {} new recordings of {} subject(s) into {}\n", sims.size(),
        o->subjects, recs.string());
    std::atomic<std::size_t> next{0};
    std::mutex mu;
    std::exception_ptr error;
    auto worker = [&] {
      for (std::size_t i = next++; i < sims.size(); i = next++) {
        try {
          sim::SimOptions so;
          so.protocol = sims[i].p.name;
          so.seed = sims[i].seed;
          if (sims[i].p.duration_s > 0) so.duration_s = sims[i].p.duration_s;
          sim::simulate_to_folder(so, sims[i].dir);
        } catch (...) {
          std::lock_guard<std::mutex> lock(mu);
          if (!error) error = std::current_exception();
        }
      }
    };
    {
      std::vector<std::thread> pool;
      for (unsigned i = 0; i < std::min<std::size_t>(jobs, sims.size()); ++i)
        pool.emplace_back(worker);
      for (auto& t : pool) t.join();
    }
    if (error) std::rethrow_exception(error);

    // 2. Fit, run, score.
    Manifest m;
    std::vector<std::string> methods = {"truth"};
    if (pipeline_has_fit()) {
      methods.push_back("functional");
      methods.push_back("paper");
    } else {
      std::cerr << "handkin demo: this build has no calibration yet: the estimator runs with the "
                   "simulator's truth.yaml as the model (labelled 'truth'); no fitted figures\n";
    }
    for (int s = 0; s < o->subjects; ++s) {
      const std::uint64_t seed = o->seed + static_cast<std::uint64_t>(s);
      const fs::path dir = recs / fmt::format("s{:02d}", seed);
      for (const auto& method : methods) {
        ManifestEntry e;
        e.subject = fmt::format("s{:02d}", seed);
        e.method = method;
        e.name = e.subject + "-" + method;
        e.calibration = {dir / "calibration"};
        for (const auto& p : kProtocols)
          if (std::string(p.name) != "calibration") e.recordings.push_back(dir / p.name);
        m.entries.push_back(std::move(e));
      }
    }
    BatchOptions opt;
    opt.out_dir = out / "eval";
    opt.jobs = jobs;
    const Results r = run_batch(m, default_pipeline(), opt);
    write_outputs(r, opt.out_dir);

    // 3. Print.
    std::cout << "\n" << comparison_text(r) << "\n";
    std::size_t failed = 0;
    for (const auto& s : r.status)
      if (!s.ok) {
        ++failed;
        std::cout << "FAILED " << s.entry << "/" << s.recording << " (" << s.stage
                  << "): " << s.message << "\n";
      }
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    std::cout << fmt::format("Tables: {}  Report: {}\n{}; demo total {:.0f} s\n",
                             (opt.out_dir / "summary.md").string(),
                             (opt.out_dir / "report.html").string(), throughput_line(r), secs);
    return failed ? 1 : 0;
  };
}

}  // namespace handkin::apps
