// Accuracy study of the estimator on the simulator (docs/estimator.md). The model is the
// recording's truth.yaml (this isolates the estimator from the calibration); the metrics are
// eval's (score_trial, SPEC §8) on the estimates and the simulated reference, in memory.
//
//   estimator_accuracy [--seeds N | --seeds A-B] [--first-seed S] [--protocols a,b,...]
//                      [--variant normal|magfree|disturb] [--duration-s S] [--config FILE]
//                      [--detail] [--phases] [--dump DIR] [--ideal-joints] [--no-noise]
//                      [--trace-bias] [--uncalibrated-chips]
//
// --seeds A-B runs seeds A..B (the same as --seeds B-A+1 --first-seed A).
// --uncalibrated-chips drops the chips' scale/misalignment matrices from the truth model (a
// glove whose chips were not calibrated on the bench, like a model `handkin fit` writes); the
// biases, hard and soft iron stay.
// --detail prints, per trial, the worst joint angles of the repeatability protocols (estimated and
// reference range), the per-cycle PIP ranges of rapid and the per-contact distances of pinch.
// --phases (implies --detail) adds, for the six worst angles of the repeatability protocols, the
// error est - ref of each phase's value and its drift inside the phase (error over the last
// quarter of the trimmed phase minus the error over its first quarter).
// --trace-bias prints every finger's gyroscope-bias estimates every 5 s (the truth model carries
// the simulated turn-on biases, so they should stay near zero).
// --dump writes the estimates and the reference of each trial to DIR (CSV) for a closer look.
//
// Prints one line per trial with its key metric, then mean ± SD per protocol. For the `free`
// protocol the fingertip RMS is also reported per minute (divergence check of long runs).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "handkin/estimator/estimator_params.h"
#include "handkin/estimator/hand_estimator.h"
#include "handkin/eval/metrics.h"
#include "handkin/eval/score.h"
#include "handkin/io/table_csv.h"
#include "handkin/sim/simulator.h"

using namespace handkin;

namespace {

/// The whole of `s` as an integer >= lo, or a message and exit 2: a "6-10" or "5x" is not 6 or 5.
/// `value`, when given, is the A-B argument `s` is a part of, and the message names it.
int parse_int(const char* flag, const std::string& s, int lo, const std::string& value = {}) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || v < lo || v > 1000000) {
    if (value.empty())
      std::fprintf(stderr, "%s: found '%s', expected an integer >= %d\n", flag, s.c_str(), lo);
    else
      std::fprintf(stderr, "%s: found '%s', expected A-B with 0 <= A <= B\n", flag, value.c_str());
    std::exit(2);
  }
  return static_cast<int>(v);
}

double parse_positive(const char* flag, const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !(v > 0.0) || !std::isfinite(v)) {
    std::fprintf(stderr, "%s: found '%s', expected a positive number\n", flag, s.c_str());
    std::exit(2);
  }
  return v;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string x;
  while (std::getline(ss, x, ',')) out.push_back(x);
  return out;
}

const char* key_metric(const std::string& protocol) {
  if (protocol == "pinch") return "pinch_contact_rms_mm";
  if (protocol == "flat_repeat" || protocol == "mold_repeat") return "repeat_range_deg";
  if (protocol == "rapid") return "pip_range_within_3deg_share";
  return "index_tip_rms_norm_mm";
}

double metric(const std::vector<eval::Metric>& m, const std::string& name) {
  for (const auto& x : m)
    if (x.name == name) return x.value;
  return std::nan("");
}

