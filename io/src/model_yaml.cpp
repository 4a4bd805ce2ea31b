#include "handkin/io/model_yaml.h"

#include <sstream>
#include <utility>

#include "handkin/io/atomic_file.h"
#include "handkin/io/errors.h"
#include "handkin/io/yaml_util.h"

namespace handkin::io {

namespace {

constexpr const char* kModelFormat = "handkin-model/1";
using namespace model_bounds;  // the bounds shared with validate()

std::string part_list(Finger f, bool joints) {
  std::string s;
  for (int k = 0; k < kSegmentsPerFinger; ++k) {
    if (k) s += ", ";
    s += joints ? joint_part_name(f, k) : segment_part_name(f, k);
  }
  return s;
}

void check_nonnegative(const YamlMap& m, const std::string& key, const Vec3d& v) {
  if ((v.array() < 0).any()) m.problem(key, "standard deviations must be >= 0");
}

std::optional<Vec3d> sd_vec(const YamlMap& m, const std::string& key) {
  auto v = m.get_optional<Vec3d>(key);
  if (v) check_nonnegative(m, key, *v);
  return v;
}

/// A problem "found <before>|v|<after>, expected at most LIMIT mm" when the 3-vector at `key`
/// (read as `v`) is longer than `limit` (one of the model's bounds; NaN counts as longer).
void check_norm_at_most(const YamlMap& m, const std::string& key, const Vec3d& v, double limit,
                        const char* before, const char* after) {
  const double n = v.stableNorm();  // no overflow to inf for 1e300
  if (!(m.node(key).IsSequence() && m.node(key).size() == 3) || n <= limit) return;
  std::ostringstream os;
  os << "found " << before << n << after << ", expected at most " << limit << " mm";
  m.problem(key, os.str());
}

SegmentModel read_segment(const YamlMap& m) {
  SegmentModel s;
  s.next_centre_mm = m.get<Vec3d>("next_centre_mm");
  if (m.node("next_centre_mm").IsSequence() && m.node("next_centre_mm").size() == 3 &&
      s.length_mm() < kMinSegmentLengthMm) {
    std::ostringstream os;
    os << "(length " << s.length_mm() << " mm): the segment must be at least "
       << kMinSegmentLengthMm << " mm long";
    m.problem("next_centre_mm", os.str());
  }
  check_norm_at_most(m, "next_centre_mm", s.next_centre_mm, kMaxSegmentLengthMm, "a segment ",
                     " mm long");
  s.q_seg_imu = m.get<Quatd>("q_seg_imu");
  s.p_seg_imu_mm = m.get<Vec3d>("p_seg_imu_mm");
  check_norm_at_most(m, "p_seg_imu_mm", s.p_seg_imu_mm, kMaxImuOffsetMm, "the IMU ",
                     " mm from its segment's origin");
  return s;
}

FingerModel read_finger(const YamlMap& m, Finger f) {
  FingerModel fm;
  fm.root_centre_mm = m.get<Vec3d>("root_centre_mm");
  check_norm_at_most(m, "root_centre_mm", fm.root_centre_mm, kMaxRootCentreMm, "",
                     " mm from the hand IMU");
  const YamlMap segs = m.map("segments", " {" + part_list(f, false) + "}");
  const YamlMap joints = m.map("joints", " {" + part_list(f, true) + "}");
  for (int k = 0; k < kSegmentsPerFinger; ++k) {
    const std::string sp(segment_part_name(f, k));
    const YamlMap sm =
        segs.map(sp,
                 " {next_centre_mm, q_seg_imu, p_seg_imu_mm} (a finger needs all three "
                 "segments: " +
                     part_list(f, false) + ")");
    fm.segments[k] = read_segment(sm);
    const std::string jp(joint_part_name(f, k));
    const YamlMap jm = joints.map(
        jp, " {q_neutral} (a finger needs all three joints: " + part_list(f, true) + ")");
    fm.joints[k].q_neutral = jm.get<Quatd>("q_neutral");
  }
  return fm;
}

/// Every matrix of `in` must be invertible with a positive determinant (shared by the model's
/// intrinsics and the chip calibration).
void check_matrices(const YamlMap& im, const ImuIntrinsics& in) {
  const std::pair<const char*, const std::optional<Mat3d>*> matrices[] = {
      {"gyr_scale_misalignment", &in.gyr_scale_misalignment},
      {"acc_scale_misalignment", &in.acc_scale_misalignment},
      {"mag_soft_iron", &in.mag_soft_iron}};
  for (const auto& [key, mat] : matrices) {
    if (!*mat) continue;
    if (!((*mat)->determinant() > 0)) {
      im.problem(key, "expected an invertible matrix with a positive determinant");
      continue;
    }
    // A correction of a chip's scale and misalignment (or of soft iron) is near the identity;
    // 57.3 on the diagonal is a degrees-for-radians slip, 1e100 a broken file.
    const double limit = std::string(key) == "mag_soft_iron" ? kMaxSoftIronDeviation
                                                             : kMaxScaleMisalignmentDeviation;
    const double dev = (**mat - Mat3d::Identity()).cwiseAbs().maxCoeff();
    if (!(dev <= limit)) {
      std::ostringstream os;
      os << "found an entry " << dev << " from the identity's, expected a correction within "
         << limit << " of the identity in every entry";
      im.problem(key, os.str());
    }
  }
  const std::pair<const char*, std::pair<const std::optional<Vec3d>*, double>> vectors[] = {
      {"gyr_bias_rad_s", {&in.gyr_bias_rad_s, kMaxGyrBiasRadS}},
      {"acc_bias_m_s2", {&in.acc_bias_m_s2, kMaxAccBiasMS2}},
      {"mag_hard_iron_ut", {&in.mag_hard_iron_ut, kMaxHardIronUt}}};
  for (const auto& [key, vb] : vectors) {
    const auto& [v, limit] = vb;
    if (*v && !((*v)->cwiseAbs().maxCoeff() <= limit)) {
      std::ostringstream os;
      os << "found " << (*v)->cwiseAbs().maxCoeff() << " on an axis, expected at most " << limit;
      im.problem(key, os.str());
    }
  }
}

std::string all_sensor_names() {
  std::string all;
  for (SensorId i = 0; i < kNumSensors; ++i) all += (i ? ", " : "") + sensor_name(i);
  return all;
}

void read_intrinsics(const YamlMap& m, HandModel& model) {
  for (const std::string& name : m.keys()) {
    const std::optional<SensorId> s = parse_sensor_name(name);
    if (!s) {
      std::string all;
      for (SensorId i = 0; i < kNumSensors; ++i) all += (i ? ", " : "") + sensor_name(i);
      m.key_problem(name, "unknown sensor, expected one of: " + all);
      continue;
    }
    const YamlMap im = m.map(name);
    ImuIntrinsics in;
    in.gyr_bias_rad_s = im.get_optional<Vec3d>("gyr_bias_rad_s");
    in.acc_bias_m_s2 = im.get_optional<Vec3d>("acc_bias_m_s2");
    in.gyr_scale_misalignment = im.get_optional<Mat3d>("gyr_scale_misalignment");
    in.acc_scale_misalignment = im.get_optional<Mat3d>("acc_scale_misalignment");
    in.mag_hard_iron_ut = im.get_optional<Vec3d>("mag_hard_iron_ut");
    in.mag_soft_iron = im.get_optional<Mat3d>("mag_soft_iron");
    if (!sensor_may_have_magnetometer(*s)) {
      for (const char* k : {"mag_hard_iron_ut", "mag_soft_iron"})
        if (im.has(k))
          im.problem(k, name +
                            " carries no magnetometer (only hand and the *_distal segments "
                            "do), expected no magnetometer intrinsics");
    }
    check_matrices(im, in);
    model.intrinsics[*s] = in;
  }
}

ImuNoise read_noise(const YamlMap& m) {
  ImuNoise n;
  auto get = [&](const char* key) {
    const double v = m.get<double>(key);
    if (v < 0) m.problem(key, "expected >= 0");
    return v;
  };
  n.gyroscope_noise_density = get("gyroscope_noise_density");
  n.gyroscope_random_walk = get("gyroscope_random_walk");
  n.accelerometer_noise_density = get("accelerometer_noise_density");
  n.accelerometer_random_walk = get("accelerometer_random_walk");
  return n;
}

ModelUncertainty read_uncertainty(const YamlMap& m, const HandModel& model) {
  ModelUncertainty u;
  if (auto h = m.optional_map("hand")) u.hand_q_seg_imu_deg = sd_vec(*h, "q_seg_imu_deg");
  if (auto fs = m.optional_map("fingers")) {
    for (const std::string& name : fs->keys()) {
      const std::optional<Finger> f = parse_finger(name);
      if (!f) {
        fs->key_problem(name, "unknown finger, expected thumb, index, middle, ring or little");
        continue;
      }
      if (!model.has_finger(*f))
        fs->key_problem(name, "the model has no finger " + name +
                                  ", expected uncertainty only for fingers in 'fingers'");
      const YamlMap fm = fs->map(name);
      FingerUncertainty fu;
      fu.root_centre_mm = sd_vec(fm, "root_centre_mm");
      if (auto segs = fm.optional_map("segments")) {
        for (int k = 0; k < kSegmentsPerFinger; ++k) {
          if (auto sm = segs->optional_map(std::string(segment_part_name(*f, k)))) {
            fu.segments[k].next_centre_mm = sd_vec(*sm, "next_centre_mm");
            fu.segments[k].q_seg_imu_deg = sd_vec(*sm, "q_seg_imu_deg");
            fu.segments[k].p_seg_imu_mm = sd_vec(*sm, "p_seg_imu_mm");
          }
        }
      }
      if (auto joints = fm.optional_map("joints")) {
        for (int k = 0; k < kSegmentsPerFinger; ++k)
          if (auto jm = joints->optional_map(std::string(joint_part_name(*f, k))))
            fu.joints_q_neutral_deg[k] = sd_vec(*jm, "q_neutral_deg");
      }
      u.fingers[static_cast<int>(*f)] = fu;
    }
  }
  if (auto im = m.optional_map("intrinsics")) {
    for (const std::string& name : im->keys()) {
      const std::optional<SensorId> s = parse_sensor_name(name);
      if (!s) {
        std::string all;
        for (SensorId i = 0; i < kNumSensors; ++i) all += (i ? ", " : "") + sensor_name(i);
        im->key_problem(name, "unknown sensor, expected one of: " + all);
        continue;
      }
      const YamlMap sm = im->map(name);
      IntrinsicsUncertainty iu;
      iu.gyr_bias_rad_s = sd_vec(sm, "gyr_bias_rad_s");
      iu.acc_bias_m_s2 = sd_vec(sm, "acc_bias_m_s2");
      iu.mag_hard_iron_ut = sd_vec(sm, "mag_hard_iron_ut");
      // An sd only for an intrinsic the model carries.
      const auto it = model.intrinsics.find(*s);
      const ImuIntrinsics* in = it == model.intrinsics.end() ? nullptr : &it->second;
      auto check = [&](const char* key, bool has_value) {
        if (sm.has(key) && !has_value)
          sm.problem(key, "the model has no intrinsics." + name + "." + key +
                              ", expected uncertainty only for intrinsics in 'intrinsics'");
      };
      check("gyr_bias_rad_s", in && in->gyr_bias_rad_s);
      check("acc_bias_m_s2", in && in->acc_bias_m_s2);
      check("mag_hard_iron_ut", in && in->mag_hard_iron_ut);
      u.intrinsics[*s] = iu;
    }
  }
  return u;
}

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::kIdentified:
      return "identified";
    case Verdict::kWeak:
      return "weak";
    case Verdict::kNotExcited:
      return "not_excited";
  }
  return "identified";
}

