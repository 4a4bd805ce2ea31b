// Accuracy study: simulated `calibration` recordings of several subjects, fitted by the
// functional and the paper method, compared with truth.yaml (which only this study reads).
// Usage: calib_study [N_SUBJECTS=5] [--seeds A-B] [--no-noise] [--ideal-joints] [--detail]
//                    [--functional-only | --paper-only] [--acc-bias-sigma S]
// --acc-bias-sigma S: FitOptions::acc_bias_sigma_m_s2 (0: accelerometer biases not fitted).
// --acc-bias-full: FitOptions::acc_bias_full_model = true (the offset is the accelerometer's bias
// everywhere, the hand's and the root joints' lever arms included).
// --neutral-sigma-deg A,B,C: FitOptions::neutral_sigma_deg (thumb CMC, MCP, the other joints).
// --no-pinch-roots: FitOptions::pinch_root_centres = false (the pinch fits the fingertip lengths
// alone).
// --full-bias-min-gamma G: FitOptions::full_bias_min_gamma_s2 (0: the full bias model whenever
// the offsets are fitted; negative: never, the nuisance mode unless --acc-bias-full).
// --max-samples N: FitOptions::max_samples_per_joint.
// --tissue-drift-sigma S: FitOptions::tissue_drift_sigma (0: the tissue drift is not fitted).
// --neighbour-tissue-sigma S: FitOptions::neighbour_tissue_sigma (0: the neighbour terms are not
//   fitted).
// --angular-acc-half-window H: DataOptions::angular_acc_half_window (1: the central difference).
// --no-acc-scale: FitOptions::fit_acc_scale = false (the accelerometers' scale and misalignment
//   not fitted).
// --no-systematic: FitOptions::systematic_in_covariance = false (covariance of the noise alone).
// --systematic-only bias|acc|gyr|tissue: that systematic term (with the bias term, which the
// accelerometer offset's prior sets) and no other.
// --chips-from-truth: the study (not the fit) takes each subject's gyroscope and accelerometer
// scale/misalignment matrices from its truth.yaml and passes them as the bench calibration of
// the chips (FitOptions::chips, as `handkin fit --chip-calibration FILE` does).
// --nominal-centres: score the centres, lengths and p_seg_imu against the centres the subject was
// drawn with instead of truth.yaml's functional ones (docs/simulator.md, "What truth.yaml says").
// --no-phases: the recordings' phases cleared before make_recording, as a recording.yaml without
// them (the fit detects the rests, the flex phase and the contacts); prints the detected flex
// spans beside the simulator's labels.
// --no-contacts: only the `contact` phases cleared (the fit detects the contacts).
// N_SUBJECTS runs seeds 1..N; --seeds A-B runs seeds A..B (so a long study can be split into
// several runs). --detail prints every segment's errors, the rotation error as a rotation vector
// in the segment frame (deg: x dorsal, y distal, z flexion axis) next to its reported sd.
// Prints a Markdown table per method (medians and worst cases) and the share of errors within
// three reported standard deviations, plus the fit time per subject on one core.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include "handkin/calib/calibration.h"
#include "handkin/sim/scenario.h"
#include "handkin/sim/simulator.h"
#include "study_stats.h"

using namespace handkin;

