#include "handkin/estimator/estimator_params.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "handkin/io/errors.h"
#include "handkin/io/yaml_util.h"

namespace handkin {
namespace {

enum class Rule { kPositive, kNonNegative, kAny, kFraction };

constexpr double kMaxSetting = 1e6;
constexpr double kMinPositiveSetting = 1e-12;

struct Entry {
  std::string section;  ///< "" for top level
  std::string key;
  double* d = nullptr;
  bool* b = nullptr;
  Rule rule = Rule::kAny;
};

std::vector<Entry> entries(EstimatorParams& p) {
  std::vector<Entry> e;
  auto num = [&](const char* sec, const char* key, double* v, Rule r) {
    e.push_back({sec, key, v, nullptr, r});
  };
  auto flag = [&](const char* sec, const char* key, bool* v) {
    e.push_back({sec, key, nullptr, v, Rule::kAny});
  };
  using R = Rule;
  num("", "default_gyr_range_dps", &p.default_gyr_range_dps, R::kAny);  // <= 0: no clipping
  num("", "sensor_timeout_s", &p.sensor_timeout_s, R::kPositive);
  auto& f = p.finger;
  num("finger", "gyr_noise_rad_s_sqrt_hz", &f.gyr_noise_rad_s_sqrt_hz, R::kPositive);
  num("finger", "gyr_bias_rw_rad_s2_sqrt_hz", &f.gyr_bias_rw_rad_s2_sqrt_hz, R::kNonNegative);
  num("finger", "gyr_motion_noise_rad_sqrt_rad", &f.gyr_motion_noise_rad_sqrt_rad, R::kNonNegative);
  num("finger", "calibrated_motion_noise_rad_sqrt_rad", &f.calibrated_motion_noise_rad_sqrt_rad,
      R::kNonNegative);
  num("finger", "magfree_thumb_motion_noise_rad_sqrt_rad",
      &f.magfree_thumb_motion_noise_rad_sqrt_rad, R::kNonNegative);
  num("finger", "acc_noise_m_s2", &f.acc_noise_m_s2, R::kPositive);
  num("finger", "acc_gate_m_s2", &f.acc_gate_m_s2, R::kPositive);
  num("finger", "acc_gyr_gate_rad_s", &f.acc_gyr_gate_rad_s, R::kPositive);
  num("finger", "acc_gate_weight", &f.acc_gate_weight, R::kNonNegative);
  flag("finger", "acc_lever_arm", &f.acc_lever_arm);
  num("finger", "acc_direction_sigma_rad", &f.acc_direction_sigma_rad, R::kNonNegative);
  num("finger", "acc_dynamic_weight", &f.acc_dynamic_weight, R::kNonNegative);
  num("finger", "mag_noise_ut", &f.mag_noise_ut, R::kPositive);
  num("finger", "mag_gate_ut", &f.mag_gate_ut, R::kPositive);
  num("finger", "mag_dip_gate_deg", &f.mag_dip_gate_deg, R::kPositive);
  num("finger", "mag_dip_acc_tol_m_s2", &f.mag_dip_acc_tol_m_s2, R::kNonNegative);
  num("finger", "mag_innovation_gate", &f.mag_innovation_gate, R::kAny);
  num("finger", "mag_gate_weight", &f.mag_gate_weight, R::kNonNegative);
  flag("finger", "mag_reject_with_hand", &f.mag_reject_with_hand);
  num("finger", "mag_reject_hold_s", &f.mag_reject_hold_s, R::kNonNegative);
  flag("finger", "use_magnetometer", &f.use_magnetometer);
  num("finger", "mcp_pro_sigma_deg", &f.mcp_pro_sigma_deg, R::kPositive);
  num("finger", "ip_abd_sigma_deg", &f.ip_abd_sigma_deg, R::kPositive);
  num("finger", "ip_pro_sigma_deg", &f.ip_pro_sigma_deg, R::kPositive);
  num("finger", "cmc_pro_sigma_deg", &f.cmc_pro_sigma_deg, R::kAny);
  num("finger", "mcp_abd_sigma_deg", &f.mcp_abd_sigma_deg, R::kAny);
  num("finger", "magfree_abd_sigma_deg", &f.magfree_abd_sigma_deg, R::kAny);
  num("finger", "mcp_abd_huber_deg", &f.mcp_abd_huber_deg, R::kAny);
  num("finger", "constraint_sigma_per_flex", &f.constraint_sigma_per_flex, R::kNonNegative);
  num("finger", "rest_gyr_rad_s", &f.rest_gyr_rad_s, R::kAny);
  num("finger", "rest_min_s", &f.rest_min_s, R::kNonNegative);
  num("finger", "rest_rate_sigma_rad_s", &f.rest_rate_sigma_rad_s, R::kPositive);
  flag("finger", "constraints_every_instant", &f.constraints_every_instant);
  flag("finger", "joseph_form", &f.joseph_form);
  num("finger", "init_angle_sigma_deg", &f.init_angle_sigma_deg, R::kPositive);
  num("finger", "init_bias_sigma_rad_s", &f.init_bias_sigma_rad_s, R::kPositive);
  num("finger", "clip_margin", &f.clip_margin, R::kFraction);
  num("finger", "clip_rate_noise_rad_s_sqrt_hz", &f.clip_rate_noise_rad_s_sqrt_hz, R::kPositive);
  num("finger", "max_dt_s", &f.max_dt_s, R::kPositive);
  auto& h = p.hand;
  num("hand", "gravity_m_s2", &h.gravity_m_s2, R::kPositive);
  num("hand", "init_window_s", &h.init_window_s, R::kPositive);
  num("hand", "init_tilt_sigma_rad", &h.init_tilt_sigma_rad, R::kPositive);
  num("hand", "init_heading_sigma_rad", &h.init_heading_sigma_rad, R::kPositive);
  num("hand", "init_bias_sigma_rad_s", &h.init_bias_sigma_rad_s, R::kPositive);
  num("hand", "gyr_noise_rad_s_sqrt_hz", &h.gyr_noise_rad_s_sqrt_hz, R::kPositive);
  num("hand", "gyr_bias_rw_rad_s2_sqrt_hz", &h.gyr_bias_rw_rad_s2_sqrt_hz, R::kNonNegative);
  num("hand", "max_dt_s", &h.max_dt_s, R::kPositive);
  num("hand", "acc_noise_rad", &h.acc_noise_rad, R::kNonNegative);
  num("hand", "acc_gate_m_s2", &h.acc_gate_m_s2, R::kPositive);
  num("hand", "acc_norm_inflation", &h.acc_norm_inflation, R::kNonNegative);
  num("hand", "acc_rest_noise_rad", &h.acc_rest_noise_rad, R::kNonNegative);
  num("hand", "acc_noise_m_s2_sqrt_hz", &h.acc_noise_m_s2_sqrt_hz, R::kPositive);
  num("hand", "vel_aid_sigma_m_s", &h.vel_aid_sigma_m_s, R::kPositive);
  num("hand", "vel_aid_tau_s", &h.vel_aid_tau_s, R::kPositive);
  num("hand", "zupt_sigma_m_s", &h.zupt_sigma_m_s, R::kPositive);
  num("hand", "mag_heading_noise_rad", &h.mag_heading_noise_rad, R::kPositive);
  num("hand", "mag_norm_gate_rel", &h.mag_norm_gate_rel, R::kPositive);
  num("hand", "mag_dip_gate_rad", &h.mag_dip_gate_rad, R::kPositive);
  num("hand", "mag_gate_inflation", &h.mag_gate_inflation, R::kNonNegative);
  num("hand", "mag_min_horizontal_ut", &h.mag_min_horizontal_ut, R::kNonNegative);
  num("hand", "mag_new_reference_s", &h.mag_new_reference_s, R::kPositive);
  num("hand", "mag_reference_tau_s", &h.mag_reference_tau_s, R::kPositive);
  flag("hand", "mag_skip_held", &h.mag_skip_held);
  num("hand", "rest_gyr_rad_s", &h.rest_gyr_rad_s, R::kNonNegative);
  num("hand", "rest_acc_dev_m_s2", &h.rest_acc_dev_m_s2, R::kNonNegative);
  num("hand", "rest_acc_norm_m_s2", &h.rest_acc_norm_m_s2, R::kNonNegative);
  num("hand", "rest_acc_lowpass_tau_s", &h.rest_acc_lowpass_tau_s, R::kPositive);
  num("hand", "rest_min_s", &h.rest_min_s, R::kNonNegative);
  num("hand", "rest_bias_noise_rad_s", &h.rest_bias_noise_rad_s, R::kNonNegative);
  num("hand", "position_valid_s", &h.position_valid_s, R::kNonNegative);
  return e;
}

std::string path_of(const Entry& e) { return e.section.empty() ? e.key : e.section + "." + e.key; }

std::string scalar_text(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsMap()) return "a map";
  if (n.IsSequence()) return "a list";
  return "nothing";
}

}  // namespace

