// The paper's calibration (Kortier et al. 2014, eq. 34) as a baseline.
#include <algorithm>
#include <cmath>

#include "handkin/calib/costs.h"
#include "handkin/calib/functional.h"
#include "handkin/calib/steps.h"
#include "handkin/io/errors.h"
#include "handkin/model/anthropometry.h"

namespace handkin::calib {
namespace {

bool is_motion_label(const std::string& label) { return label != "flat" && label != "rest"; }

}  // namespace

HandModel fit_paper(const std::vector<CalibRecording>& recs, const FitOptions& o) {
  const Side side = recs.front().meta.side;
  std::array<bool, kNumSensors> has{};
  for (SensorId s = 0; s < kNumSensors; ++s)
    for (const CalibRecording& r : recs) has[s] = has[s] || r.has_sensor(s);
  unsigned fingers = 0;
  for (Finger f : kAllFingers) {
    bool all = has[kHandSensor];
    for (int k = 0; k < kSegmentsPerFinger; ++k) all = all && has[sensor_id(f, k)];
    if (all) fingers |= 1u << static_cast<int>(f);
  }
  HandModel m = anthropometric_model(side, o.prior_dims, fingers);
  FitReport report;
  report.method = "paper";
  for (const CalibRecording& r : recs) report.inputs.push_back(r.name);

  auto axes_of = [&](SensorId s) -> Quatd {
    const auto up = flat_up_direction(recs, s);
    if (!up)
      io::throw_input_error(recs.front().name, 0,
                            "no flat phase with sensor '" + sensor_name(s) +
                                "': expected the flat hand pose that starts the calibration");
    // e_z: the gyroscope's principal axis over the flexion phases (all motion when the
    // recording does not label them).
    std::vector<Vec3d> w;
    std::vector<std::pair<const CalibRecording*, PhaseSpan>> spans;
    for (const CalibRecording& r : recs) {
      if (!r.has_sensor(s)) continue;
      const bool has_flex = !r.spans("flex").empty();
      for (const PhaseSpan& p : r.phases)
        if (has_flex ? p.label == "flex" : is_motion_label(p.label)) spans.emplace_back(&r, p);
    }
    for (const auto& [r, p] : spans)
      for (std::size_t n = p.begin; n < p.end; ++n) w.push_back(r->sensors[s].gyr_rad_s[n]);
    Vec3d z = w.empty() ? up->unitOrthogonal() : principal_axis(w);
    // Sign: flexion is positive, and the largest excursion of a flexion is a flexion.
    double theta = 0.0, best = 0.0;
    for (const auto& [r, p] : spans) {
      for (std::size_t n = p.begin; n < p.end; ++n) {
        theta += z.dot(r->sensors[s].gyr_rad_s[n]) * r->dt_s;
        if (std::abs(theta) > std::abs(best)) best = theta;
      }
    }
    if (best < 0) z = -z;
    const Mat3d R_imu_seg = segment_axes_in_imu<double>(*up, z);
    return canonical(Quatd(Mat3d(R_imu_seg.transpose())).normalized());
  };
  // The hand: in the flex phase it only sways, so its own gyroscope's principal axis is the sway's
  // (H's y for a roll), not H's z. H's z is taken as the middle MCP's flexion axis seen from the
  // hand IMU (steps.h fit_relative_axes: strapdown from the flat pose), made perpendicular to x
  // and turned by the population's splay (SPEC §2: y toward the middle MCP centre); the sign
  // follows the middle proximal segment's z (flexion positive). Without a middle finger or flex
  // phases, the paper's principal axis.
  m.hand_q_seg_imu = axes_of(kHandSensor);
  if (m.has_finger(Finger::kMiddle)) {
    const SensorId prox = sensor_id(Finger::kMiddle, 0);
    const JointSamples js = collect_joint_samples(recs, Finger::kMiddle, 0, o);
    const auto up_h = flat_up_direction(recs, kHandSensor);
    const auto up_c = flat_up_direction(recs, prox);
    if (up_h && up_c && js.relative.size() >= 30) {
      const AxisFit af = fit_relative_axes(js.relative, *up_h, *up_c);
      // The child's z from the paper's own rule (integrated rate), and the pair's sign with it.
      const Vec3d z_c =
          m.finger(Finger::kMiddle).segments[0].q_seg_imu.conjugate() * Vec3d::UnitZ();
      const Vec3d j_p = af.j_c.dot(z_c) < 0 ? Vec3d(-af.j_p) : af.j_p;
      const Vec3d x0 = up_h->normalized();
      const double a0 = flat_pose_splay_rad(Finger::kMiddle, side);
      const Vec3d z = Eigen::AngleAxisd(-a0, x0) * Vec3d(j_p - j_p.dot(x0) * x0).normalized();
      const Mat3d R_imu_H = segment_axes_in_imu<double>(x0, z);
      m.hand_q_seg_imu = canonical(Quatd(Mat3d(R_imu_H.transpose())).normalized());
    }
  }
  for (Finger f : kAllFingers) {
    if (!m.has_finger(f)) continue;
    for (int k = 0; k < kSegmentsPerFinger; ++k)
      m.finger(f).segments[k].q_seg_imu = axes_of(sensor_id(f, k));
  }
  report.verdicts.push_back({"fingers.*.segments.*.next_centre_mm", Verdict::kNotExcited,
                             "paper method: lengths from the anthropometric regression"});
  report.verdicts.push_back({"fingers.*.root_centre_mm", Verdict::kNotExcited,
                             "paper method: centres from the anthropometric regression"});
  report.verdicts.push_back({"fingers.*.segments.*.p_seg_imu_mm", Verdict::kNotExcited,
                             "paper method: IMU positions nominal (mid-segment, dorsal)"});
  report.verdicts.push_back({"fingers.*.joints.*.q_neutral", Verdict::kNotExcited,
                             "paper method: neutrals from the anthropometric splay"});
  report.solver_summary = "closed form (paper eq. 34)";
  m.fit = report;
  if (!recs.front().meta.subject.empty()) m.subject = recs.front().meta.subject;
  return m;
}

}  // namespace handkin::calib
