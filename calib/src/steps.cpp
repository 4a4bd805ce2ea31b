#include "handkin/calib/steps.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "handkin/calib/costs.h"

namespace handkin::calib {
namespace {

bool is_motion_label(const std::string& label) { return label != "flat" && label != "rest"; }

/// How far from its flat pose unlabelled motion gives relative-rate samples (s): SPEC's
/// calibration protocol takes less than a minute.
constexpr double kMotionFromFlatS = 60.0;

template <typename S>
void thin(std::vector<S>& v, int max_count) {
  if (max_count <= 0 || v.size() <= static_cast<std::size_t>(max_count)) return;
  std::vector<S> out;
  out.reserve(max_count);
  const double step = static_cast<double>(v.size()) / max_count;
  for (int i = 0; i < max_count; ++i) out.push_back(v[static_cast<std::size_t>(i * step)]);
  v.swap(out);
}

}  // namespace

ceres::Solver::Options solver_options(const FitOptions& o) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = 1;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-12;
  so.logging_type = ceres::SILENT;
  return so;
}

std::optional<Vec3d> flat_mean_acc(const std::vector<CalibRecording>& recs, SensorId s) {
  Vec3d sum = Vec3d::Zero();
  std::size_t count = 0;
  for (const CalibRecording& r : recs) {
    if (!r.has_sensor(s)) continue;
    for (const PhaseSpan& p : r.spans("flat"))
      for (std::size_t n = p.begin; n < p.end; ++n) {
        sum += r.sensors[s].acc_m_s2[n];
        ++count;
      }
  }
  if (count == 0 || sum.norm() < 1e-9) return std::nullopt;
  return Vec3d(sum / static_cast<double>(count));
}

std::optional<Vec3d> flat_up_direction(const std::vector<CalibRecording>& recs, SensorId s) {
  Vec3d sum = Vec3d::Zero();
  std::size_t count = 0;
  for (const CalibRecording& r : recs) {
    if (!r.has_sensor(s)) continue;
    for (const PhaseSpan& p : r.spans("flat")) {
      for (std::size_t n = p.begin; n < p.end; ++n) {
        const Vec3d& a = r.sensors[s].acc_m_s2[n];
        if (a.norm() > 1.0) sum += a.normalized();
        ++count;
      }
    }
  }
  if (count == 0 || sum.norm() < 1e-9) return std::nullopt;
  return sum.normalized();
}

