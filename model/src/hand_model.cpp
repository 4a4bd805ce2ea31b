#include "handkin/model/hand_model.h"

#include <cmath>
#include <sstream>

namespace handkin {

Quatd HandModel::q_seg_imu(SensorId s) const {
  if (s == kHandSensor) return hand_q_seg_imu;
  return finger(sensor_finger(s)).segments[sensor_segment_index(s)].q_seg_imu;
}

namespace {
std::string fmt_vec(const Vec3d& v) {
  std::ostringstream os;
  os << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return os.str();
}
std::string fmt_quat(const Quatd& q) {
  std::ostringstream os;
  os << "[" << q.w() << ", " << q.x() << ", " << q.y() << ", " << q.z() << "]";
  return os.str();
}
void check_quat(const Quatd& q, const std::string& path, std::vector<std::string>& out) {
  const double n = q.coeffs().norm();
  if (!std::isfinite(n) || std::abs(n - 1.0) > 1e-3) {
    std::ostringstream os;
    os << path << " = " << fmt_quat(q) << " (norm " << n << "): must be a unit quaternion "
       << "(norm within 1e-3 of 1)";
    out.push_back(os.str());
  }
}
void check_finite(const Vec3d& v, const std::string& path, std::vector<std::string>& out) {
  if (!v.allFinite()) out.push_back(path + " = " + fmt_vec(v) + ": must be finite");
}
}  // namespace

std::vector<std::string> validate(const HandModel& model) {
  std::vector<std::string> problems;
  check_quat(model.hand_q_seg_imu, "hand.q_seg_imu", problems);
  for (Finger f : kAllFingers) {
    if (!model.has_finger(f)) continue;
    const FingerModel& fm = model.finger(f);
    const std::string base = "fingers." + std::string(finger_name(f));
    check_finite(fm.root_centre_mm, base + ".root_centre_mm", problems);
    if (fm.root_centre_mm.allFinite() &&
        fm.root_centre_mm.norm() > model_bounds::kMaxRootCentreMm) {
      std::ostringstream os;
      os << base << ".root_centre_mm = " << fmt_vec(fm.root_centre_mm) << ": expected at most "
         << model_bounds::kMaxRootCentreMm << " mm from the hand IMU";
      problems.push_back(os.str());
    }
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      const SegmentModel& s = fm.segments[k];
      const std::string sp = base + ".segments." + std::string(segment_part_name(f, k));
      check_finite(s.next_centre_mm, sp + ".next_centre_mm", problems);
      check_finite(s.p_seg_imu_mm, sp + ".p_seg_imu_mm", problems);
      if (s.next_centre_mm.allFinite() && s.length_mm() < model_bounds::kMinSegmentLengthMm) {
        std::ostringstream os;
        os << sp << ".next_centre_mm = " << fmt_vec(s.next_centre_mm) << " (length "
           << s.length_mm() << " mm): the segment must be at least "
           << model_bounds::kMinSegmentLengthMm << " mm long";
        problems.push_back(os.str());
      }
      if (s.next_centre_mm.allFinite() && s.length_mm() > model_bounds::kMaxSegmentLengthMm) {
        std::ostringstream os;
        os << sp << ".next_centre_mm = " << fmt_vec(s.next_centre_mm) << " (length "
           << s.length_mm() << " mm): expected a segment at most "
           << model_bounds::kMaxSegmentLengthMm << " mm long";
        problems.push_back(os.str());
      }
      if (s.p_seg_imu_mm.allFinite() && s.p_seg_imu_mm.norm() > model_bounds::kMaxImuOffsetMm) {
        std::ostringstream os;
        os << sp << ".p_seg_imu_mm = " << fmt_vec(s.p_seg_imu_mm) << ": expected an IMU at most "
           << model_bounds::kMaxImuOffsetMm << " mm from its segment's origin";
        problems.push_back(os.str());
      }
      check_quat(s.q_seg_imu, sp + ".q_seg_imu", problems);
      check_quat(fm.joints[k].q_neutral,
                 base + ".joints." + std::string(joint_part_name(f, k)) + ".q_neutral", problems);
    }
  }
  return problems;
}

}  // namespace handkin