EstimatorParams parse_estimator_params(const std::string& yaml_text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& ex) {
    io::throw_input_error(name, ex.mark.line + 1, "not valid YAML: " + ex.msg);
  }
  if (!root.IsMap())
    io::throw_input_error(name, 0,
                          "found " + scalar_text(root) + ", expected a map of estimator settings");
  EstimatorParams p;
  auto list = entries(p);
  std::vector<std::string> problems;
  auto line_of = [](const YAML::Node& n) {
    return " (line " + std::to_string(n.Mark().line + 1) + ")";
  };

  // Known keys per section.
  std::set<std::string> top = {"format", "finger", "hand"};
  std::map<std::string, std::set<std::string>> known;
  for (const auto& e : list) {
    if (e.section.empty())
      top.insert(e.key);
    else
      known[e.section].insert(e.key);
  }
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    if (!top.count(k)) problems.push_back(k + line_of(kv.first) + ": unknown key");
  }
  const YAML::Node fmt = static_cast<const YAML::Node&>(root)["format"];
  if (!fmt) {
    problems.push_back("format: missing, expected 'handkin-estimator/1'");
  } else if (!fmt.IsScalar() || fmt.Scalar() != "handkin-estimator/1") {
    problems.push_back("format = " + scalar_text(fmt) + ": expected 'handkin-estimator/1'");
  }
  for (const std::string sec : {"finger", "hand"}) {
    const YAML::Node n = static_cast<const YAML::Node&>(root)[sec];
    if (!n) {
      problems.push_back(sec + ": missing section");
      continue;
    }
    if (!n.IsMap()) {
      problems.push_back(sec + " = " + scalar_text(n) + line_of(n) + ": expected a map");
      continue;
    }
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      if (!known[sec].count(k))
        problems.push_back(sec + "." + k + line_of(kv.first) + ": unknown key");
    }
  }
  const YAML::Node& croot = root;
  for (const auto& e : list) {
    if (!e.section.empty() && !(croot[e.section] && croot[e.section].IsMap())) continue;
    // (yaml-cpp: construct, never assign, nodes; assignment writes through.)
    const YAML::Node n = e.section.empty() ? croot[e.key] : croot[e.section][e.key];
    const std::string path = path_of(e);
    if (!n) {
      problems.push_back(path + ": missing");
      continue;
    }
    if (e.b) {
      bool v = false;
      if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
        problems.push_back(path + " = " + scalar_text(n) + line_of(n) + ": expected true or false");
        continue;
      }
      *e.b = v;
      continue;
    }
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
      problems.push_back(path + " = " + scalar_text(n) + line_of(n) + ": expected a finite number");
      continue;
    }
    const std::string found = path + " = " + n.Scalar() + line_of(n);
    // Every setting is a noise, a gate, a time or a rate of a hand: beyond 1e6 in its unit it
    // overflows the filter (a 1e10 s timeout in int64 ns) or makes every row empty.
    if (std::abs(v) > kMaxSetting) {
      problems.push_back(found + ": must be at most 1e6 in size");
      continue;
    }
    switch (e.rule) {
      case Rule::kPositive:
        if (!(v >= kMinPositiveSetting))
          problems.push_back(found + (v > 0.0 ? ": must be at least 1e-12" : ": must be > 0"));
        break;
      case Rule::kNonNegative:
        if (!(v >= 0.0)) problems.push_back(found + ": must be >= 0");
        break;
      case Rule::kFraction:
        if (!(v >= 0.0 && v < 1.0)) problems.push_back(found + ": must be in [0, 1)");
        break;
      case Rule::kAny:
        break;
    }
    *e.d = v;
  }
  if (!problems.empty()) {
    std::string msg =
        problems.size() == 1 ? problems[0] : std::to_string(problems.size()) + " problems:";
    if (problems.size() > 1)
      for (const auto& pr : problems) msg += "\n  " + pr;
    io::throw_input_error(name, 0, msg);
  }
  return p;
}

EstimatorParams read_estimator_params(const std::filesystem::path& file) {
  return parse_estimator_params(io::read_text_file(file), file.string());
}

std::string estimator_params_to_yaml(const EstimatorParams& params) {
  EstimatorParams p = params;
  std::ostringstream o;
  o.precision(17);
  o << "format: handkin-estimator/1\n";
  std::string section = "";
  for (const auto& e : entries(p)) {
    if (e.section != section) {
      section = e.section;
      o << section << ":\n";
    }
    o << (section.empty() ? "" : "  ") << e.key << ": ";
    if (e.b)
      o << (*e.b ? "true" : "false");
    else
      o << *e.d;
    o << "\n";
  }
  return o.str();
}

}  // namespace handkin
