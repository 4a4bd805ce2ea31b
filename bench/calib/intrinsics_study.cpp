// Accuracy study of the magnetometer intrinsics: simulated `calibration` recordings (all five
// fingers), the intrinsics step of `handkin fit` (calib::add_intrinsics: ellipsoid fit where the
// directions cover the sphere, the attitude-aided fit elsewhere), compared with truth.yaml (which
// only this study reads).
// Usage: intrinsics_study [--seeds A-B] [--disturbance] [--fixed-gyr-scale] [--no-accelerometer]
//                         [--acc-window S] [--heading] [--static S] [--detail]
// (the last four change the attitude-aided fit's column "attitude h err" only, not the pipeline's)
// Prints per seed and magnetometer: the ellipsoid's coverage, the hard-iron error of the
// pipeline's choice and of the attitude-aided fit alone (with its reported sd and verdict), the
// soft iron's shape error, and the heading error of the corrected field (angle between the
// horizontal parts of the fitted and the true corrected field, the up from the accelerometer)
// over the recording; then medians and worst cases, uncorrected ("before") next to fitted.
// --heading also runs the estimator on a `flexion` recording of the same subject and glove with
// truth.yaml, with the hand's magnetometer intrinsics replaced by the fitted ones, and without
// them, and prints the hand heading error RMS of each.
// Coverage of the reported standard deviations (the `uncertainty` block add_intrinsics writes):
// per quantity (every IMU's gyroscope bias, the fingertips' ellipsoid hard iron, the hand's
// attitude-aided hard iron) and axis, the error against truth.yaml over the sd: the share within
// 3 sd and the median |error|/sd (0.67 for a calibrated Gaussian sd). The gyroscope bias's truth
// is the turn-on bias at the recording's start (the bias then random-walks, which its sd covers).
// The attitude-aided fit's row is repeated with the model's covariance alone (its sd without the
// own-acceleration term, AttitudeMagCalibration::hard_iron_model_sd_ut) for comparison.
// --static S adds a `static` recording of S seconds of the same subject and glove to the fit (its
// Allan fit then gives the bias random walk, and its rests enter the gyroscope bias).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "handkin/calib/calibration.h"
#include "handkin/calib/data.h"
#include "handkin/calib/intrinsics.h"
#include "handkin/estimator/hand_estimator.h"
#include "handkin/sim/simulator.h"
#include "study_stats.h"

using namespace handkin;

namespace {

using bench::median;
using bench::worst;
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
}

/// Shape of a soft iron: S / cbrt(det S) (the scale is a convention, not an error).
Mat3d shape(const Mat3d& S) { return S / std::cbrt(S.determinant()); }

/// Heading error (deg) of the corrected field S (m - h) against the true one, per grid sample:
/// the angle between their parts perpendicular to the up direction (accelerometer).
std::vector<double> heading_errors(const calib::CalibRecording& rec, SensorId s, const Mat3d& S,
                                   const Vec3d& h, const Mat3d& S_true, const Vec3d& h_true) {
  std::vector<double> out;
  const calib::SensorSeries& ser = rec.sensors[s];
  for (std::size_t n = 0; n < rec.size; n += 5) {
    const Vec3d& m = ser.mag_ut[n];
    if (!m.allFinite()) continue;
    const Vec3d up = ser.acc_m_s2[n].normalized();
    Vec3d a = S * (m - h), b = S_true * (m - h_true);
    a -= a.dot(up) * up;
    b -= b.dot(up) * up;
    out.push_back(std::atan2(a.cross(b).dot(up), a.dot(b)) * kDegPerRad);
  }
  return out;
}

std::string fmtv(const Vec3d& v) {
  char b[96];
  std::snprintf(b, sizeof b, "%.3f %.3f %.3f", v.x(), v.y(), v.z());
  return b;
}

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return v.empty() ? NAN : std::sqrt(s / v.size());
}

