// Speed of the estimator on one core (docs/estimator.md):
//  - BM_FullHandStep: HandEstimator with a full hand (16 IMUs, 6 magnetometers, 200/100 Hz),
//    time per 200 Hz instant (target <= 20 us, i.e. >= 250x real time);
//  - BM_RunEndToEnd: run_recording on a 60 s recording folder (imu.csv.gz in, CSV out), with
//    the real-time factor as a counter (target >= 100x).
// The environment variable HANDKIN_BENCH_CONFIG names an estimator.yaml to use instead of the
// built-in defaults (to compare settings under the same machine load).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "handkin/estimator/estimator_params.h"
#include "handkin/estimator/hand_estimator.h"
#include "handkin/io/imu_csv.h"
#include "handkin/io/recording.h"
#include "handkin/sim/simulator.h"

namespace handkin {
namespace {

EstimatorParams params() {
  const char* file = std::getenv("HANDKIN_BENCH_CONFIG");
  return file ? read_estimator_params(file) : EstimatorParams{};
}

const sim::SimRecording& recording() {
  static const sim::SimRecording rec = [] {
    sim::SimOptions o;
    o.protocol = "free";
    o.seed = 1;
    o.duration_s = 60.0;
    return sim::simulate(o);
  }();
  return rec;
}

void BM_FullHandStep(benchmark::State& state) {
  const auto& rec = recording();
  const auto& samples = rec.samples;
  HandEstimator est(rec.truth, params(), RecordingInfo{rec.meta.gyr_range_dps});
  const std::int64_t span = samples.back().t_ns - samples.front().t_ns + 5'000'000;
  std::size_t i = 0;
  std::int64_t offset = 0;
  HandEstimate e;
  std::int64_t instants = 0;
  for (auto _ : state) {
    // One instant: all samples with the same timestamp (16 sensors).
    const std::int64_t t = samples[i].t_ns;
    while (i < samples.size() && samples[i].t_ns == t) {
      ImuSample s = samples[i++];
      s.t_ns += offset;
      est.push(s);
    }
    while (est.pop(&e)) benchmark::DoNotOptimize(e);
    ++instants;
    if (i == samples.size()) {
      i = 0;
      offset += span;
    }
  }
  state.counters["instants"] = static_cast<double>(instants);
  state.counters["x_real_time"] =
      benchmark::Counter(static_cast<double>(instants) * 0.005, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FullHandStep)->Unit(benchmark::kMicrosecond);

void BM_RunEndToEnd(benchmark::State& state) {
  const auto& rec = recording();
  const auto dir = std::filesystem::temp_directory_path() /
                   ("handkin_bench_estimator_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "rec");
  io::write_recording_meta(rec.meta, dir / "rec" / "recording.yaml");
  {
    io::ImuCsvWriter w(dir / "rec" / "imu.csv.gz");
    for (const auto& s : rec.samples) w.write(s);
    w.commit();
  }
  const double duration_s = (rec.samples.back().t_ns - rec.samples.front().t_ns) * 1e-9;
  for (auto _ : state) run_recording(rec.truth, params(), dir / "rec", dir / "est.csv");
  state.counters["x_real_time"] =
      benchmark::Counter(duration_s * state.iterations(), benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_RunEndToEnd)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace handkin

BENCHMARK_MAIN();