FitReport read_fit(const YamlMap& m) {
  FitReport fit;
  fit.method = m.get<std::string>("method");
  fit.inputs =
      m.get_optional<std::vector<std::string>>("inputs").value_or(std::vector<std::string>{});
  fit.residual_rms = m.get_optional<double>("residual_rms").value_or(0.0);
  if (fit.residual_rms < 0) m.problem("residual_rms", "expected >= 0");
  fit.solver_summary = m.get_optional<std::string>("solver_summary").value_or("");
  for (const YamlMap& vm : m.list_of_maps("verdicts", false)) {
    ParameterVerdict pv;
    pv.parameter = vm.get<std::string>("parameter");
    const std::string v = vm.get<std::string>("verdict");
    if (v == "identified")
      pv.verdict = Verdict::kIdentified;
    else if (v == "weak")
      pv.verdict = Verdict::kWeak;
    else if (v == "not_excited")
      pv.verdict = Verdict::kNotExcited;
    else if (vm.node("verdict").IsScalar())
      vm.problem("verdict", "expected identified, weak or not_excited");
    pv.reason = vm.get_optional<std::string>("reason").value_or("");
    fit.verdicts.push_back(pv);
  }
  return fit;
}

}  // namespace

namespace {
HandModel parse_model_unguarded(const std::string& yaml_text, const std::string& name) {
  YamlDoc doc = YamlDoc::parse(yaml_text, name);
  YamlMap root = doc.root();
  HandModel model;
  const std::string format = root.get<std::string>("format");
  if (root.node("format").IsScalar() && format != kModelFormat)
    root.problem("format", std::string("expected ") + kModelFormat);
  const std::string side = root.get<std::string>("side");
  if (root.node("side").IsScalar()) {
    if (auto s = parse_side(side))
      model.side = *s;
    else
      root.problem("side", "expected left or right");
  }
  model.subject = root.get_optional<std::string>("subject").value_or("");
  model.hand_q_seg_imu = root.map("hand", " {q_seg_imu}").get<Quatd>("q_seg_imu");
  if (auto fingers = root.optional_map("fingers")) {
    for (const std::string& fname : fingers->keys()) {
      const std::optional<Finger> f = parse_finger(fname);
      if (!f) {
        fingers->key_problem(fname,
                             "unknown finger, expected thumb, index, middle, ring or little");
        continue;
      }
      model.fingers[static_cast<int>(*f)] = read_finger(fingers->map(fname), *f);
    }
  }
  if (auto m = root.optional_map("intrinsics")) read_intrinsics(*m, model);
  if (auto m = root.optional_map("imu_noise")) model.imu_noise = read_noise(*m);
  if (auto m = root.optional_map("uncertainty")) model.uncertainty = read_uncertainty(*m, model);
  if (auto m = root.optional_map("fit")) model.fit = read_fit(*m);
  doc.finish();
  return model;
}
}  // namespace

