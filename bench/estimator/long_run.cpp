// Long run of the estimator (docs/reliability.md "Faults and long runs"): a simulated full-hand
// `free` recording (default 60 minutes) streamed through HandEstimator from imu.csv.gz, without
// holding the recording or the estimates in memory.
//
//   long_run [--duration-s 3600] [--seed 1] [--work DIR] [--check-every N] [--config FILE]
//
// 1. The recording is simulated and written to DIR/rec (imu.csv.gz, reference.csv.gz,
//    truth.yaml) by a child process, so the simulator's memory is not this process's (reused
//    when DIR/rec/imu.csv.gz exists already).
// 2. imu.csv.gz is streamed through HandEstimator (the model: truth.yaml, as in the accuracy
//    study) and reference.csv.gz alongside; each estimate row is scored and dropped.
// 3. Every N rows every filter covariance (five fingers, the hand) is checked: finite, symmetric
//    and positive definite (Cholesky).
// 4. Per 10 minutes of recording: fingertip RMS (mean over the fingers and the index), joint
//    angle RMS, the largest hand orientation error, the peak RSS (getrusage) and the current RSS
//    (/proc/self/statm); at the end the run time.
// Exit status 0 when no covariance check failed and no estimate was non-finite, else 1.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "handkin/estimator/estimator_params.h"
#include "handkin/estimator/hand_estimator.h"
#include "handkin/io/imu_csv.h"
#include "handkin/io/model_yaml.h"
#include "handkin/io/recording.h"
#include "handkin/io/table_csv.h"
#include "handkin/sim/simulator.h"

using namespace handkin;
namespace fs = std::filesystem;

namespace {

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: kB
}

double current_rss_mb() {
  std::ifstream in("/proc/self/statm");
  long pages_total = 0, pages_rss = 0;
  in >> pages_total >> pages_rss;
  return static_cast<double>(pages_rss) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / 1048576.0;
}

double cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

template <typename M>
bool spd(const M& P) {
  if (!P.allFinite()) return false;
  const double scale = std::max(1.0, P.cwiseAbs().maxCoeff());
  if ((P - P.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) return false;
  return P.llt().info() == Eigen::Success;
}

struct Window {
  double tip_sq[kNumFingers] = {};
  long tip_n[kNumFingers] = {};
  double ang_sq = 0;
  long rows = 0, finger_rows = 0, invalid_finger_rows = 0;
  double hand_worst_deg = 0;
  double hand_worst_t_s = 0;  ///< recording time of the largest hand error
};

}  // namespace