void print_detail(const std::string& protocol, const eval::Trial& trial, bool phases) {
  const auto& ref = *trial.ref;
  if (protocol == "flat_repeat" || protocol == "mold_repeat") {
    const auto w =
        eval::phase_windows(trial.meta, protocol == "flat_repeat" ? "flat" : "clench", trial.t0_ns);
    const auto re = eval::repeatability(trial.est, w);
    const auto rr = eval::repeatability(ref, w);
    if (!re || !rr) return;
    std::vector<std::pair<double, std::string>> v;
    for (const auto& a : re->angles) {
      double r = std::nan("");
      for (const auto& b : rr->angles)
        if (b.column == a.column) r = b.range_deg;
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s %.2f (ref %.2f)", a.column.c_str(), a.range_deg, r);
      v.emplace_back(a.range_deg, buf);
    }
    std::sort(v.rbegin(), v.rend());
    std::printf("    worst:");
    for (std::size_t i = 0; i < std::min<std::size_t>(10, v.size()); ++i)
      std::printf("  %s", v[i].second.c_str());
    std::printf("\n");
    if (!phases) return;
    // Per phase of the worst angles: the error est - ref of the phase's value (the metric's
    // 20 %-trimmed mean), and the drift inside the phase (error over the last quarter of the
    // trimmed window minus the error over its first quarter).
    std::vector<eval::TimeWindow> first, last;
    for (const auto& x : w) {
      const std::int64_t len = x.end_ns - x.begin_ns;
      first.push_back({x.begin_ns + len / 10, x.begin_ns + len * 7 / 20});
      last.push_back({x.end_ns - len * 7 / 20, x.end_ns - len / 10});
    }
    const auto ef = eval::repeatability(trial.est, first, 0.0);
    const auto el = eval::repeatability(trial.est, last, 0.0);
    const auto rf = eval::repeatability(ref, first, 0.0);
    const auto rl = eval::repeatability(ref, last, 0.0);
    if (!ef || !el || !rf || !rl) return;
    auto find = [](const eval::RepeatabilityResult& r, const std::string& c) {
      for (const auto& a : r.angles)
        if (a.column == c) return &a;
      return static_cast<const eval::AngleRepeatability*>(nullptr);
    };
    for (std::size_t i = 0; i < std::min<std::size_t>(6, v.size()); ++i) {
      const std::string col = v[i].second.substr(0, v[i].second.find(' '));
      const auto *a = find(*re, col), *b = find(*rr, col), *af = find(*ef, col),
                 *al = find(*el, col), *bf = find(*rf, col), *bl = find(*rl, col);
      if (!a || !b || !af || !al || !bf || !bl) continue;
      std::printf("      %-16s err/phase:", col.c_str());
      for (std::size_t k = 0; k < a->phase_values_deg.size(); ++k)
        std::printf(" %+5.1f", a->phase_values_deg[k] - b->phase_values_deg[k]);
      std::printf("  | drift:");
      for (std::size_t k = 0; k < af->phase_values_deg.size(); ++k)
        std::printf(" %+5.1f", (al->phase_values_deg[k] - bl->phase_values_deg[k]) -
                                   (af->phase_values_deg[k] - bf->phase_values_deg[k]));
      std::printf("\n");
    }
  } else if (protocol == "rapid") {
    const auto d = eval::dynamic_range(trial.est, ref, trial.alignment);
    if (!d) return;
    std::printf("    cycles est-ref (deg):");
    for (const auto& c : d->cycles) std::printf(" %+.1f", c.est_range_deg - c.ref_range_deg);
    std::printf("\n");
  } else if (protocol == "pinch") {
    const auto w = eval::phase_windows(trial.meta, "contact", trial.t0_ns);
    const auto p = eval::pinch_contact(trial.est, &ref, &trial.alignment, w);
    if (!p) return;
    std::printf("    contacts est (ref) mm:");
    for (const auto& c : p->contacts) std::printf(" %.1f(%.1f)", c.est_rms_mm, c.ref_rms_mm);
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 5, first_seed = 1;
  std::vector<std::string> protocols = {"flexion",     "circles",     "pinch",
                                        "flat_repeat", "mold_repeat", "rapid"};
  std::string variant = "normal", config, dump;
  bool detail = false, phases = false, ideal_joints = false, no_noise = false, trace_bias = false,
       uncalibrated_chips = false;
  double duration_s = 0.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--seeds") {
      const std::string v = next();
      const auto dash = v.find('-');
      if (dash != std::string::npos && dash > 0) {  // A-B
        first_seed = parse_int("--seeds", v.substr(0, dash), 0, v);
        seeds = parse_int("--seeds", v.substr(dash + 1), first_seed, v) - first_seed + 1;
      } else {
        seeds = parse_int("--seeds", v, 1);
      }
    } else if (a == "--first-seed")
      first_seed = parse_int("--first-seed", next(), 0);
    else if (a == "--protocols")
      protocols = split(next());
    else if (a == "--variant")
      variant = next();
    else if (a == "--duration-s")
      duration_s = parse_positive("--duration-s", next());
    else if (a == "--config")
      config = next();
    else if (a == "--ideal-joints")
      ideal_joints = true;
    else if (a == "--no-noise")
      no_noise = true;
    else if (a == "--detail")
      detail = true;
    else if (a == "--phases")
      detail = phases = true;
    else if (a == "--trace-bias")
      trace_bias = true;
    else if (a == "--uncalibrated-chips")
      uncalibrated_chips = true;
    else if (a == "--dump")
      dump = next();
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  EstimatorParams params = config.empty() ? EstimatorParams{} : read_estimator_params(config);
  if (variant == "magfree") params.finger.use_magnetometer = false;

  std::map<std::string, std::vector<double>> key;
  std::map<std::string, std::vector<double>> tips;  // mean over fingers of tip RMS
  for (const auto& protocol : protocols) {
    for (int seed = first_seed; seed < first_seed + seeds; ++seed) {
      sim::SimOptions o;
      o.protocol = protocol;
      o.seed = static_cast<std::uint64_t>(seed);
      o.magnetic_disturbance = variant == "disturb";
      o.ideal_joints = ideal_joints;
      o.sensor_errors = !no_noise;
      if (duration_s > 0) o.duration_s = duration_s;
      sim::SimRecording rec = sim::simulate(o);
      if (uncalibrated_chips)
        for (auto& [sensor, in] : rec.truth.intrinsics) {
          in.gyr_scale_misalignment.reset();
          in.acc_scale_misalignment.reset();
        }
      const auto t_start = std::chrono::steady_clock::now();
      HandEstimator est(rec.truth, params, RecordingInfo{rec.meta.gyr_range_dps});
      eval::Trial trial;
      trial.meta = rec.meta;
      trial.t0_ns = rec.samples.front().t_ns;
      trial.est.columns = est.columns();
      trial.est.data.assign(est.columns().size(), {});
      std::vector<double> v(est.columns().size());
      HandEstimate e;
      auto drain = [&] {
        while (est.pop(&e)) {
          est.values(e, v.data());
          trial.est.t_ns.push_back(e.t_ns);
          for (std::size_t c = 0; c < v.size(); ++c) trial.est.data[c].push_back(v[c]);
        }
      };
      std::int64_t next_trace_ns = rec.samples.front().t_ns;
      for (const auto& s : rec.samples) {
        est.push(s);
        drain();
        if (trace_bias && s.t_ns >= next_trace_ns) {
          // The gyroscope-bias estimates (segment axes, deg/s) of every finger: the truth model
          // carries the turn-on biases, so anything beyond the random walk is an error.
          next_trace_ns = s.t_ns + 5'000'000'000;
          std::printf("    t %5.1f s bias deg/s:", (s.t_ns - rec.samples.front().t_ns) * 1e-9);
          for (Finger f : kAllFingers) {
            const FingerFilter* ff = est.finger_filter(f);
            if (!ff || !ff->initialised()) continue;
            std::printf("  %s", finger_name(f).data());
            for (int k = 0; k < kFingerSensors; ++k) {
              const Vec3d b = ff->state().bias_rad_s[k] * kDegPerRad;
              std::printf(" (%+.2f %+.2f %+.2f)", b.x(), b.y(), b.z());
            }
          }
          std::printf("\n");
        }
      }
      est.finish();
      drain();
      const double run_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      trial.ref = rec.reference;
      trial.truth = rec.truth;
      trial.alignment = eval::align_by_timestamp(trial.est, *trial.ref);
      const auto m = eval::score_trial(trial);
      double tip_sum = 0;
      int tip_n = 0;
      for (Finger f : kAllFingers) {
        const double t = metric(m, std::string(finger_name(f)) + "_tip_rms_norm_mm");
        if (!std::isnan(t)) tip_sum += t, ++tip_n;
      }
      const double k = metric(m, key_metric(protocol));
      key[protocol].push_back(k);
      tips[protocol].push_back(tip_sum / tip_n);
      const double dur = (rec.samples.back().t_ns - rec.samples.front().t_ns) * 1e-9;
      std::printf(
          "%-8s %-12s seed %2d  %-28s %8.3f  | tips mean %6.2f mm  index %6.2f mm  thumb %6.2f mm"
          "  joint rms %5.2f deg  sat %.3f  | %.0fx real time\n",
          variant.c_str(), protocol.c_str(), seed, key_metric(protocol), k, tip_sum / tip_n,
          metric(m, "index_tip_rms_norm_mm"), metric(m, "thumb_tip_rms_norm_mm"),
          metric(m, "joint_rms_mean_deg"), metric(m, "gyr_saturated_share"), dur / run_s);
      if (detail) print_detail(protocol, trial, phases);
      if (!dump.empty()) {
        std::filesystem::create_directories(dump);
        const std::string base =
            dump + "/" + variant + "_" + protocol + "_" + std::to_string(seed) + "_";
        io::write_table(trial.est, base + "est.csv");
        io::write_table(*trial.ref, base + "ref.csv");
      }
      if (protocol == "free") {
        // Per-minute RMS of the index tip: no divergence means no growth.
        const auto& ref = *trial.ref;
        const auto ci = trial.est.column("index_tip_x_mm");
        const auto cr = ref.column("index_tip_x_mm");
        const auto& al = trial.alignment;
        std::vector<double> sum(static_cast<std::size_t>(dur / 60.0) + 1, 0.0);
        std::vector<int> cnt(sum.size(), 0);
        for (std::size_t r = 0; r < al.size(); ++r) {
          const std::size_t a = al.est_row[r], b = al.ref_row[r];
          const std::size_t minute =
              static_cast<std::size_t>((trial.est.t_ns[a] - trial.t0_ns) * 1e-9 / 60.0);
          double d2 = 0;
          for (int c = 0; c < 3; ++c) {
            const double d = trial.est.data[*ci + c][a] - ref.data[*cr + c][b];
            d2 += d * d;
          }
          if (std::isnan(d2)) continue;
          sum[minute] += d2;
          ++cnt[minute];
        }
        std::printf("  index tip RMS per minute (mm):");
        for (std::size_t i = 0; i < sum.size(); ++i)
          if (cnt[i]) std::printf(" %.2f", std::sqrt(sum[i] / cnt[i]));
        std::printf("\n");
      }
      std::fflush(stdout);
    }
  }
  std::printf(
      "\nsummary (%s%s, %d seeds from %d): protocol, key metric mean ± SD, mean tip RMS over "
      "fingers mean ± SD\n",
      variant.c_str(), uncalibrated_chips ? ", uncalibrated chips" : "", seeds, first_seed);
  for (const auto& protocol : protocols) {
    auto ms = [](const std::vector<double>& x) {
      double m = 0, s = 0;
      for (double v : x) m += v;
      m /= x.size();
      for (double v : x) s += (v - m) * (v - m);
      s = x.size() > 1 ? std::sqrt(s / (x.size() - 1)) : 0.0;
      return std::make_pair(m, s);
    };
    const auto [km, ks] = ms(key[protocol]);
    const auto [tm, ts] = ms(tips[protocol]);
    std::printf("| %s | %s | %.3f ± %.3f | %.2f ± %.2f mm |\n", protocol.c_str(),
                key_metric(protocol), km, ks, tm, ts);
  }
  return 0;
}