HandModel parse_model(const std::string& yaml_text, const std::string& name) {
  return guard_yaml(name, [&] { return parse_model_unguarded(yaml_text, name); });
}

HandModel read_model(const std::filesystem::path& file) {
  return parse_model(read_text_file(file), file.string());
}

// ---------------------------------------------------------------------------------------------

namespace {

std::string mat_yaml(const Mat3d& m) {
  std::string s = "[";
  for (int r = 0; r < 3; ++r) {
    s += (r ? ", " : "");
    s += yaml_vec(m.row(r).transpose());
  }
  return s + "]";
}

}  // namespace

std::string model_to_yaml(const HandModel& model) {
  std::ostringstream os;
  os << "format: " << kModelFormat << "\n";
  os << "side: " << side_name(model.side) << "\n";
  if (!model.subject.empty()) os << "subject: " << yaml_quote(model.subject) << "\n";
  os << "hand:\n  q_seg_imu: " << yaml_quat(model.hand_q_seg_imu) << "\n";
  bool any_finger = false;
  for (Finger f : kAllFingers) any_finger = any_finger || model.has_finger(f);
  if (any_finger) {
    os << "fingers:\n";
    for (Finger f : kAllFingers) {
      if (!model.has_finger(f)) continue;
      const FingerModel& fm = model.finger(f);
      os << "  " << finger_name(f) << ":\n";
      os << "    root_centre_mm: " << yaml_vec(fm.root_centre_mm) << "\n";
      os << "    segments:\n";
      for (int k = 0; k < kSegmentsPerFinger; ++k) {
        const SegmentModel& s = fm.segments[k];
        os << "      " << segment_part_name(f, k)
           << ": {next_centre_mm: " << yaml_vec(s.next_centre_mm)
           << ", q_seg_imu: " << yaml_quat(s.q_seg_imu)
           << ", p_seg_imu_mm: " << yaml_vec(s.p_seg_imu_mm) << "}\n";
      }
      os << "    joints:\n";
      for (int k = 0; k < kSegmentsPerFinger; ++k)
        os << "      " << joint_part_name(f, k)
           << ": {q_neutral: " << yaml_quat(fm.joints[k].q_neutral) << "}\n";
    }
  }
  if (!model.intrinsics.empty()) {
    os << "intrinsics:\n";
    for (const auto& [s, in] : model.intrinsics) {
      os << "  " << sensor_name(s) << ":";
      if (!in.gyr_bias_rad_s && !in.acc_bias_m_s2 && !in.gyr_scale_misalignment &&
          !in.acc_scale_misalignment && !in.mag_hard_iron_ut && !in.mag_soft_iron) {
        os << " {}\n";
        continue;
      }
      os << "\n";
      if (in.gyr_bias_rad_s) os << "    gyr_bias_rad_s: " << yaml_vec(*in.gyr_bias_rad_s) << "\n";
      if (in.acc_bias_m_s2) os << "    acc_bias_m_s2: " << yaml_vec(*in.acc_bias_m_s2) << "\n";
      if (in.gyr_scale_misalignment)
        os << "    gyr_scale_misalignment: " << mat_yaml(*in.gyr_scale_misalignment) << "\n";
      if (in.acc_scale_misalignment)
        os << "    acc_scale_misalignment: " << mat_yaml(*in.acc_scale_misalignment) << "\n";
      if (in.mag_hard_iron_ut)
        os << "    mag_hard_iron_ut: " << yaml_vec(*in.mag_hard_iron_ut) << "\n";
      if (in.mag_soft_iron) os << "    mag_soft_iron: " << mat_yaml(*in.mag_soft_iron) << "\n";
    }
  }
  if (model.imu_noise) {
    const ImuNoise& n = *model.imu_noise;
    os << "imu_noise:\n"
       << "  gyroscope_noise_density: " << yaml_number(n.gyroscope_noise_density) << "\n"
       << "  gyroscope_random_walk: " << yaml_number(n.gyroscope_random_walk) << "\n"
       << "  accelerometer_noise_density: " << yaml_number(n.accelerometer_noise_density) << "\n"
       << "  accelerometer_random_walk: " << yaml_number(n.accelerometer_random_walk) << "\n";
  }
  if (model.uncertainty) {
    const ModelUncertainty& u = *model.uncertainty;
    os << "uncertainty:\n";
    if (u.hand_q_seg_imu_deg)
      os << "  hand:\n    q_seg_imu_deg: " << yaml_vec(*u.hand_q_seg_imu_deg) << "\n";
    bool any = false;
    for (const auto& fu : u.fingers) any = any || fu.has_value();
    if (any) {
      os << "  fingers:\n";
      for (Finger f : kAllFingers) {
        const auto& fu = u.fingers[static_cast<int>(f)];
        if (!fu) continue;
        os << "    " << finger_name(f) << ":";
        std::ostringstream body;
        if (fu->root_centre_mm)
          body << "      root_centre_mm: " << yaml_vec(*fu->root_centre_mm) << "\n";
        std::ostringstream segs;
        for (int k = 0; k < kSegmentsPerFinger; ++k) {
          const SegmentUncertainty& su = fu->segments[k];
          std::string items;
          if (su.next_centre_mm) items += "next_centre_mm: " + yaml_vec(*su.next_centre_mm);
          if (su.q_seg_imu_deg)
            items += (items.empty() ? "" : ", ") + std::string("q_seg_imu_deg: ") +
                     yaml_vec(*su.q_seg_imu_deg);
          if (su.p_seg_imu_mm)
            items += (items.empty() ? "" : ", ") + std::string("p_seg_imu_mm: ") +
                     yaml_vec(*su.p_seg_imu_mm);
          if (!items.empty())
            segs << "        " << segment_part_name(f, k) << ": {" << items << "}\n";
        }
        if (!segs.str().empty()) body << "      segments:\n" << segs.str();
        std::ostringstream joints;
        for (int k = 0; k < kSegmentsPerFinger; ++k)
          if (fu->joints_q_neutral_deg[k])
            joints << "        " << joint_part_name(f, k)
                   << ": {q_neutral_deg: " << yaml_vec(*fu->joints_q_neutral_deg[k]) << "}\n";
        if (!joints.str().empty()) body << "      joints:\n" << joints.str();
        if (body.str().empty())
          os << " {}\n";
        else
          os << "\n" << body.str();
      }
    }
    if (!u.intrinsics.empty()) {
      os << "  intrinsics:\n";
      for (const auto& [s, iu] : u.intrinsics) {
        std::string items;
        auto item = [&](const char* key, const std::optional<Vec3d>& v) {
          if (v) items += (items.empty() ? "" : ", ") + std::string(key) + ": " + yaml_vec(*v);
        };
        item("gyr_bias_rad_s", iu.gyr_bias_rad_s);
        item("acc_bias_m_s2", iu.acc_bias_m_s2);
        item("mag_hard_iron_ut", iu.mag_hard_iron_ut);
        os << "    " << sensor_name(s) << ": {" << items << "}\n";
      }
    }
    if (!u.hand_q_seg_imu_deg && !any && u.intrinsics.empty())
      os.seekp(-1, std::ios::cur), os << " {}\n";
  }
  if (model.fit) {
    const FitReport& fit = *model.fit;
    os << "fit:\n  method: " << yaml_quote(fit.method) << "\n";
    os << "  inputs: [";
    for (std::size_t i = 0; i < fit.inputs.size(); ++i)
      os << (i ? ", " : "") << yaml_quote(fit.inputs[i]);
    os << "]\n";
    os << "  residual_rms: " << yaml_number(fit.residual_rms) << "\n";
    if (!fit.solver_summary.empty())
      os << "  solver_summary: " << yaml_quote(fit.solver_summary) << "\n";
    if (!fit.verdicts.empty()) {
      os << "  verdicts:\n";
      for (const ParameterVerdict& v : fit.verdicts) {
        os << "    - {parameter: " << yaml_quote(v.parameter)
           << ", verdict: " << verdict_name(v.verdict);
        if (!v.reason.empty()) os << ", reason: " << yaml_quote(v.reason);
        os << "}\n";
      }
    }
  }
  return os.str();
}