int main(int argc, char** argv) {
  double duration_s = 3600.0;
  std::uint64_t seed = 1;
  fs::path work;
  long check_every = 200;
  EstimatorParams params;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto val = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "long_run: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--duration-s")
      duration_s = std::stod(val());
    else if (a == "--seed")
      seed = std::stoull(val());
    else if (a == "--work")
      work = val();
    else if (a == "--check-every")
      check_every = std::stol(val());
    else if (a == "--config")
      params = read_estimator_params(val());
    else {
      std::fprintf(stderr,
                   "usage: long_run [--duration-s S] [--seed N] [--work DIR] [--check-every N] "
                   "[--config FILE]\n");
      return 2;
    }
  }
  if (work.empty())
    work = fs::temp_directory_path() / ("handkin_long_run_" + std::to_string(::getpid()));
  const fs::path rec_dir = work / "rec";
  const auto t_start = std::chrono::steady_clock::now();

  // 1. Simulate in a child process (its memory is its own).
  if (!fs::exists(rec_dir / "imu.csv.gz")) {
    fs::create_directories(work);
    std::printf("simulating %.0f s of `free` (seed %llu) into %s ...\n", duration_s,
                static_cast<unsigned long long>(seed), rec_dir.c_str());
    std::fflush(stdout);
    const pid_t pid = ::fork();
    if (pid == 0) {
      try {
        sim::SimOptions o;
        o.protocol = "free";
        o.seed = seed;
        o.duration_s = duration_s;
        sim::simulate_to_folder(o, rec_dir);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "long_run: simulation failed: %s\n", e.what());
        std::_Exit(1);
      }
      std::_Exit(0);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::fprintf(stderr, "long_run: the simulation failed\n");
      return 1;
    }
    rusage cu{};
    getrusage(RUSAGE_CHILDREN, &cu);
    const double sim_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    std::printf("simulated in %.0f s wall (simulator peak RSS %.0f MB, a separate process)\n",
                sim_s, static_cast<double>(cu.ru_maxrss) / 1024.0);
  } else {
    std::printf("reusing %s\n", rec_dir.c_str());
  }

  // 2. Stream.
  const HandModel model = io::read_model(rec_dir / "truth.yaml");
  const io::RecordingFiles files = io::find_recording(rec_dir);
  const io::RecordingMeta meta = io::read_recording_meta(files.recording_yaml);
  io::ImuCsvReader reader(files.imu);
  io::TableCsvReader ref(rec_dir / "reference.csv.gz");
  std::vector<std::size_t> c_tip(kNumFingers), c_ang(kNumFingers);
  for (Finger f : kAllFingers) {
    const std::string fn(finger_name(f));
    c_tip[static_cast<int>(f)] = *ref.column(fn + "_tip_x_mm");
    c_ang[static_cast<int>(f)] = *ref.column(joint_name(f, 0) + "_flex_deg");
    // The nine joint-angle columns are consecutive: <mcp>_{flex,abd,pro}, <pip>_..., <dip>_...
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) {
        static const char* names[] = {"flex", "abd", "pro"};
        if (*ref.column(joint_name(f, k) + "_" + names[a] + "_deg") !=
            c_ang[static_cast<int>(f)] + 3 * k + a) {
          std::fprintf(stderr, "long_run: unexpected reference column order\n");
          return 1;
        }
      }
  }
  const std::size_t c_hq = *ref.column("hand_qw");
  std::vector<double> rv(ref.columns().size());
  std::int64_t rt = 0;
  bool have_ref = false;

  HandEstimator est(model, params, RecordingInfo{meta.gyr_range_dps});
  const double rss_start = current_rss_mb();
  std::printf("streaming; RSS before the first sample %.1f MB (peak %.1f MB)\n", rss_start,
              peak_rss_mb());
  std::printf("%8s %9s %9s %9s %10s %9s %9s %9s %9s\n", "minutes", "tips_mm", "index_mm",
              "joint_deg", "hand_max", "at_s", "invalid", "peak_MB", "rss_MB");
  std::fflush(stdout);

  const auto t_stream = std::chrono::steady_clock::now();
  const double cpu0 = cpu_s();
  ImuSample s;
  HandEstimate e;
  long rows = 0, checks = 0, failed_checks = 0, non_finite = 0;
  std::int64_t t0 = -1;
  int next_report_min = 5;
  Window w, total;
  double max_P_diag = 0;
  auto score = [&](const HandEstimate& row) {
    while (!have_ref || rt < row.t_ns) {
      if (!ref.next(rt, rv)) return;
      have_ref = true;
    }
    if (rt != row.t_ns) return;
    for (Window* x : {&w, &total}) ++x->rows;
    if (row.hand_valid) {
      if (!row.q_G_H.coeffs().allFinite()) ++non_finite;
      const Quatd qr(rv[c_hq], rv[c_hq + 1], rv[c_hq + 2], rv[c_hq + 3]);
      const double d = angle_between(row.q_G_H, qr) * kDegPerRad;
      for (Window* x : {&w, &total}) {
        if (d > x->hand_worst_deg) {
          x->hand_worst_deg = d;
          x->hand_worst_t_s = static_cast<double>(row.t_ns - t0) * 1e-9;
        }
      }
    }
    for (Finger f : kAllFingers) {
      const int k = static_cast<int>(f);
      const auto& fe = row.fingers[k];
      if (!fe.valid) {
        for (Window* x : {&w, &total}) ++x->invalid_finger_rows;
        continue;
      }
      if (!fe.tip_mm.allFinite()) ++non_finite;
      const Vec3d tr(rv[c_tip[k]], rv[c_tip[k] + 1], rv[c_tip[k] + 2]);
      const double dt2 = (fe.tip_mm - tr).squaredNorm();
      double da2 = 0;
      for (int j = 0; j < 3; ++j)
        for (int a = 0; a < 3; ++a) {
          const double d = fe.angles_deg[j][a] - rv[c_ang[k] + 3 * j + a];
          da2 += d * d;
        }
      for (Window* x : {&w, &total}) {
        x->tip_sq[k] += dt2;
        ++x->tip_n[k];
        x->ang_sq += da2;
        ++x->finger_rows;
      }
    }
  };
  auto report = [&](double minutes, const Window& x) {
    double tips = 0;
    for (int k = 0; k < kNumFingers; ++k) tips += std::sqrt(x.tip_sq[k] / std::max(1L, x.tip_n[k]));
    std::printf("%8.1f %9.2f %9.2f %9.2f %10.2f %9.1f %9ld %9.1f %9.1f\n", minutes,
                tips / kNumFingers,
                std::sqrt(x.tip_sq[static_cast<int>(Finger::kIndex)] /
                          std::max(1L, x.tip_n[static_cast<int>(Finger::kIndex)])),
                std::sqrt(x.ang_sq / (9.0 * std::max(1L, x.finger_rows))), x.hand_worst_deg,
                x.hand_worst_t_s, x.invalid_finger_rows, peak_rss_mb(), current_rss_mb());
    std::fflush(stdout);
  };
  auto check = [&] {
    ++checks;
    bool ok = true;
    for (Finger f : kAllFingers) {
      const FingerFilter* ff = est.finger_filter(f);
      if (!ff || !ff->initialised()) continue;
      ok &= spd(ff->state().P);
      max_P_diag = std::max(max_P_diag, ff->state().P.diagonal().maxCoeff());
    }
    if (est.hand_filter().initialised()) ok &= spd(est.hand_filter().covariance());
    if (!ok) ++failed_checks;
  };
  auto on_row = [&](const HandEstimate& row) {
    if (t0 < 0) t0 = row.t_ns;
    score(row);
    if (++rows % check_every == 0) check();
    const double minutes = static_cast<double>(row.t_ns - t0) * 1e-9 / 60.0;
    if (minutes >= next_report_min) {
      report(next_report_min, w);
      w = Window{};
      next_report_min = next_report_min == 5 ? 10 : next_report_min + 10;
    }
  };
  while (reader.next(s)) {
    est.push(s);
    while (est.pop(&e)) on_row(e);
  }
  est.finish();
  while (est.pop(&e)) on_row(e);
  check();
  const double stream_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_stream).count();
  const double stream_cpu = cpu_s() - cpu0;
  const double rec_s = static_cast<double>(e.t_ns - t0) * 1e-9;
  report(rec_s / 60.0, w);
  std::printf("whole run:\n");
  report(rec_s / 60.0, total);
  std::printf(
      "%ld rows over %.1f min of recording; covariance checks %ld, failed %ld; non-finite "
      "estimates %ld; largest finger covariance diagonal %.3g\n"
      "filter restarts: fingers %lld, hand %lld; gaps %lld\n"
      "streaming (read imu.csv.gz + reference.csv.gz, estimate, score): %.1f s wall, %.1f s CPU "
      "(%.0fx real time)\n"
      "RSS: %.1f MB before the first sample, %.1f MB at the end (peak %.1f MB)\n",
      rows, rec_s / 60.0, checks, failed_checks, non_finite, max_P_diag,
      static_cast<long long>(est.finger_restarts()), static_cast<long long>(est.hand_restarts()),
      static_cast<long long>(est.gaps()), stream_s, stream_cpu, rec_s / stream_cpu, rss_start,
      current_rss_mb(), peak_rss_mb());
  return failed_checks == 0 && non_finite == 0 ? 0 : 1;
}