/// Errors over standard deviations of one quantity, per axis.
struct Coverage {
  std::vector<double> ratio, err, sd;
  void add(const Vec3d& est, const Vec3d& truth, const Vec3d& sd_v) {
    for (int a = 0; a < 3; ++a) {
      err.push_back(std::abs(est[a] - truth[a]));
      sd.push_back(sd_v[a]);
      ratio.push_back(err.back() / sd_v[a]);
    }
  }
  void print(const char* name, double unit_scale) const {
    int within = 0;
    for (double r : ratio) within += r <= 3.0 ? 1 : 0;
    std::vector<double> e, d;
    for (double v : err) e.push_back(v * unit_scale);
    for (double v : sd) d.push_back(v * unit_scale);
    std::printf("| %s | %zu | %d/%zu (%.0f %%) | %.2f | %.2f | %.3g / %.3g | %.3g |\n", name,
                ratio.size(), within, ratio.size(),
                ratio.empty() ? NAN : 100.0 * within / ratio.size(), median(ratio), worst(ratio),
                median(e), worst(e), median(d));
  }
};

struct Stats {
  std::vector<double> before_ut, after_ut, attitude_ut, attitude_shape, shape_before, shape_after,
      head_before, head_after, head_p95_after, sd_ut;
  int within3 = 0, total3 = 0;
};

/// Hand heading error RMS (deg) of the estimator on a recording with a model, against the
/// reference q_G_H: q_err = q_est q_ref⁻¹, heading 2 atan|z/w| (eval/orientation.h's definition).
double heading_rms_deg(const sim::SimRecording& rec, const HandModel& model) {
  HandEstimator est(model, EstimatorParams{}, RecordingInfo{rec.meta.gyr_range_dps});
  std::vector<HandEstimate> out;
  HandEstimate e;
  for (const ImuSample& s : rec.samples) {
    est.push(s);
    while (est.pop(&e)) out.push_back(e);
  }
  est.finish();
  while (est.pop(&e)) out.push_back(e);
  const io::Table& ref = rec.reference;
  const auto cw = ref.column("hand_qw"), cx = ref.column("hand_qx"), cy = ref.column("hand_qy"),
             cz = ref.column("hand_qz");
  if (!cw || !cx || !cy || !cz) return NAN;
  std::size_t j = 0;
  double ss = 0.0;
  int n = 0;
  for (const HandEstimate& h : out) {
    while (j < ref.t_ns.size() && ref.t_ns[j] < h.t_ns) ++j;
    if (j == ref.t_ns.size()) break;
    if (ref.t_ns[j] != h.t_ns || !h.hand_valid) continue;
    const Quatd q_ref(ref.data[*cw][j], ref.data[*cx][j], ref.data[*cy][j], ref.data[*cz][j]);
    const Quatd d = h.q_G_H * q_ref.conjugate();
    const double a = 2.0 * std::atan(std::abs(d.z() / d.w()));
    ss += a * a;
    ++n;
  }
  return n ? std::sqrt(ss / n) * kDegPerRad : NAN;
}

const char* verdict_name(Verdict v) {
  return v == Verdict::kIdentified ? "identified" : v == Verdict::kWeak ? "weak" : "not_excited";
}

}  // namespace