void write_model(const HandModel& model, const std::filesystem::path& file) {
  write_file_atomic(file, model_to_yaml(model));
}

// ---------------------------------------------------------------------------------------------

namespace {

constexpr const char* kChipFormat = "handkin-chips/1";

ChipCalibration parse_chip_calibration_unguarded(const std::string& yaml_text,
                                                 const std::string& name) {
  YamlDoc doc = YamlDoc::parse(yaml_text, name);
  YamlMap root = doc.root();
  ChipCalibration chips;
  const std::string format = root.get<std::string>("format");
  if (root.node("format").IsScalar() && format != kChipFormat)
    root.problem("format", std::string("expected ") + kChipFormat);
  const YamlMap m = root.map("intrinsics",
                             " {SENSOR: {gyr_scale_misalignment, "
                             "acc_scale_misalignment}, ...}");
  for (const std::string& sname : m.keys()) {
    const std::optional<SensorId> s = parse_sensor_name(sname);
    if (!s) {
      m.key_problem(sname, "unknown sensor, expected one of: " + all_sensor_names());
      continue;
    }
    const YamlMap im = m.map(sname);
    ImuIntrinsics in;
    in.gyr_scale_misalignment = im.get_optional<Mat3d>("gyr_scale_misalignment");
    in.acc_scale_misalignment = im.get_optional<Mat3d>("acc_scale_misalignment");
    check_matrices(im, in);
    chips[*s] = in;
  }
  doc.finish();
  return chips;
}

}  // namespace