namespace {

using bench::median;
using bench::percentile;
using bench::worst;

struct Errors {
  std::vector<double> q_deg, len_pm_mm, len_tip_mm, root_mm, p_imu_mm, neutral_deg, time_s;
  /// Accelerometer bias error per IMU (m/s², norm) and the true bias's norm (the error of
  /// leaving it uncorrected).
  std::vector<double> acc_bias, acc_bias_none;
  /// Per finger IMU with a true accelerometer matrix T (truth.yaml): the error of the fitted
  /// matrix's symmetric part, |sym(T_fit - T)| (Frobenius; T_fit = I where none is written), and
  /// that of none, |sym(I - T)|.
  std::vector<double> acc_sym, acc_sym_none;
  int within = 0, total = 0;
  /// Per parameter group and axis (rotations: right-perturbation axes, i.e. the IMU's for
  /// q_seg_imu; vectors: the model's axes): errors within 3 reported sd, and the ratio
  /// |error| / sd of each.
  struct Group {
    std::array<int, 3> within{}, total{};
    std::vector<double> ratio;
  };
  std::map<std::string, Group> groups;
  /// Error vectors (fit - truth, mm) in the true segment's axes (x dorsal, y distal, z flexion
  /// axis), by name in kVectors: p_seg_imu per segment level, split into the part from the IMU
  /// position seen in the IMU's own axes (the joint centre c_c the fit finds there, rotated by the
  /// true R_seg_imu) and the part from the fitted segment axes' rotation (the rest); and
  /// next_centre_mm per segment level.
  std::map<std::string, std::vector<Vec3d>> vectors;
};

/// Error-vector names in print order.
const char* const kVectors[] = {
    "p_seg_imu proximal",        "p_seg_imu medial",          "p_seg_imu distal",
    "  proximal: IMU-axes part", "  proximal: rotation part", "  medial: IMU-axes part",
    "  medial: rotation part",   "  distal: IMU-axes part",   "  distal: rotation part",
    "next_centre proximal",      "next_centre medial",        "next_centre distal"};

/// Group names in print order.
const char* const kGroups[] = {"hand q_seg_imu",
                               "q_seg_imu proximal",
                               "q_seg_imu medial",
                               "q_seg_imu distal",
                               "p_seg_imu",
                               "root_centre",
                               "length (next_centre, prox/med)",
                               "fingertip (next_centre y)",
                               "q_neutral"};

bool g_detail = false;

void compare(const HandModel& fit, const HandModel& truth, Errors& e) {
  for (const auto& [s, in] : truth.intrinsics) {
    if (!in.acc_bias_m_s2) continue;
    const auto it = fit.intrinsics.find(s);
    const Vec3d b = it != fit.intrinsics.end() && it->second.acc_bias_m_s2
                        ? *it->second.acc_bias_m_s2
                        : Vec3d::Zero();
    e.acc_bias.push_back((b - *in.acc_bias_m_s2).norm());
    e.acc_bias_none.push_back(in.acc_bias_m_s2->norm());
    if (in.acc_scale_misalignment && s != kHandSensor) {
      const Mat3d T = *in.acc_scale_misalignment;
      const Mat3d Tf = it != fit.intrinsics.end() && it->second.acc_scale_misalignment
                           ? *it->second.acc_scale_misalignment
                           : Mat3d::Identity();
      auto sym = [](const Mat3d& m) { return Mat3d(0.5 * (m + m.transpose())); };
      e.acc_sym.push_back(sym(Tf - T).norm());
      e.acc_sym_none.push_back(sym(Mat3d::Identity() - T).norm());
    }
    if (g_detail) {
      // In the segment frame (x dorsal, y distal, z flexion axis).
      const Vec3d d = truth.q_seg_imu(s) * (b - *in.acc_bias_m_s2);
      const Vec3d t = truth.q_seg_imu(s) * *in.acc_bias_m_s2;
      std::printf(
          "  %-16s acc bias error (segment axes) [%6.3f %6.3f %6.3f] m/s2, true [%6.3f "
          "%6.3f %6.3f]\n",
          sensor_name(s).c_str(), d[0], d[1], d[2], t[0], t[1], t[2]);
    }
  }
  e.q_deg.push_back(angle_between(fit.hand_q_seg_imu, truth.hand_q_seg_imu) * kDegPerRad);
  if (g_detail) {
    const Vec3d d =
        quat_log<double>(fit.hand_q_seg_imu * truth.hand_q_seg_imu.conjugate()) * kDegPerRad;
    std::printf("  hand q %.2f [%6.2f %6.2f %6.2f]\n", e.q_deg.back(), d[0], d[1], d[2]);
  }
  // The headline figure counts root centres, q_seg_imu and p_seg_imu (as since ace6028); the
  // groups count every reported sd.
  auto group3 = [&](const std::string& g, const Vec3d& err, const Vec3d& sd, int first = 0,
                    int last = 2) {
    Errors::Group& gr = e.groups[g];
    for (int c = first; c <= last; ++c) {
      ++gr.total[c];
      if (std::abs(err[c]) <= 3.0 * sd[c]) ++gr.within[c];
      gr.ratio.push_back(sd[c] > 0 ? std::abs(err[c]) / sd[c] : (err[c] == 0 ? 0.0 : INFINITY));
    }
  };
  auto count3 = [&](double err, double sd) {
    ++e.total;
    if (err <= 3.0 * sd) ++e.within;
  };
  if (fit.uncertainty && fit.uncertainty->hand_q_seg_imu_deg)
    group3("hand q_seg_imu",
           quat_log<double>(truth.hand_q_seg_imu.conjugate() * fit.hand_q_seg_imu) * kDegPerRad,
           *fit.uncertainty->hand_q_seg_imu_deg);
  for (Finger f : kAllFingers) {
    if (!fit.has_finger(f) || !truth.has_finger(f)) continue;
    const FingerModel &a = fit.finger(f), &b = truth.finger(f);
    const Vec3d dr = a.root_centre_mm - b.root_centre_mm;
    e.root_mm.push_back(dr.norm());
    if (g_detail)
      std::printf("  %-6s root centre error [%6.2f %6.2f %6.2f] mm\n",
                  std::string(finger_name(f)).c_str(), dr[0], dr[1], dr[2]);
    const FingerUncertainty* fu =
        fit.uncertainty ? &*fit.uncertainty->fingers[static_cast<int>(f)] : nullptr;
    if (fu && fu->root_centre_mm)
      for (int c = 0; c < 3; ++c) count3(std::abs(dr[c]), (*fu->root_centre_mm)[c]);
    if (fu && fu->root_centre_mm) group3("root_centre", dr, *fu->root_centre_mm);
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const SegmentModel &sa = a.segments[k], &sb = b.segments[k];
      const double dq = angle_between(sa.q_seg_imu, sb.q_seg_imu) * kDegPerRad;
      e.q_deg.push_back(dq);
      const double dl = std::abs(sa.length_mm() - sb.length_mm());
      (k < 2 ? e.len_pm_mm : e.len_tip_mm).push_back(dl);
      const Vec3d dp = sa.p_seg_imu_mm - sb.p_seg_imu_mm;
      e.p_imu_mm.push_back(dp.norm());
      // The same error from the IMU's point of view: the segment origin in the IMU's axes is
      // R_imu_seg (-p); its error, turned into the true segment axes, is what the centre fit got
      // wrong; the rest of dp comes from the fitted axes' rotation.
      const Vec3d c_fit = sa.q_seg_imu.conjugate() * sa.p_seg_imu_mm;
      const Vec3d c_true = sb.q_seg_imu.conjugate() * sb.p_seg_imu_mm;
      const Vec3d dp_imu = sb.q_seg_imu * (c_fit - c_true);
      const Vec3d dn = sa.next_centre_mm - sb.next_centre_mm;
      const char* const level[] = {"proximal", "medial", "distal"};
      e.vectors[std::string("p_seg_imu ") + level[k]].push_back(dp);
      e.vectors[std::string("  ") + level[k] + ": IMU-axes part"].push_back(dp_imu);
      e.vectors[std::string("  ") + level[k] + ": rotation part"].push_back(dp - dp_imu);
      e.vectors[std::string("next_centre ") + level[k]].push_back(dn);
      e.neutral_deg.push_back(angle_between(a.joints[k].q_neutral, b.joints[k].q_neutral) *
                              kDegPerRad);
      if (g_detail) {
        // Error rotation in the segment frame: R_fit = Exp(d) R_true (seg ← imu).
        const Vec3d d = quat_log<double>(sa.q_seg_imu * sb.q_seg_imu.conjugate()) * kDegPerRad;
        std::printf(
            "  %-6s %d q %5.2f [%6.2f %6.2f %6.2f] sd [%s] p %5.2f len %5.2f neutral %6.2f"
            " | p [%6.2f %6.2f %6.2f] (IMU axes [%6.2f %6.2f %6.2f]) next [%6.2f %6.2f %6.2f]\n",
            std::string(finger_name(f)).c_str(), k, dq, d[0], d[1], d[2],
            fu && fu->segments[k].q_seg_imu_deg
                ? (std::to_string((*fu->segments[k].q_seg_imu_deg)[0]).substr(0, 4) + " " +
                   std::to_string((*fu->segments[k].q_seg_imu_deg)[1]).substr(0, 4) + " " +
                   std::to_string((*fu->segments[k].q_seg_imu_deg)[2]).substr(0, 4))
                      .c_str()
                : "-",
            dp.norm(), sa.length_mm() - sb.length_mm(),
            angle_between(a.joints[k].q_neutral, b.joints[k].q_neutral) * kDegPerRad, dp[0], dp[1],
            dp[2], dp_imu[0], dp_imu[1], dp_imu[2], dn[0], dn[1], dn[2]);
      }
      if (fu && fu->segments[k].q_seg_imu_deg) {
        const Vec3d d = quat_log<double>(sb.q_seg_imu.conjugate() * sa.q_seg_imu) * kDegPerRad;
        for (int c = 0; c < 3; ++c) count3(std::abs(d[c]), (*fu->segments[k].q_seg_imu_deg)[c]);
        for (int c = 0; c < 3; ++c) count3(std::abs(dp[c]), (*fu->segments[k].p_seg_imu_mm)[c]);
        group3(k == 0 ? "q_seg_imu proximal" : (k == 1 ? "q_seg_imu medial" : "q_seg_imu distal"),
               d, *fu->segments[k].q_seg_imu_deg);
        group3("p_seg_imu", dp, *fu->segments[k].p_seg_imu_mm);
      }
      if (fu && fu->segments[k].next_centre_mm) {
        if (k < 2)
          group3("length (next_centre, prox/med)", dn, *fu->segments[k].next_centre_mm);
        else
          group3("fingertip (next_centre y)", dn, *fu->segments[k].next_centre_mm, 1, 1);
      }
      if (fu && fu->joints_q_neutral_deg[k])
        group3("q_neutral",
               quat_log<double>(b.joints[k].q_neutral.conjugate() * a.joints[k].q_neutral) *
                   kDegPerRad,
               *fu->joints_q_neutral_deg[k]);
    }
  }
}

