#include "handkin/calib/pinch.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "handkin/calib/steps.h"

namespace handkin::calib {

namespace {

constexpr std::array<Finger, 2> kPinchFingers{Finger::kThumb, Finger::kIndex};

bool has_pinch_sensors(const CalibRecording& r) {
  bool sensors = r.has_sensor(kHandSensor);
  for (Finger f : kPinchFingers)
    for (int k = 0; k < kSegmentsPerFinger; ++k) sensors = sensors && r.has_sensor(sensor_id(f, k));
  return sensors;
}

}  // namespace

TipToTip tip_to_tip(const CalibRecording& r, const HandModel& model, std::size_t from,
                    std::size_t begin, std::size_t end) {
  TipToTip out;
  const std::size_t N = end > begin ? end - begin : 0;
  out.d.assign(N, Vec3d::Zero());
  out.u_thumb.assign(N, Vec3d::Zero());
  out.u_index.assign(N, Vec3d::Zero());
  const std::vector<Quatd> dH = strapdown(r, kHandSensor, from, begin, end);
  const Quatd q_H_imuH = model.hand_q_seg_imu;
  for (int fi = 0; fi < 2; ++fi) {
    const FingerModel& fm = model.finger(kPinchFingers[fi]);
    // The fingertip's direction in the distal segment (y for a model that handkin fit writes; a
    // model with a lateral fingertip offset keeps it, the length scales it).
    const Vec3d& n2 = fm.segments[2].next_centre_mm;
    const Vec3d tip_dir = n2.norm() > 1e-9 ? Vec3d(n2.normalized()) : Vec3d(Vec3d::UnitY());
    const double sign = fi == 0 ? 1.0 : -1.0;
    std::vector<Vec3d>& u = fi == 0 ? out.u_thumb : out.u_index;
    Quatd q_H_seg_flat = Quatd::Identity();
    std::array<std::vector<Quatd>, kSegmentsPerFinger> dS;
    std::array<Quatd, kSegmentsPerFinger> q_imuH_imus_flat;
    for (int k = 0; k < kSegmentsPerFinger; ++k) {
      q_H_seg_flat = q_H_seg_flat * fm.joints[k].q_neutral;
      q_imuH_imus_flat[k] = q_H_imuH.conjugate() * q_H_seg_flat * fm.segments[k].q_seg_imu;
      dS[k] = strapdown(r, sensor_id(kPinchFingers[fi], k), from, begin, end);
    }
    for (std::size_t n = 0; n < N; ++n) {
      Vec3d p = fm.root_centre_mm;
      for (int k = 0; k < kSegmentsPerFinger; ++k) {
        const Quatd q_H_seg = q_H_imuH * dH[n].conjugate() * q_imuH_imus_flat[k] * dS[k][n] *
                              fm.segments[k].q_seg_imu.conjugate();
        if (k < 2)
          p += q_H_seg * fm.segments[k].next_centre_mm;
        else
          u[n] = sign * (q_H_seg * tip_dir);
      }
      out.d[n] += sign * p;
    }
  }
  return out;
}

std::vector<PhaseSpan> detect_contacts(const CalibRecording& r, const HandModel& model,
                                       const std::array<double, 2>& tip_mm,
                                       const ContactOptions& options) {
  std::vector<PhaseSpan> out;
  for (Finger f : kPinchFingers)
    if (!model.has_finger(f)) return out;
  if (!has_pinch_sensors(r)) return out;
  // Instants not to look at: the flex phases, and those already in a contact (labelled phases
  // may overlap, and each instant counts once).
  std::vector<char> skip(r.size, 0);
  for (const PhaseSpan& p : r.spans("flex"))
    for (std::size_t n = p.begin; n < std::min(p.end, r.size); ++n) skip[n] = 1;
  const auto max_n = static_cast<std::size_t>(options.max_from_flat_s / r.dt_s);
  const auto min_n = static_cast<std::size_t>(options.min_contact_s / r.dt_s);
  const auto trim = static_cast<std::size_t>(options.trim_s / r.dt_s);
  for (const PhaseSpan& m : r.phases) {
    if (m.label == "flat" || m.label == "rest" || m.label == "flex" || m.label == "contact")
      continue;
    // The strapdown runs from the nearest flat pose, forward or backward, up to max_from_flat_s.
    const auto from = nearest_flat(r, m.begin, m.end);
    if (!from) continue;
    std::size_t begin = m.begin, end = m.end;
    if (*from < m.begin)
      end = std::min(end, *from + max_n);
    else if (*from > max_n)
      begin = std::max(begin, *from - max_n);
    if (end <= begin + min_n) continue;
    const TipToTip t = tip_to_tip(r, model, *from, begin, end);
    const std::size_t N = end - begin;
    std::vector<Vec3d> v(N);
    for (std::size_t i = 0; i < N; ++i)
      v[i] = t.d[i] + tip_mm[0] * t.u_thumb[i] + tip_mm[1] * t.u_index[i];
    // Held together: the tips within max_distance_mm, their vector moving slower than
    // max_speed_mm_s (central differences over ±half), outside the skipped instants.
    const std::size_t half = std::max<std::size_t>(1, static_cast<std::size_t>(0.05 / r.dt_s));
    std::vector<char> held(N, 0);
    for (std::size_t i = half; i + half < N; ++i) {
      const double speed = (v[i + half] - v[i - half]).norm() / (2.0 * half * r.dt_s);
      held[i] = !skip[begin + i] && v[i].norm() < options.max_distance_mm &&
                speed < options.max_speed_mm_s;
    }
    for (auto [b, e] : mask_runs(held, min_n + 2 * trim)) {
      out.push_back({"contact", begin + b + trim, begin + e - trim});
      std::fill(skip.begin() + static_cast<std::ptrdiff_t>(begin + b),
                skip.begin() + static_cast<std::ptrdiff_t>(begin + e), 1);
    }
  }
  return out;
}

std::optional<PinchFit> fit_pinch_tips(const std::vector<CalibRecording>& recs,
                                       const HandModel& model,
                                       const std::array<double, 2>& prior_mm,
                                       const std::array<double, 2>& prior_sd_mm, double sigma_mm,
                                       const std::optional<Vec3d>& cmc_prior_sd_mm,
                                       const std::vector<std::vector<PhaseSpan>>* contacts) {
  for (Finger f : kPinchFingers)
    if (!model.has_finger(f)) return std::nullopt;
  // Rows: 3 per contact (the mean tip-to-tip vector), whitened by sigma_mm.
  std::vector<Eigen::RowVector2d> rows;
  std::vector<double> rhs;
  for (std::size_t ri = 0; ri < recs.size(); ++ri) {
    const CalibRecording& r = recs[ri];
    if (!has_pinch_sensors(r)) continue;
    const std::vector<PhaseSpan> spans =
        contacts && ri < contacts->size() ? (*contacts)[ri] : r.spans("contact");
    for (const PhaseSpan& c : spans) {
      if (c.end <= c.begin + 2) continue;
      const auto start = nearest_flat(r, c.begin, c.end);
      if (!start) continue;
      const TipToTip t = tip_to_tip(r, model, *start, c.begin, c.end);
      Vec3d d = Vec3d::Zero();
      std::array<Vec3d, 2> u{Vec3d::Zero(), Vec3d::Zero()};
      for (std::size_t n = 0; n < t.d.size(); ++n) {
        d += t.d[n];
        u[0] += t.u_thumb[n];
        u[1] += t.u_index[n];
      }
      const double m = static_cast<double>(t.d.size());
      d /= m;
      u[0] /= m;
      u[1] /= m;
      for (int a = 0; a < 3; ++a) {
        rows.push_back(Eigen::RowVector2d(u[0][a], u[1][a]) / sigma_mm);
        rhs.push_back(-d[a] / sigma_mm);
      }
    }
  }
  if (rows.empty()) return std::nullopt;
  // Unknowns: ℓ_t, ℓ_i, then (with the CMC centre) δ (3).
  const bool roots = cmc_prior_sd_mm.has_value();
  const int nu = roots ? 5 : 2;
  const int nc = static_cast<int>(rows.size()) / 3;
  const int nrows = static_cast<int>(rows.size());
  const int n = nrows + nu;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, nu);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < nrows; ++i) {
    A.block<1, 2>(i, 0) = rows[static_cast<std::size_t>(i)];
    if (roots) A(i, 2 + i % 3) = 1.0 / sigma_mm;  // + δ
    b[i] = rhs[static_cast<std::size_t>(i)];
  }
  // Priors: (ℓ - ℓ_prior) / σ_prior; δ / σ_cmc.
  for (int fi = 0; fi < 2; ++fi) {
    A(nrows + fi, fi) = 1.0 / prior_sd_mm[fi];
    b[nrows + fi] = prior_mm[fi] / prior_sd_mm[fi];
  }
  if (roots)
    for (int a = 0; a < 3; ++a) A(nrows + 2 + a, 2 + a) = 1.0 / (*cmc_prior_sd_mm)[a];
  // Solve; where the contacts disagree more than sigma_mm says (reduced chi-square of the
  // contact rows above 1), their σ is scaled up by it and the problem solved again.
  PinchFit out;
  out.contacts = nc;
  double scale = 1.0;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(nu);
  Eigen::MatrixXd N = Eigen::MatrixXd::Identity(nu, nu);
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::MatrixXd As = A;
    Eigen::VectorXd bs = b;
    As.topRows(nrows) /= scale;
    bs.head(nrows) /= scale;
    N = As.transpose() * As;
    x = N.ldlt().solve(As.transpose() * bs);
    const Eigen::VectorXd e = As * x - bs;
    // 3 nc contact rows + one prior row per unknown.
    out.chi2_per_dof = e.squaredNorm() / static_cast<double>(nrows);
    out.residual_rms_mm =
        sigma_mm * scale * e.head(nrows).norm() / std::sqrt(static_cast<double>(nc));
    if (out.chi2_per_dof <= 1.0) break;
    scale *= std::sqrt(out.chi2_per_dof);
  }
  const Eigen::MatrixXd cov = N.inverse();
  for (int fi = 0; fi < 2; ++fi) {
    out.tip_mm[fi] = x[fi];
    out.sd_mm[fi] = std::sqrt(cov(fi, fi));
    // A length 3 population sd from the regression is a chain error (centres, axes) showing in
    // the tip-to-tip vector, not a finger: the pinch is then not used.
    out.consistent = out.consistent && std::abs(x[fi] - prior_mm[fi]) <= 3.0 * prior_sd_mm[fi];
  }
  if (roots) {
    out.cmc_fitted = true;
    for (int a = 0; a < 3; ++a) {
      out.cmc_shift_mm[a] = x[2 + a];
      out.cmc_sd_mm[a] = std::sqrt(cov(2 + a, 2 + a));
      out.consistent = out.consistent && std::abs(x[2 + a]) <= 3.0 * (*cmc_prior_sd_mm)[a];
    }
  }
  return out;
}

}  // namespace handkin::calib