ChipCalibration parse_chip_calibration(const std::string& yaml_text, const std::string& name) {
  return guard_yaml(name, [&] { return parse_chip_calibration_unguarded(yaml_text, name); });
}

ChipCalibration read_chip_calibration(const std::filesystem::path& file) {
  return parse_chip_calibration(read_text_file(file), file.string());
}

std::string chip_calibration_to_yaml(const ChipCalibration& chips) {
  std::ostringstream os;
  os << "format: " << kChipFormat << "\n";
  if (chips.empty()) return os.str() + "intrinsics: {}\n";
  os << "intrinsics:\n";
  for (const auto& [s, in] : chips) {
    os << "  " << sensor_name(s) << ":";
    if (!in.gyr_scale_misalignment && !in.acc_scale_misalignment) {
      os << " {}\n";
      continue;
    }
    os << "\n";
    if (in.gyr_scale_misalignment)
      os << "    gyr_scale_misalignment: " << mat_yaml(*in.gyr_scale_misalignment) << "\n";
    if (in.acc_scale_misalignment)
      os << "    acc_scale_misalignment: " << mat_yaml(*in.acc_scale_misalignment) << "\n";
  }
  return os.str();
}

void write_chip_calibration(const ChipCalibration& chips, const std::filesystem::path& file) {
  write_file_atomic(file, chip_calibration_to_yaml(chips));
}

}  // namespace handkin::io