JointSamples collect_joint_samples(const std::vector<CalibRecording>& recs, Finger f, int k,
                                   const FitOptions& options) {
  JointSamples js;
  js.child = sensor_id(f, k);
  js.parent = parent_sensor(f, k);
  for (const CalibRecording& r : recs) {
    if (!r.has_sensor(js.parent) || !r.has_sensor(js.child)) continue;
    const SensorSeries& P = r.sensors[js.parent];
    const SensorSeries& C = r.sensors[js.child];
    const bool has_flex = !r.spans("flex").empty();
    // Labelled phases may overlap (a `contact` inside `free`): count each instant once, the
    // flex phases first (they decide whether a root-joint sample is a hinge sample).
    std::vector<char> used(r.size, 0);
    std::vector<PhaseSpan> ordered = r.spans("flex");
    for (const PhaseSpan& p : r.phases)
      if (p.label != "flex") ordered.push_back(p);
    for (const PhaseSpan& p : ordered) {
      if (!is_motion_label(p.label)) continue;
      const bool hinge_ok = k > 0 || !has_flex || p.label == "flex";
      for (std::size_t n = p.begin; n < p.end; ++n) {
        if (used[n]) continue;
        used[n] = 1;
        const double rate = std::max(P.gyr_rad_s[n].norm(), C.gyr_rad_s[n].norm());
        if (rate < options.min_motion_rad_s) continue;
        if (hinge_ok)
          js.hinge.push_back({P.gyr_rad_s[n], C.gyr_rad_s[n]});
        else
          js.hinge_other.push_back({P.gyr_rad_s[n], C.gyr_rad_s[n]});
        js.lever.push_back({P.acc_m_s2[n], C.acc_m_s2[n],
                            LeverArmCost::lever_matrix(P.gyr_rad_s[n], P.dgyr_rad_s2[n]),
                            LeverArmCost::lever_matrix(C.gyr_rad_s[n], C.dgyr_rad_s2[n])});
        js.parent_peak_rad_s = std::max(js.parent_peak_rad_s, P.gyr_rad_s[n].norm());
      }
    }
  }
  // Relative-rate hinge samples: every joint is a hinge in the flex phases. Where no recording
  // of the fit has a flex phase (none labelled), all their motion gives them instead, up to
  // kMotionFromFlatS from the flat pose the strapdown starts from (its drift grows with time):
  // the PIP, DIP and IP are hinges there too, and an MCP's abduction, about an axis across its
  // flexion axis, hardly turns the principal axis of the relative rate. Not the thumb CMC, which
  // circumducts.
  bool any_flex = false;
  for (const CalibRecording& r : recs) any_flex = any_flex || !r.spans("flex").empty();
  const bool from_motion = !any_flex && !(f == Finger::kThumb && k == 0);
  // The neighbouring joints' IMUs (the soft tissue's neighbour terms; as the refinement, not at
  // the root joints).
  const bool tissue = options.neighbour_tissue_sigma > 0 && k > 0;
  const bool next_exists = tissue && k + 1 < kSegmentsPerFinger;
  const SensorId next = next_exists ? sensor_id(f, k + 1) : js.child;
  const SensorId prev = tissue ? parent_sensor(f, k - 1) : js.parent;
  for (const CalibRecording& r : recs) {
    if (!r.has_sensor(js.parent) || !r.has_sensor(js.child)) continue;
    const bool has_next = next_exists && r.has_sensor(next);
    const bool has_prev = tissue && r.has_sensor(prev);
    std::vector<PhaseSpan> spans = r.spans("flex");
    if (from_motion)
      for (const PhaseSpan& p : r.phases)
        if (is_motion_label(p.label)) spans.push_back(p);
    const auto max_n = static_cast<std::size_t>(kMotionFromFlatS / r.dt_s);
    for (PhaseSpan p : spans) {
      const auto from = nearest_flat(r, p.begin, p.end);
      if (!from) continue;
      if (from_motion && *from < p.begin) p.end = std::min(p.end, *from + max_n);
      if (from_motion && *from >= p.end && *from > max_n)
        p.begin = std::max(p.begin, *from - max_n);
      if (p.end <= p.begin) continue;
      const std::vector<Quatd> dp = strapdown(r, js.parent, *from, p.begin, p.end);
      const std::vector<Quatd> dc = strapdown(r, js.child, *from, p.begin, p.end);
      const std::vector<Quatd> dn =
          has_next ? strapdown(r, next, *from, p.begin, p.end) : std::vector<Quatd>{};
      const std::vector<Quatd> dpp =
          has_prev ? strapdown(r, prev, *from, p.begin, p.end) : std::vector<Quatd>{};
      const SensorSeries& P = r.sensors[js.parent];
      const SensorSeries& C = r.sensors[js.child];
      for (std::size_t n = p.begin; n < p.end; ++n) {
        const double rate = std::max(P.gyr_rad_s[n].norm(), C.gyr_rad_s[n].norm());
        if (rate < options.min_motion_rad_s) continue;
        RelativeSample s;
        s.w_c = C.gyr_rad_s[n];
        s.v_p = dp[n - p.begin] * P.gyr_rad_s[n];
        s.D_p = dp[n - p.begin].toRotationMatrix();
        s.D_c = dc[n - p.begin].toRotationMatrix();
        if (has_next) {
          s.has_next = true;
          s.w_n = r.sensors[next].gyr_rad_s[n];
          s.D_n = dn[n - p.begin].toRotationMatrix();
        }
        if (has_prev) {
          s.has_prev = true;
          s.w_pp = r.sensors[prev].gyr_rad_s[n];
          s.D_pp = dpp[n - p.begin].toRotationMatrix();
        }
        js.relative.push_back(s);
      }
    }
  }
  // Two-axis root joints: orientations wherever they move outside the flex phases.
  if (k == 0) {
    for (const CalibRecording& r : recs) {
      if (!r.has_sensor(js.parent) || !r.has_sensor(js.child) || r.spans("flex").empty()) continue;
      std::vector<char> used(r.size, 0);
      for (const PhaseSpan& p : r.spans("flex"))
        for (std::size_t n = p.begin; n < p.end; ++n) used[n] = 1;
      for (const PhaseSpan& p : r.phases) {
        if (!is_motion_label(p.label) || p.label == "flex") continue;
        const auto from = nearest_flat(r, p.begin, p.end);
        if (!from) continue;
        const std::vector<Quatd> dp = strapdown(r, js.parent, *from, p.begin, p.end);
        const std::vector<Quatd> dc = strapdown(r, js.child, *from, p.begin, p.end);
        const SensorSeries& P = r.sensors[js.parent];
        const SensorSeries& C = r.sensors[js.child];
        for (std::size_t n = p.begin; n < p.end; ++n) {
          if (used[n]) continue;
          used[n] = 1;
          const double rate = std::max(P.gyr_rad_s[n].norm(), C.gyr_rad_s[n].norm());
          if (rate < options.min_motion_rad_s) continue;
          js.universal.push_back(
              {dp[n - p.begin].toRotationMatrix(), dc[n - p.begin].toRotationMatrix()});
        }
      }
    }
    thin(js.universal, options.max_samples_per_joint);
  }
  thin(js.relative, options.max_samples_per_joint);
  thin(js.hinge, options.max_samples_per_joint);
  thin(js.lever, options.max_samples_per_joint);
  thin(js.hinge_other, options.max_samples_per_joint);
  return js;
}

