#include "handkin/calib/calibration.h"

#include <algorithm>

#include "handkin/calib/functional.h"
#include "handkin/calib/intrinsics.h"
#include "handkin/io/errors.h"

namespace handkin::calib {

std::string method_name(Method m) { return m == Method::kPaper ? "paper" : "functional"; }

namespace {

/// sd per axis of T⁻¹ b for b with independent per-axis sd: √diag(T⁻¹ diag(sd²) T⁻ᵀ).
Vec3d transformed_sd(const Mat3d& Tinv, const Vec3d& sd) {
  const Mat3d cov = Tinv * sd.cwiseAbs2().asDiagonal() * Tinv.transpose();
  return cov.diagonal().cwiseSqrt();
}

/// Writes the chips' matrices into the model and turns the biases estimated on T·raw into the
/// model's raw frame (corrected = T (raw - bias)): b = T⁻¹ b_c.
void write_chips(const std::map<SensorId, ImuIntrinsics>& chips, HandModel& m) {
  for (const auto& [s, chip] : chips) {
    if (!chip.gyr_scale_misalignment && !chip.acc_scale_misalignment) continue;
    ImuIntrinsics& in = m.intrinsics[s];
    IntrinsicsUncertainty* iu = nullptr;
    if (m.uncertainty) {
      const auto it = m.uncertainty->intrinsics.find(s);
      if (it != m.uncertainty->intrinsics.end()) iu = &it->second;
    }
    if (chip.gyr_scale_misalignment) {
      const Mat3d Tinv = chip.gyr_scale_misalignment->inverse();
      in.gyr_scale_misalignment = chip.gyr_scale_misalignment;
      if (in.gyr_bias_rad_s) in.gyr_bias_rad_s = Vec3d(Tinv * *in.gyr_bias_rad_s);
      if (iu && iu->gyr_bias_rad_s) iu->gyr_bias_rad_s = transformed_sd(Tinv, *iu->gyr_bias_rad_s);
    }
    if (chip.acc_scale_misalignment) {
      const Mat3d Tinv = chip.acc_scale_misalignment->inverse();
      in.acc_scale_misalignment = chip.acc_scale_misalignment;
      if (in.acc_bias_m_s2) in.acc_bias_m_s2 = Vec3d(Tinv * *in.acc_bias_m_s2);
      if (iu && iu->acc_bias_m_s2) iu->acc_bias_m_s2 = transformed_sd(Tinv, *iu->acc_bias_m_s2);
    }
  }
}

}  // namespace

HandModel fit(const std::vector<CalibRecording>& given, const FitOptions& options) {
  // A bench calibration of the chips applies to the raw samples before anything else.
  std::vector<CalibRecording> corrected;
  if (!options.chips.empty()) {
    corrected = given;
    for (CalibRecording& r : corrected) apply_chip_calibration(r, options.chips, options.data);
  }
  const std::vector<CalibRecording>& all = options.chips.empty() ? given : corrected;
  if (all.empty())
    throw io::InputError("", 0, "", "no recording given: expected at least one REC_DIR");
  for (const CalibRecording& r : all)
    if (r.meta.side != all.front().meta.side)
      io::throw_key_error(r.name + "/recording.yaml", "side",
                          "found '" + std::string(side_name(r.meta.side)) + "', expected '" +
                              std::string(side_name(all.front().meta.side)) + "' as in " +
                              all.front().name + ": one hand per fit");
  // One subject's hand per fit; a `static` recording (the chips' noise, perhaps on the bench)
  // may name another subject.
  const CalibRecording* named = nullptr;
  for (const CalibRecording& r : all) {
    if (r.meta.protocol == "static" || r.meta.subject.empty()) continue;
    if (!named) {
      named = &r;
    } else if (r.meta.subject != named->meta.subject) {
      io::throw_key_error(r.name + "/recording.yaml", "subject",
                          "found '" + r.meta.subject + "', expected '" + named->meta.subject +
                              "' as in " + named->name + ": one subject per fit");
    }
  }
  // Motion recordings (everything but `static`) carry the kinematics; `static` ones the noise.
  std::vector<CalibRecording> motion;
  for (const CalibRecording& r : all)
    if (r.meta.protocol != "static") motion.push_back(r);
  if (motion.empty())
    throw io::InputError(all.front().name, 0, "",
                         all.front().name +
                             ": only 'static' recordings given: expected a calibration recording "
                             "(flat pose and motion) as well");
  // A finger with some but not all of its IMUs cannot be fitted: say so rather than drop it.
  for (Finger f : kAllFingers) {
    std::string present, missing;
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const SensorId id = sensor_id(f, k);
      const bool has = std::any_of(motion.begin(), motion.end(),
                                   [&](const CalibRecording& r) { return r.has_sensor(id); });
      std::string& list = has ? present : missing;
      list += (list.empty() ? "" : ", ") + sensor_name(id);
    }
    if (!present.empty() && !missing.empty())
      io::warn(motion.front().name + ": " + present + " but no " + missing + " rows: the " +
               std::string(finger_name(f)) +
               " finger is not fitted (a finger needs its three IMUs and the hand's)");
  }
  // Without a labelled flex phase anywhere, the motions in which the long fingers flex together
  // stand in for it (data.h, detect_flexion).
  const bool any_flex = std::any_of(motion.begin(), motion.end(), [](const CalibRecording& r) {
    return !r.spans("flex").empty();
  });
  if (!any_flex)
    for (CalibRecording& r : motion)
      for (const PhaseSpan& p : detect_flexion(r, options.data)) r.phases.push_back(p);
  HandModel m = options.method == Method::kPaper ? fit_paper(motion, options)
                                                 : fit_functional(motion, options);
  add_intrinsics(all, options, m);
  write_chips(options.chips, m);
  return m;
}

}  // namespace handkin::calib