void print(const char* name, const Errors& e) {
  std::printf("\n### %s\n\n| quantity | median | worst |\n|---|--:|--:|\n", name);
  std::printf("| q_seg_imu error (deg) | %.2f | %.2f |\n", median(e.q_deg), worst(e.q_deg));
  std::printf("| proximal/medial length error (mm) | %.2f | %.2f |\n", median(e.len_pm_mm),
              worst(e.len_pm_mm));
  std::printf("| fingertip length error (mm) | %.2f | %.2f |\n", median(e.len_tip_mm),
              worst(e.len_tip_mm));
  std::printf("| MCP/CMC centre error (mm) | %.2f | %.2f |\n", median(e.root_mm), worst(e.root_mm));
  std::printf("| p_seg_imu error (mm) | %.2f | %.2f |\n", median(e.p_imu_mm), worst(e.p_imu_mm));
  std::printf("| q_neutral error (deg) | %.2f | %.2f |\n", median(e.neutral_deg),
              worst(e.neutral_deg));
  if (!e.acc_bias.empty())
    std::printf(
        "| accelerometer bias error per IMU, norm (m/s²; uncorrected: %.3f / %.3f) | %.3f "
        "| %.3f |\n",
        median(e.acc_bias_none), worst(e.acc_bias_none), median(e.acc_bias), worst(e.acc_bias));
  if (!e.acc_sym.empty())
    std::printf(
        "| accelerometer matrix error per finger IMU, symmetric part, Frobenius (uncorrected: "
        "%.4f / %.4f) | %.4f | %.4f |\n",
        median(e.acc_sym_none), worst(e.acc_sym_none), median(e.acc_sym), worst(e.acc_sym));
  std::printf("| fit CPU time per subject, one core (s) | %.2f | %.2f |\n", median(e.time_s),
              worst(e.time_s));
  if (!e.vectors.empty()) {
    std::printf(
        "\nError vectors (fit - truth, mm, true segment axes: x dorsal, y distal, z flexion "
        "axis; for p_seg_imu the part from the IMU position in the IMU's axes and the part from "
        "the fitted axes' rotation)\n\n| vector | n | median x / y / z | median |x| / |y| / |z| "
        "| 95th pct |x| / |y| / |z| | median norm |\n|---|--:|--:|--:|--:|--:|\n");
    for (const char* name : kVectors) {
      const auto it = e.vectors.find(name);
      if (it == e.vectors.end()) continue;
      std::array<std::vector<double>, 3> sgn, mag;
      std::vector<double> nrm;
      for (const Vec3d& v : it->second) {
        for (int c = 0; c < 3; ++c) {
          sgn[c].push_back(v[c]);
          mag[c].push_back(std::abs(v[c]));
        }
        nrm.push_back(v.norm());
      }
      std::printf(
          "| %s | %zu | %.2f / %.2f / %.2f | %.2f / %.2f / %.2f | %.2f / %.2f / %.2f | %.2f |\n",
          name, nrm.size(), median(sgn[0]), median(sgn[1]), median(sgn[2]), median(mag[0]),
          median(mag[1]), median(mag[2]), percentile(mag[0], 0.95), percentile(mag[1], 0.95),
          percentile(mag[2], 0.95), median(nrm));
    }
  }
  if (e.total > 0)
    std::printf(
        "\nErrors within 3 reported sd (root centres, q_seg_imu, p_seg_imu): %d of %d (%.1f "
        "%%)\n",
        e.within, e.total, 100.0 * e.within / e.total);
  if (!e.groups.empty()) {
    std::printf(
        "\n| group | within 3 sd, x | y | z | all | median / 90th pct / worst \\|err\\|/sd "
        "|\n|---|--:|--:|--:|--:|--:|\n");
    int w_all = 0, t_all = 0;
    for (const char* g : kGroups) {
      const auto it = e.groups.find(g);
      if (it == e.groups.end()) continue;
      const Errors::Group& gr = it->second;
      std::printf("| %s |", g);
      int w = 0, t = 0;
      for (int c = 0; c < 3; ++c) {
        if (gr.total[c] > 0)
          std::printf(" %d/%d |", gr.within[c], gr.total[c]);
        else
          std::printf(" – |");
        w += gr.within[c];
        t += gr.total[c];
      }
      std::vector<double> r = gr.ratio;
      std::sort(r.begin(), r.end());
      std::printf(" %.1f %% | %.2f / %.2f / %.2f |\n", 100.0 * w / t, median(r),
                  r[std::min(r.size() - 1, r.size() * 9 / 10)], worst(r));
      w_all += w;
      t_all += t;
    }
    std::printf("\nEvery reported sd: %d of %d errors within 3 sd (%.1f %%)\n", w_all, t_all,
                100.0 * w_all / t_all);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int first = 1, last = 5;
  bool noise = true, ideal_joints = false, paper_too = true, functional_too = true;
  double acc_bias_sigma = calib::FitOptions{}.acc_bias_sigma_m_s2;
  int max_samples = calib::FitOptions{}.max_samples_per_joint;
  double tissue_drift_sigma = calib::FitOptions{}.tissue_drift_sigma;
  double neighbour_tissue_sigma = calib::FitOptions{}.neighbour_tissue_sigma;
  calib::DataOptions data_options;
  bool systematic = calib::FitOptions{}.systematic_in_covariance;
  bool chips_from_truth = false, nominal_centres = false;
  bool acc_bias_full = calib::FitOptions{}.acc_bias_full_model;
  std::array<double, 3> neutral_sigma = calib::FitOptions{}.neutral_sigma_deg;
  bool pinch_roots = calib::FitOptions{}.pinch_root_centres;
  double full_bias_gamma = calib::FitOptions{}.full_bias_min_gamma_s2;
  bool no_phases = false, no_contacts = false;
  bool fit_acc_scale = calib::FitOptions{}.fit_acc_scale;
  std::string only;  // one systematic term alone (the others' sd set to 0)
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--no-noise") == 0) {
      noise = false;
    } else if (std::strcmp(argv[i], "--ideal-joints") == 0) {
      ideal_joints = true;
    } else if (std::strcmp(argv[i], "--detail") == 0) {
      g_detail = true;
    } else if (std::strcmp(argv[i], "--functional-only") == 0) {
      paper_too = false;
    } else if (std::strcmp(argv[i], "--paper-only") == 0) {
      functional_too = false;
    } else if (std::strcmp(argv[i], "--acc-bias-sigma") == 0 && i + 1 < argc) {
      acc_bias_sigma = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--tissue-drift-sigma") == 0 && i + 1 < argc) {
      tissue_drift_sigma = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--angular-acc-half-window") == 0 && i + 1 < argc) {
      data_options.angular_acc_half_window = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--neighbour-tissue-sigma") == 0 && i + 1 < argc) {
      neighbour_tissue_sigma = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--chips-from-truth") == 0) {
      chips_from_truth = true;
    } else if (std::strcmp(argv[i], "--nominal-centres") == 0) {
      nominal_centres = true;
    } else if (std::strcmp(argv[i], "--acc-bias-full") == 0) {
      acc_bias_full = true;
    } else if (std::strcmp(argv[i], "--no-phases") == 0) {
      no_phases = true;
    } else if (std::strcmp(argv[i], "--no-acc-scale") == 0) {
      fit_acc_scale = false;
    } else if (std::strcmp(argv[i], "--no-contacts") == 0) {
      no_contacts = true;
    } else if (std::strcmp(argv[i], "--full-bias-min-gamma") == 0 && i + 1 < argc) {
      full_bias_gamma = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--no-pinch-roots") == 0) {
      pinch_roots = false;
    } else if (std::strcmp(argv[i], "--neutral-sigma-deg") == 0 && i + 1 < argc) {
      if (std::sscanf(argv[++i], "%lf,%lf,%lf", &neutral_sigma[0], &neutral_sigma[1],
                      &neutral_sigma[2]) != 3) {
        std::fprintf(stderr, "--neutral-sigma-deg: found '%s', expected CMC,MCP,OTHERS in deg\n",
                     argv[i]);
        return 2;
      }
    } else if (std::strcmp(argv[i], "--no-systematic") == 0) {
      systematic = false;
    } else if (std::strcmp(argv[i], "--systematic-only") == 0 && i + 1 < argc) {
      only = argv[++i];
      if (only != "bias" && only != "acc" && only != "gyr" && only != "tissue") {
        std::fprintf(stderr, "--systematic-only: found '%s', expected bias, acc, gyr or tissue\n",
                     only.c_str());
        return 2;
      }
    } else if (std::strcmp(argv[i], "--max-samples") == 0 && i + 1 < argc) {
      max_samples = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) {
      if (std::sscanf(argv[++i], "%d-%d", &first, &last) != 2 || first < 0 || last < first) {
        std::fprintf(stderr, "--seeds: found '%s', expected A-B with 0 <= A <= B\n", argv[i]);
        return 2;
      }
    } else {
      first = 1;
      last = std::atoi(argv[i]);
      if (last < 1) {
        std::fprintf(stderr, "found '%s', expected a number of subjects >= 1\n", argv[i]);
        return 2;
      }
    }
  }
  const int n = last - first + 1;
  Errors functional, paper;
  for (int s = first; s <= last; ++s) {
    sim::SimOptions so;
    so.protocol = "calibration";
    so.seed = static_cast<std::uint64_t>(s);
    so.sensor_errors = noise;
    so.ideal_joints = ideal_joints;
    const sim::SimRecording rec = sim::simulate(so);
    io::RecordingMeta meta = rec.meta;
    if (no_phases) meta.phases.clear();  // as a recording.yaml without `phases`
    if (no_contacts)
      meta.phases.erase(std::remove_if(meta.phases.begin(), meta.phases.end(),
                                       [](const io::Phase& p) { return p.label == "contact"; }),
                        meta.phases.end());
    const calib::CalibRecording cr =
        calib::make_recording(meta, rec.samples, "subject " + std::to_string(s), data_options);
    std::printf("subject %d: %.1f s recorded\n", s, cr.size * cr.dt_s);
    if (no_phases) {
      // What the fit will label as flexion (detect_flexion) against the simulator's own labels.
      std::printf("  flex detected:");
      for (const calib::PhaseSpan& p : calib::detect_flexion(cr, data_options))
        std::printf(" %.1f-%.1f", cr.t0_s + p.begin * cr.dt_s, cr.t0_s + p.end * cr.dt_s);
      std::printf(" s; labelled:");
      for (const io::Phase& p : rec.meta.phases)
        std::printf(" %s %.1f-%.1f", p.label.c_str(), p.start_s, p.end_s);
      std::printf(" s\n");
    }
    HandModel reference = rec.truth;
    if (nominal_centres) {  // the centres the subject was drawn with, not truth.yaml's functional
      const sim::Scenario sc(so);
      for (Finger f : kAllFingers) {
        if (!reference.has_finger(f)) continue;
        FingerModel& r = *reference.fingers[static_cast<int>(f)];
        const FingerModel& nominal = sc.hand().model.finger(f);
        r.root_centre_mm = nominal.root_centre_mm;
        for (int k = 0; k < kSegmentsPerFinger; ++k) {
          r.segments[k].next_centre_mm = nominal.segments[k].next_centre_mm;
          r.segments[k].p_seg_imu_mm = nominal.segments[k].p_seg_imu_mm;
        }
      }
    }
    for (int m = functional_too ? 0 : 1; m < (paper_too ? 2 : 1); ++m) {
      calib::FitOptions fo;
      fo.method = m == 0 ? calib::Method::kFunctional : calib::Method::kPaper;
      fo.acc_bias_sigma_m_s2 = acc_bias_sigma;
      fo.acc_bias_full_model = acc_bias_full;
      fo.fit_acc_scale = fit_acc_scale;
      fo.neutral_sigma_deg = neutral_sigma;
      fo.pinch_root_centres = pinch_roots;
      fo.full_bias_min_gamma_s2 = full_bias_gamma;
      fo.max_samples_per_joint = max_samples;
      fo.tissue_drift_sigma = tissue_drift_sigma;
      fo.neighbour_tissue_sigma = neighbour_tissue_sigma;
      fo.data = data_options;
      fo.systematic_in_covariance = systematic;
      if (chips_from_truth)
        for (const auto& [id, in] : rec.truth.intrinsics) {
          if (!in.gyr_scale_misalignment && !in.acc_scale_misalignment) continue;
          fo.chips[id].gyr_scale_misalignment = in.gyr_scale_misalignment;
          fo.chips[id].acc_scale_misalignment = in.acc_scale_misalignment;
        }
      if (!only.empty()) {
        // The bias term is the one acc_bias_sigma_m_s2 gives where no offset is fitted; it
        // cannot be switched off alone without changing the fit, so "bias" is the others at 0
        // and the others are shown with it.
        if (only != "acc") fo.acc_scale_sd = fo.acc_misalignment_sd_rad = 0.0;
        if (only != "gyr") fo.gyr_scale_sd = fo.gyr_misalignment_sd_rad = 0.0;
        if (only != "tissue") fo.tissue_rotation_sd = {0.0, 0.0};
      }
      const std::clock_t c0 = std::clock();
      const HandModel fit = calib::fit(std::vector<calib::CalibRecording>{cr}, fo);
      // Processor time of this process (the fit is single-threaded): one core's time, whatever
      // else loads the machine.
      const double dt = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      Errors& e = m == 0 ? functional : paper;
      e.time_s.push_back(dt);
      if (g_detail) std::printf(" %s, seed %d:\n", m == 0 ? "functional" : "paper", s);
      compare(fit, reference, e);
    }
  }
  std::printf("\n%d subjects (seeds %d-%d), protocol calibration, %s%s%s%s\n", n, first, last,
              noise ? "sensor errors on (SPEC §9)" : "ideal sensors",
              ideal_joints ? ", ideal joints" : "",
              chips_from_truth ? ", chips' scale/misalignment from truth.yaml" : "",
              nominal_centres ? ", against the nominal joint centres" : "");
  if (functional_too) print("functional", functional);
  if (paper_too) print("paper (eq. 34 + anthropometry)", paper);
  return 0;
}