std::vector<Quatd> strapdown(const CalibRecording& r, SensorId s, std::size_t from,
                             std::size_t begin, std::size_t end) {
  const std::vector<Vec3d>& w = r.sensors[s].gyr_rad_s;
  const std::vector<Vec3d>& dw = r.sensors[s].dgyr_rad_s2;
  std::vector<Quatd> out(end > begin ? end - begin : 0, Quatd::Identity());
  auto qdot = [](const Quatd& q, const Vec3d& om) {
    const Quatd p = q * Quatd(0.0, om.x(), om.y(), om.z());
    return Eigen::Vector4d(0.5 * p.w(), 0.5 * p.x(), 0.5 * p.y(), 0.5 * p.z());
  };
  auto add = [](const Quatd& q, const Eigen::Vector4d& d, double h) {
    return Quatd(q.w() + h * d[0], q.x() + h * d[1], q.y() + h * d[2], q.z() + h * d[3]);
  };
  // One RK4 step from grid index a to b = a ± 1 (h signed).
  auto step = [&](const Quatd& q, std::size_t a, std::size_t b, double h) {
    const Vec3d wm = 0.5 * (w[a] + w[b]) + (h / 8.0) * (dw[a] - dw[b]);
    const Eigen::Vector4d k1 = qdot(q, w[a]);
    const Eigen::Vector4d k2 = qdot(add(q, k1, 0.5 * h), wm);
    const Eigen::Vector4d k3 = qdot(add(q, k2, 0.5 * h), wm);
    const Eigen::Vector4d k4 = qdot(add(q, k3, h), w[b]);
    const Eigen::Vector4d d = (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0;
    return add(q, d, h).normalized();
  };
  Quatd q = Quatd::Identity();
  if (from <= begin) {
    for (std::size_t n = from; n < end; ++n) {
      if (n >= begin) out[n - begin] = q;
      if (n + 1 < r.size) q = step(q, n, n + 1, r.dt_s);
    }
  } else {
    for (std::size_t n = from; n > begin;) {
      q = step(q, n, n - 1, -r.dt_s);
      --n;
      if (n < end) out[n - begin] = q;
    }
  }
  return out;
}

std::optional<std::size_t> nearest_flat(const CalibRecording& r, std::size_t begin,
                                        std::size_t end) {
  std::optional<std::size_t> from;
  std::size_t best = static_cast<std::size_t>(-1);
  for (const PhaseSpan& fl : r.spans("flat")) {
    if (fl.end <= fl.begin) continue;
    if (fl.end <= begin && begin - fl.end < best) {
      best = begin - fl.end;
      from = fl.end - 1;
    } else if (fl.begin >= end && fl.begin - end < best) {
      best = fl.begin - end;
      from = fl.begin;
    }
  }
  return from;
}

namespace {

/// Relative rate of every sample for the flat-pose relative orientation R0 (child → parent).
Mat3d relative_scatter(const std::vector<RelativeSample>& samples, const Mat3d& R0) {
  Mat3d S = Mat3d::Zero();
  for (const RelativeSample& s : samples) {
    const Vec3d u = s.w_c - s.D_c.transpose() * (R0.transpose() * s.v_p);
    S += u * u.transpose();
  }
  return S;
}

}  // namespace

AxisFit fit_relative_axes(const std::vector<RelativeSample>& samples, const Vec3d& x_p,
                          const Vec3d& x_c) {
  AxisFit out;
  if (samples.empty()) return out;
  const Mat3d Ra = Quatd::FromTwoVectors(x_c, x_p).toRotationMatrix();
  auto R0_of = [&](double psi) {
    return Mat3d(Ra * Eigen::AngleAxisd(psi, x_c.normalized()).toRotationMatrix());
  };
  // Energy of the relative rate off its principal axis.
  auto off_axis = [&](double psi) {
    const Mat3d S = relative_scatter(samples, R0_of(psi));
    const Vec3d ev = Eigen::SelfAdjointEigenSolver<Mat3d>(S).eigenvalues();
    return ev[0] + ev[1];
  };
  double best_psi = 0.0, best = 1e300;
  for (int i = 0; i < 180; ++i) {
    const double psi = i * kPi / 90.0;
    const double c = off_axis(psi);
    if (c < best) {
      best = c;
      best_psi = psi;
    }
  }
  // Golden section on [ψ - 2°, ψ + 2°].
  double a = best_psi - kPi / 90.0, b = best_psi + kPi / 90.0;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c1 = b - g * (b - a), c2 = a + g * (b - a);
  double f1 = off_axis(c1), f2 = off_axis(c2);
  for (int it = 0; it < 60; ++it) {
    if (f1 < f2) {
      b = c2;
      c2 = c1;
      f2 = f1;
      c1 = b - g * (b - a);
      f1 = off_axis(c1);
    } else {
      a = c1;
      c1 = c2;
      f1 = f2;
      c2 = a + g * (b - a);
      f2 = off_axis(c2);
    }
  }
  const double psi = 0.5 * (a + b);
  const Mat3d R0 = R0_of(psi);
  Eigen::SelfAdjointEigenSolver<Mat3d> es(relative_scatter(samples, R0));
  out.j_c = es.eigenvectors().col(2).normalized();
  out.j_p = (R0 * out.j_c).normalized();
  out.rms_rad_s =
      std::sqrt(std::max(0.0, es.eigenvalues()[0] + es.eigenvalues()[1]) / samples.size());
  return out;
}

Vec3d principal_axis(const std::vector<Vec3d>& v) {
  Mat3d S = Mat3d::Zero();
  for (const Vec3d& w : v) S += w * w.transpose();
  if (S.norm() == 0.0) return Vec3d::UnitZ();
  Eigen::SelfAdjointEigenSolver<Mat3d> es(S);
  return es.eigenvectors().col(2).normalized();
}

AxisFit fit_hinge_axes(const std::vector<HingeSample>& samples, const Vec3d& x_p, const Vec3d& x_c,
                       const FitOptions& options) {
  AxisFit best;
  if (samples.empty()) return best;
  std::vector<Vec3d> wc, wp;
  for (const HingeSample& s : samples) {
    wc.push_back(s.w_c);
    wp.push_back(s.w_p);
  }
  // Starts: the child's principal axis with the parent's, and with directions perpendicular to
  // the parent's up (finger joint axes are close to horizontal in the flat pose).
  const Vec3d jc0 = principal_axis(wc);
  std::vector<Vec3d> jp_starts{principal_axis(wp)};
  const Vec3d u = x_p.unitOrthogonal(), v = x_p.cross(u);
  for (int i = 0; i < 6; ++i) {
    const double a = i * kPi / 6.0;
    jp_starts.push_back(std::cos(a) * u + std::sin(a) * v);
  }
  (void)x_c;
  double best_cost = 1e300;
  for (const Vec3d& jp0 : jp_starts) {
    Vec3d jp = jp0.normalized(), jc = jc0;
    ceres::Problem problem;
    for (const HingeSample& s : samples)
      problem.AddResidualBlock(HingeGyroCost::Create(s.w_p, s.w_c, options.hinge_sigma_rad_s),
                               new ceres::CauchyLoss(options.robust_scale_sigma), jp.data(),
                               jc.data());
    problem.SetManifold(jp.data(), new ceres::SphereManifold<3>());
    problem.SetManifold(jc.data(), new ceres::SphereManifold<3>());
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options(options), &problem, &summary);
    if (summary.final_cost < best_cost) {
      best_cost = summary.final_cost;
      best.j_p = jp.normalized();
      best.j_c = jc.normalized();
    }
  }
  double ss = 0.0;
  for (const HingeSample& s : samples) {
    const double e = s.w_p.cross(best.j_p).norm() - s.w_c.cross(best.j_c).norm();
    ss += e * e;
  }
  best.rms_rad_s = std::sqrt(ss / samples.size());
  return best;
}