int main(int argc, char** argv) {
  int first = 1, last = 5;
  double static_s = 0.0;
  bool disturbance = false, detail = false, heading = false;
  Coverage cov_gyr, cov_ell, cov_att, cov_att_model;
  std::vector<double> head_truth, head_fitted, head_none;
  calib::AttitudeMagOptions aopt;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) {
      if (std::sscanf(argv[++i], "%d-%d", &first, &last) != 2) {
        std::fprintf(stderr, "--seeds: expected A-B, found '%s'\n", argv[i]);
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--disturbance")) {
      disturbance = true;
    } else if (!std::strcmp(argv[i], "--fixed-gyr-scale")) {
      aopt.fit_gyr_scale = false;
    } else if (!std::strcmp(argv[i], "--no-accelerometer")) {
      aopt.use_accelerometer = false;
    } else if (!std::strcmp(argv[i], "--acc-window") && i + 1 < argc) {
      aopt.acc_window_s = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--heading")) {
      heading = true;
    } else if (!std::strcmp(argv[i], "--detail")) {
      detail = true;
    } else if (!std::strcmp(argv[i], "--static") && i + 1 < argc) {
      static_s = std::atof(argv[++i]);
      if (!(static_s >= 10.0)) {
        std::fprintf(stderr, "--static: expected seconds >= 10, found '%s'\n", argv[i]);
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      std::printf(
          "intrinsics_study [--seeds A-B] [--disturbance] [--fixed-gyr-scale] "
          "[--no-accelerometer] [--acc-window S] [--heading] [--static S] [--detail]\n"
          "  Simulated `calibration` recordings (all five fingers) per seed; the intrinsics step\n"
          "  of `handkin fit` (add_intrinsics) against truth.yaml: magnetometer hard and soft\n"
          "  iron per IMU, and the coverage of the reported sds (gyroscope bias, ellipsoid and\n"
          "  attitude-aided hard iron: share of errors within 3 sd, median |err|/sd).\n"
          "  --seeds A-B         seeds (default 1-5)\n"
          "  --disturbance       magnetic disturbance in the recordings\n"
          "  --fixed-gyr-scale, --no-accelerometer, --acc-window S\n"
          "                      options of the attitude-aided fit's own column only\n"
          "  --heading           also the estimator on `flexion` with the fitted hand intrinsics\n"
          "  --static S          add a `static` recording of S s (noise, bias random walk)\n"
          "  --detail            the attitude-aided fit's reasons, CPU time\n");
      return 0;
    } else {
      std::fprintf(stderr,
                   "unknown argument '%s': expected --seeds A-B, --disturbance, "
                   "--fixed-gyr-scale, --no-accelerometer, --acc-window S, --heading, --static S, "
                   "--detail, --help\n",
                   argv[i]);
      return 2;
    }
  }
  Stats hand, tips;
  std::printf(
      "| seed | sensor | coverage | pipeline | h err before / after (uT) | attitude h err "
      "(uT) | attitude sd (uT) | verdict | S shape err before / after | heading rms "
      "before / after (deg) |\n|---|---|--:|---|--:|--:|--:|---|--:|--:|\n");
  for (int seed = first; seed <= last; ++seed) {
    sim::SimOptions so;
    so.protocol = "calibration";
    so.seed = static_cast<std::uint64_t>(seed);
    so.magnetic_disturbance = disturbance;
    const sim::SimRecording rec = sim::simulate(so);
    const calib::CalibRecording cr = calib::make_recording(rec.meta, rec.samples, "calibration");
    std::vector<calib::CalibRecording> recs = {cr};
    if (static_s > 0.0) {
      sim::SimOptions st = so;
      st.protocol = "static";
      st.duration_s = static_s;
      const sim::SimRecording srec = sim::simulate(st);
      recs.push_back(calib::make_recording(srec.meta, srec.samples, "static"));
    }
    HandModel m;
    m.fit = FitReport{};
    m.uncertainty = ModelUncertainty{};
    const std::clock_t c0 = std::clock();
    calib::add_intrinsics(recs, calib::FitOptions{}, m);
    // Coverage of the gyroscope biases' sds (every IMU) against the turn-on bias.
    for (SensorId s = 0; s < kNumSensors; ++s) {
      const auto it = rec.truth.intrinsics.find(s);
      if (it == rec.truth.intrinsics.end() || !it->second.gyr_bias_rad_s) continue;
      const auto& fi = m.intrinsics[s];
      const auto ui = m.uncertainty->intrinsics.find(s);
      if (!fi.gyr_bias_rad_s || ui == m.uncertainty->intrinsics.end() ||
          !ui->second.gyr_bias_rad_s) {
        std::printf("seed %d %s: no gyroscope bias or no sd\n", seed, sensor_name(s).c_str());
        continue;
      }
      cov_gyr.add(*fi.gyr_bias_rad_s, *it->second.gyr_bias_rad_s, *ui->second.gyr_bias_rad_s);
      if (detail)
        std::printf("seed %d %s gyr bias err/sd: %.2f %.2f %.2f (sd %.3g rad/s)\n", seed,
                    sensor_name(s).c_str(), cov_gyr.ratio.end()[-3], cov_gyr.ratio.end()[-2],
                    cov_gyr.ratio.end()[-1], ui->second.gyr_bias_rad_s->x());
    }
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    if (detail) std::printf("seed %d: intrinsics CPU %.2f s\n", seed, cpu);
    for (SensorId s = 0; s < kNumSensors; ++s) {
      if (!cr.has_sensor(s) || cr.sensors[s].mag_ut.empty()) continue;
      const auto it = rec.truth.intrinsics.find(s);
      if (it == rec.truth.intrinsics.end() || !it->second.mag_hard_iron_ut) continue;
      const Vec3d h_t = *it->second.mag_hard_iron_ut;
      const Mat3d S_t = it->second.mag_soft_iron.value_or(Mat3d::Identity());
      // What the ellipsoid fit would see (as add_intrinsics samples it).
      std::vector<Vec3d> raw;
      const calib::RawChannel& ch = cr.raw[s].mag;
      const std::size_t stride = std::max<std::size_t>(1, ch.v.size() / 4000);
      for (std::size_t i = 0; i < ch.v.size(); i += stride) raw.push_back(ch.v[i]);
      const auto ell = calib::fit_magnetometer(raw, 0.0);
      const auto att = calib::fit_magnetometer_attitude({cr}, s, calib::DataOptions{}, aopt);
      std::string pipeline = "none";
      for (const ParameterVerdict& v : m.fit->verdicts)
        if (v.parameter == "intrinsics." + sensor_name(s) + ".mag_soft_iron")
          pipeline = v.reason.rfind("ellipsoid", 0) == 0 ? "ellipsoid" : "attitude";
      const ImuIntrinsics& fi = m.intrinsics[s];
      const Vec3d h_f = fi.mag_hard_iron_ut.value_or(Vec3d::Zero());
      {
        const auto ui = m.uncertainty->intrinsics.find(s);
        if (fi.mag_hard_iron_ut && ui != m.uncertainty->intrinsics.end() &&
            ui->second.mag_hard_iron_ut)
          (pipeline == "ellipsoid" ? cov_ell : cov_att).add(h_f, h_t, *ui->second.mag_hard_iron_ut);
      }
      const Mat3d S_f = fi.mag_soft_iron.value_or(Mat3d::Identity());
      if (!fi.mag_hard_iron_ut) pipeline = "none";
      Stats& st = s == kHandSensor ? hand : tips;
      st.before_ut.push_back(h_t.norm());
      st.after_ut.push_back((h_f - h_t).norm());
      st.shape_before.push_back((Mat3d::Identity() - shape(S_t)).norm());
      st.shape_after.push_back((shape(S_f) - shape(S_t)).norm());
      const auto hb = heading_errors(cr, s, Mat3d::Identity(), Vec3d::Zero(), S_t, h_t);
      const auto ha = heading_errors(cr, s, S_f, h_f, S_t, h_t);
      st.head_before.push_back(rms(hb));
      st.head_after.push_back(rms(ha));
      std::vector<double> aa;
      for (double x : ha) aa.push_back(std::abs(x));
      st.head_p95_after.push_back(percentile(aa, 0.95));
      double att_err = NAN;
      if (att) {
        st.attitude_shape.push_back((shape(att->soft_iron) - shape(S_t)).norm());
        att_err = (att->hard_iron_ut - h_t).norm();
        st.attitude_ut.push_back(att_err);
        st.sd_ut.push_back(att->hard_iron_sd_ut.norm());
        if (s == kHandSensor) {
          cov_att_model.add(att->hard_iron_ut, h_t, att->hard_iron_model_sd_ut);
          if (detail)
            std::printf("    hand h err %s | sd %s | model-only sd %s | own acc rms %.3f m/s2\n",
                        fmtv(att->hard_iron_ut - h_t).c_str(), fmtv(att->hard_iron_sd_ut).c_str(),
                        fmtv(att->hard_iron_model_sd_ut).c_str(), att->own_acc_rms_m_s2);
        }
        for (int a = 0; a < 3; ++a) {
          ++st.total3;
          if (std::abs(att->hard_iron_ut[a] - h_t[a]) <= 3.0 * att->hard_iron_sd_ut[a])
            ++st.within3;
        }
      }
      std::printf(
          "| %d | %s | %.3f | %s | %.2f / %.2f | %.2f | %.2f | %s / %s | %.4f / %.4f | %.2f / "
          "%.2f |\n",
          seed, sensor_name(s).c_str(), ell ? ell->coverage : NAN, pipeline.c_str(), h_t.norm(),
          (h_f - h_t).norm(), att_err, att ? att->hard_iron_sd_ut.norm() : NAN,
          att ? verdict_name(att->hard_iron_verdict) : "-",
          att ? verdict_name(att->soft_iron_verdict) : "-", st.shape_before.back(),
          st.shape_after.back(), st.head_before.back(), st.head_after.back());
      if (detail && att)
        std::printf("    attitude: h %s | S %s | sigma %.3f uT, rms %.3f, turn %.1f deg\n",
                    att->hard_iron_reason.c_str(), att->soft_iron_reason.c_str(), att->sigma_ut,
                    att->residual_rms_ut, att->rotation_deg);
    }
    if (heading) {
      // The same subject and glove (the seed fixes the chips' errors) in a `flexion` recording:
      // the estimator with truth.yaml, with the hand's magnetometer intrinsics replaced by the
      // fitted ones, and without them.
      sim::SimOptions fo = so;
      fo.protocol = "flexion";
      const sim::SimRecording flex = sim::simulate(fo);
      HandModel fitted = flex.truth, none = flex.truth;
      ImuIntrinsics& hi = fitted.intrinsics[kHandSensor];
      hi.mag_hard_iron_ut = m.intrinsics[kHandSensor].mag_hard_iron_ut;
      hi.mag_soft_iron = m.intrinsics[kHandSensor].mag_soft_iron;
      none.intrinsics[kHandSensor].mag_hard_iron_ut.reset();
      none.intrinsics[kHandSensor].mag_soft_iron.reset();
      head_truth.push_back(heading_rms_deg(flex, flex.truth));
      head_fitted.push_back(heading_rms_deg(flex, fitted));
      head_none.push_back(heading_rms_deg(flex, none));
      std::printf(
          "seed %d flexion: hand heading rms truth %.2f, fitted hand intrinsics %.2f, "
          "none %.2f deg\n",
          seed, head_truth.back(), head_fitted.back(), head_none.back());
    }
    std::fflush(stdout);
  }
  std::printf(
      "\n| magnetometers | h err before, median / worst (uT) | h err after, median / worst "
      "(uT) | attitude-aided alone, median / worst (uT) | attitude errors within 3 sd | "
      "S shape err before / after (median) | heading rms before / after, median (deg) | "
      "heading p95 after, worst (deg) | attitude-aided S shape err (median) |\n"
      "|---|--:|--:|--:|--:|--:|--:|--:|--:|\n");
  for (int k = 0; k < 2; ++k) {
    const Stats& st = k == 0 ? hand : tips;
    std::printf(
        "| %s | %.2f / %.2f | %.2f / %.2f | %.2f / %.2f | %d/%d | %.4f / %.4f | %.2f / %.2f | "
        "%.2f | %.4f |\n",
        k == 0 ? "hand" : "fingertips", median(st.before_ut), worst(st.before_ut),
        median(st.after_ut), worst(st.after_ut), median(st.attitude_ut), worst(st.attitude_ut),
        st.within3, st.total3, median(st.shape_before), median(st.shape_after),
        median(st.head_before), median(st.head_after), worst(st.head_p95_after),
        median(st.attitude_shape));
  }
  std::printf(
      "\n| sd written (uncertainty block) | axes | errors within 3 sd | median \\|err\\|/sd | "
      "worst \\|err\\|/sd | \\|err\\| median / worst | sd median |\n"
      "|---|--:|--:|--:|--:|--:|--:|\n");
  cov_gyr.print("gyroscope bias (mrad/s)", 1e3);
  cov_ell.print("ellipsoid hard iron (uT)", 1.0);
  cov_att.print("attitude-aided hard iron (uT)", 1.0);
  cov_att_model.print("attitude-aided, model-only sd (uT)", 1.0);
  if (heading)
    std::printf(
        "\n| estimator on `flexion` | hand heading rms, median / worst (deg) |\n|---|--:|\n"
        "| truth.yaml | %.2f / %.2f |\n| truth, hand mag intrinsics fitted | %.2f / %.2f |\n"
        "| truth, no hand mag intrinsics | %.2f / %.2f |\n",
        median(head_truth), worst(head_truth), median(head_fitted), worst(head_fitted),
        median(head_none), worst(head_none));
  return 0;
}