CentreFit fit_joint_centre(const std::vector<LeverSample>& samples, const Vec3d& j_c,
                           const Vec3d& x_c, const Vec3d& c_p0, const Vec3d& c_c0,
                           double axis_sigma_mm, const FitOptions& options, const Vec3d& b_p0,
                           const Vec3d& b_c0) {
  CentreFit out;
  out.c_p = c_p0;
  out.c_c = c_c0;
  if (samples.empty()) return out;
  Vec3d jc = j_c, xc = x_c;
  Vec3d b_p = b_p0, b_c = b_c0;
  ceres::Problem problem;
  for (const LeverSample& s : samples)
    problem.AddResidualBlock(
        LeverArmCost::Create(s.a_p, s.G_p, s.a_c, s.G_c, options.lever_sigma_m_s2),
        new ceres::CauchyLoss(options.robust_scale_sigma), out.c_p.data(), out.c_c.data(),
        b_p.data(), b_c.data());
  problem.SetParameterBlockConstant(b_p.data());
  problem.SetParameterBlockConstant(b_c.data());
  problem.AddResidualBlock(AxisOffsetPrior::Create(axis_sigma_mm), nullptr, out.c_c.data(),
                           jc.data(), xc.data());
  problem.SetParameterBlockConstant(jc.data());
  problem.SetParameterBlockConstant(xc.data());
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(options), &problem, &summary);
  double ss = 0.0;
  for (const LeverSample& s : samples) {
    const double e = (s.a_p - b_p + s.G_p * (1e-3 * out.c_p)).norm() -
                     (s.a_c - b_c + s.G_c * (1e-3 * out.c_c)).norm();
    ss += e * e;
  }
  out.rms_m_s2 = std::sqrt(ss / samples.size());
  return out;
}

}  // namespace handkin::calib
