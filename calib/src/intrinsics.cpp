#include "handkin/calib/intrinsics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>

#include "handkin/calib/steps.h"
#include "handkin/io/errors.h"

namespace handkin::calib {
namespace {

std::string fmt(double v, int prec = 3) {
  std::ostringstream os;
  os.precision(prec);
  os << v;
  return os.str();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double median_step(const std::vector<double>& t) {
  std::vector<double> d;
  for (std::size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  return median(d);
}

/// Batch-means estimate of the integrated autocorrelation time of a series (≥ 1).
double correlation_time(const std::vector<double>& x, std::size_t batch) {
  const std::size_t nb = x.size() / batch;
  if (nb < 5) return 1.0;
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / x.size();
  double var = 0.0;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= x.size();
  if (var <= 0) return 1.0;
  double vb = 0.0;
  for (std::size_t b = 0; b < nb; ++b) {
    double m = 0.0;
    for (std::size_t i = 0; i < batch; ++i) m += x[b * batch + i];
    m /= batch;
    vb += (m - mean) * (m - mean);
  }
  vb /= nb;
  return std::max(1.0, batch * vb / var);
}

}  // namespace

std::optional<MagCalibration> fit_magnetometer(const std::vector<Vec3d>& raw, double min_coverage,
                                               int bias_replicates) {
  if (raw.size() < 50) return std::nullopt;
  // Algebraic fit: u · [x², y², z², 2xy, 2xz, 2yz, 2x, 2y, 2z] = 1.
  Vec3d mean = Vec3d::Zero();
  for (const Vec3d& m : raw) mean += m;
  mean /= raw.size();
  Eigen::MatrixXd D(raw.size(), 9);
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const Vec3d m = raw[i] - mean;  // centred for conditioning
    D.row(i) << m.x() * m.x(), m.y() * m.y(), m.z() * m.z(), 2 * m.x() * m.y(), 2 * m.x() * m.z(),
        2 * m.y() * m.z(), 2 * m.x(), 2 * m.y(), 2 * m.z();
  }
  const Eigen::VectorXd u =
      D.colPivHouseholderQr().solve(Eigen::VectorXd::Ones(static_cast<int>(raw.size())));
  Mat3d A;
  A << u[0], u[3], u[4], u[3], u[1], u[5], u[4], u[5], u[2];
  const Vec3d b(u[6], u[7], u[8]);
  Eigen::SelfAdjointEigenSolver<Mat3d> esA(A);
  if (esA.eigenvalues().minCoeff() <= 0) return std::nullopt;
  const Vec3d h_c = -A.ldlt().solve(b);
  MagCalibration mc;
  mc.hard_iron_ut = h_c + mean;
  // Coverage of directions about the centre.
  Mat3d scatter = Mat3d::Zero();
  double field = 0.0;
  for (const Vec3d& m : raw) {
    const Vec3d d = m - mc.hard_iron_ut;
    scatter += d.normalized() * d.normalized().transpose();
    field += d.norm();
  }
  scatter /= raw.size();
  mc.coverage = Eigen::SelfAdjointEigenSolver<Mat3d>(scatter).eigenvalues().minCoeff();
  if (mc.coverage < min_coverage) return std::nullopt;
  field /= raw.size();
  // A still sensor's noise ball also "covers the sphere" about a centre inside it: the radius
  // must be a field (the Earth's is 25-65 µT) and the readings must spread over a good part of it.
  double spread = 0.0;
  for (const Vec3d& m : raw) spread += (m - mean).squaredNorm();
  if (field < 10.0 || std::sqrt(spread / raw.size()) < 0.3 * field) return std::nullopt;
  mc.field_ut = field;
  const double k = 1.0 + h_c.dot(A * h_c);
  const Mat3d M = A / k;
  Eigen::SelfAdjointEigenSolver<Mat3d> esM(M);
  mc.soft_iron = field * esM.eigenvectors() * esM.eigenvalues().cwiseSqrt().asDiagonal() *
                 esM.eigenvectors().transpose();
  // Refinement with a robust loss (local disturbances are outliers of the ellipsoid).
  double s[6] = {mc.soft_iron(0, 0), mc.soft_iron(0, 1), mc.soft_iron(0, 2),
                 mc.soft_iron(1, 1), mc.soft_iron(1, 2), mc.soft_iron(2, 2)};
  double h[3] = {mc.hard_iron_ut.x(), mc.hard_iron_ut.y(), mc.hard_iron_ut.z()};
  auto refine = [field](const std::vector<Vec3d>& data, double* sp, double* hp) {
    ceres::Problem problem;
    const double sigma = 0.5;
    for (const Vec3d& m : data)
      problem.AddResidualBlock(MagEllipsoidCost::Create(m, field, sigma),
                               new ceres::CauchyLoss(3.0), sp, hp);
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = 50;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
  };
  refine(raw, s, h);
  mc.soft_iron << s[0], s[1], s[2], s[1], s[3], s[4], s[2], s[4], s[5];
  mc.hard_iron_ut = Vec3d(h[0], h[1], h[2]);
  double ss = 0.0;
  for (const Vec3d& m : raw) {
    const double e = (mc.soft_iron * (m - mc.hard_iron_ut)).norm() - field;
    ss += e * e;
  }
  mc.residual_rms_ut = std::sqrt(ss / raw.size());

  // Covariance of (s, h) (header): Gauss-Newton information of the inliers, the Jacobians taken
  // at the readings projected onto the fitted ellipsoid, scaled by the residuals' robust spread
  // and their correlation time.
  std::vector<double> e(raw.size()), ae(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    e[i] = (mc.soft_iron * (raw[i] - mc.hard_iron_ut)).norm() - field;
    ae[i] = std::abs(e[i]);
  }
  mc.sigma_ut = std::max(1e-3, 1.4826 * median(ae));
  {
    std::vector<double> clamped(e.size());
    for (std::size_t i = 0; i < e.size(); ++i)
      clamped[i] = std::clamp(e[i], -3.0 * mc.sigma_ut, 3.0 * mc.sigma_ut);
    mc.correlation_time = correlation_time(clamped, 20);
  }
  Eigen::Matrix<double, 9, 9> info = Eigen::Matrix<double, 9, 9>::Zero();
  const Mat3d Sinv = mc.soft_iron.inverse();
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (ae[i] > 3.0 * mc.sigma_ut) continue;
    const Vec3d v = mc.soft_iron * (raw[i] - mc.hard_iron_ut);
    if (v.norm() <= 0.0) continue;
    const Vec3d n = v.normalized();
    const Vec3d d = Sinv * (field * n);  // m̂ - h
    Eigen::Matrix<double, 9, 1> J;
    J << n[0] * d[0], n[0] * d[1] + n[1] * d[0], n[0] * d[2] + n[2] * d[0], n[1] * d[1],
        n[1] * d[2] + n[2] * d[1], n[2] * d[2], -(mc.soft_iron * n);
    info += J * J.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(info);
  if (es.eigenvalues().minCoeff() > 1e-12 * std::max(1.0, es.eigenvalues().maxCoeff())) {
    const Eigen::Matrix<double, 9, 9> cov =
        mc.sigma_ut * mc.sigma_ut * mc.correlation_time * es.eigenvectors() *
        es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
    for (int a = 0; a < 3; ++a) mc.hard_iron_sd_ut[a] = std::sqrt(cov(6 + a, 6 + a));
    const int sidx[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) mc.soft_iron_sd(i, j) = std::sqrt(cov(sidx[i][j], sidx[i][j]));
  }

  // Bias correction by a parametric bootstrap (header): readings on the fitted ellipsoid plus
  // isotropic noise of the residuals' size, refitted; the mean shift is the fit's bias.
  if (bias_replicates > 0 && mc.hard_iron_sd_ut.maxCoeff() < 1e8) {
    std::vector<Vec3d> fitted(raw.size());
    double gain2 = 0.0;
    for (std::size_t i = 0; i < raw.size(); ++i) {
      const Vec3d n = (mc.soft_iron * (raw[i] - mc.hard_iron_ut)).normalized();
      fitted[i] = mc.hard_iron_ut + Sinv * (field * n);
      gain2 += (mc.soft_iron * n).squaredNorm();
    }
    const double sigma_raw = mc.sigma_ut / std::sqrt(gain2 / static_cast<double>(raw.size()));
    std::mt19937_64 rng(0x6d616762);  // fixed seed: the same data give the same model
    std::normal_distribution<double> g(0.0, sigma_raw);
    double ms[6] = {0, 0, 0, 0, 0, 0};
    Vec3d mh = Vec3d::Zero();
    std::vector<Vec3d> data(raw.size());
    for (int b = 0; b < bias_replicates; ++b) {
      for (std::size_t i = 0; i < raw.size(); ++i)
        data[i] = fitted[i] + Vec3d(g(rng), g(rng), g(rng));
      double sb[6], hb[3];
      std::copy(s, s + 6, sb);
      std::copy(h, h + 3, hb);
      refine(data, sb, hb);
      for (int k = 0; k < 6; ++k) ms[k] += sb[k] / bias_replicates;
      mh += Vec3d(hb[0], hb[1], hb[2]) / bias_replicates;
    }
    mc.hard_iron_bias_ut = mh - mc.hard_iron_ut;
    for (int k = 0; k < 6; ++k) s[k] -= ms[k] - s[k];
    for (int a = 0; a < 3; ++a) h[a] -= mc.hard_iron_bias_ut[a];
    mc.soft_iron << s[0], s[1], s[2], s[1], s[3], s[4], s[2], s[4], s[5];
    mc.hard_iron_ut = Vec3d(h[0], h[1], h[2]);
    // The correction's own noise: the replicates' mean has 1/B of the fit's variance.
    const double f = std::sqrt(1.0 + 1.0 / bias_replicates);
    mc.hard_iron_sd_ut *= f;
    mc.soft_iron_sd *= f;
    double ss2 = 0.0;
    for (const Vec3d& m : raw) {
      const double r = (mc.soft_iron * (m - mc.hard_iron_ut)).norm() - field;
      ss2 += r * r;
    }
    mc.residual_rms_ut = std::sqrt(ss2 / raw.size());
  }
  return mc;
}

// ---- Attitude-aided magnetometer calibration ----------------------------------------------------

namespace {

/// G(ω) = [I | W(ω)], W(ω) vec(E) = E ω (vec row-major).
StrapdownJacobian forcing(const Vec3d& w) {
  StrapdownJacobian G = StrapdownJacobian::Zero();
  G.leftCols<3>().setIdentity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) G(i, 3 + 3 * i + j) = w[j];
  return G;
}

/// Mean up direction (accelerometer) over [begin, end) in the IMU axes at index `at`, each sample
/// turned by the strapdown (a "rest" may still turn slowly, up to the rest threshold).
Vec3d mean_up(const CalibRecording& rec, SensorId s, std::size_t begin, std::size_t end,
              const std::vector<Mat3d>& R, std::size_t first, std::size_t at) {
  Vec3d a = Vec3d::Zero();
  for (std::size_t n = begin; n < end; ++n)
    a += R[at - first].transpose() * (R[n - first] * rec.sensors[s].acc_m_s2[n]);
  return a.norm() > 0 ? Vec3d(a.normalized()) : Vec3d(Vec3d::UnitX());
}

std::string vec_str(const Vec3d& v, int prec = 2) {
  // Appended piece by piece: "[" + std::string&& trips GCC 12's -Wrestrict false positive.
  std::string s = "[";
  s += fmt(v.x(), prec);
  s += ", ";
  s += fmt(v.y(), prec);
  s += ", ";
  s += fmt(v.z(), prec);
  s += "]";
  return s;
}

}  // namespace

void collect_mag_pieces(const CalibRecording& rec, SensorId s, const DataOptions& data,
                        std::size_t stride, std::vector<MagPiece>& pieces,
                        std::vector<MagAttitudeSample>& samples) {
  if (!rec.has_sensor(s) || rec.sensors[s].mag_ut.size() != rec.size || rec.size < 2) return;
  // Rests: the labelled flat poses and rests, and the detected rests (which need every sensor
  // quiet, so may miss one), merged where they overlap.
  std::vector<PhaseSpan> spans = detect_rest(rec, data);
  for (const char* label : {"flat", "rest"})
    for (const PhaseSpan& p : rec.spans(label)) spans.push_back(p);
  std::sort(spans.begin(), spans.end(),
            [](const PhaseSpan& a, const PhaseSpan& b) { return a.begin < b.begin; });
  std::vector<PhaseSpan> rests;
  for (PhaseSpan p : spans) {
    p.end = std::min(p.end, rec.size);
    if (p.end <= p.begin + 1) continue;
    if (!rests.empty() && p.begin <= rests.back().end)
      rests.back().end = std::max(rests.back().end, p.end);
    else
      rests.push_back(p);
  }
  stride = std::max<std::size_t>(1, stride);
  const std::vector<Vec3d>& w = rec.sensors[s].gyr_rad_s;
  const double dt = rec.dt_s;
  for (std::size_t i = 0; i < rests.size(); ++i) {
    const PhaseSpan& rest = rests[i];
    const std::size_t a = rest.end - 1;  // anchor: the rest's last sample
    const std::size_t first = i == 0 ? 0 : rest.begin;
    const bool has_next = i + 1 < rests.size();
    const std::size_t mag_end = has_next ? rests[i + 1].begin : rec.size;
    const std::size_t int_end = has_next ? rests[i + 1].end : rec.size;
    // Orientation Δ and its sensitivity K on [first, int_end).
    std::vector<Mat3d> R(int_end - first, Mat3d::Identity());
    std::vector<StrapdownJacobian> K(int_end - first, StrapdownJacobian::Zero());
    const std::vector<Quatd> fwd = strapdown(rec, s, a, a, int_end);
    for (std::size_t n = a; n < int_end; ++n) R[n - first] = fwd[n - a].toRotationMatrix();
    if (a > first) {
      const std::vector<Quatd> bwd = strapdown(rec, s, a, first, a);
      for (std::size_t n = first; n < a; ++n) R[n - first] = bwd[n - first].toRotationMatrix();
    }
    for (std::size_t n = a; n + 1 < int_end; ++n) {
      const Mat3d dR = R[n - first].transpose() * R[n + 1 - first];
      K[n + 1 - first] =
          dR.transpose() * (K[n - first] + 0.5 * dt * forcing(w[n])) + 0.5 * dt * forcing(w[n + 1]);
    }
    for (std::size_t n = a; n > first; --n) {
      const Mat3d dR = R[n - first].transpose() * R[n - 1 - first];
      K[n - 1 - first] =
          dR.transpose() * (K[n - first] - 0.5 * dt * forcing(w[n])) - 0.5 * dt * forcing(w[n - 1]);
    }
    MagPiece piece;
    piece.up = mean_up(rec, s, rest.begin, rest.end, R, first, a);
    piece.duration_s = (mag_end - first) * dt;
    for (std::size_t n = rest.begin; n < rest.end; ++n)
      piece.rest_acc_m_s2 += R[n - first] * rec.sensors[s].acc_m_s2[n];
    piece.rest_acc_m_s2 /= static_cast<double>(rest.end - rest.begin);
    const std::size_t index = pieces.size();
    pieces.push_back(piece);
    for (std::size_t n = first; n < mag_end; n += stride) {
      const Vec3d& m = rec.sensors[s].mag_ut[n];
      if (!m.allFinite()) continue;
      MagAttitudeSample smp;
      smp.R_anchor_imu = R[n - first];
      smp.K = K[n - first];
      smp.raw_ut = m;
      smp.acc_m_s2 = rec.sensors[s].acc_m_s2[n];
      smp.piece = index;
      smp.t_s = n * dt;
      samples.push_back(smp);
    }
  }
}

namespace {

struct PieceFrame {
  Vec3d u, e1, e2;
};

PieceFrame piece_frame(const Vec3d& up) {
  PieceFrame f;
  f.u = up.normalized();
  Vec3d a = Vec3d::Zero();
  int k = 0;
  f.u.cwiseAbs().minCoeff(&k);
  a[k] = 1.0;
  f.e1 = (a - a.dot(f.u) * f.u).normalized();
  f.e2 = f.u.cross(f.e1);
  return f;
}

/// Parameters of the attitude-aided problem.
struct AttitudeParams {
  double s[6] = {1, 0, 0, 1, 0, 1};
  double h[3] = {0, 0, 0};
  double f[2] = {0, 0};
  std::vector<double> psi;
  std::vector<std::array<double, 3>> db;
  double e[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  double ba[3] = {0, 0, 0};
};

}  // namespace

std::optional<AttitudeMagCalibration> fit_magnetometer_attitude(
    const std::vector<MagPiece>& pieces, const std::vector<MagAttitudeSample>& samples,
    const AttitudeMagOptions& opt) {
  // Pieces in use: long enough and with samples.
  std::vector<int> count(pieces.size(), 0);
  for (const MagAttitudeSample& m : samples) ++count[m.piece];
  std::vector<int> used(pieces.size(), -1);
  int K = 0;
  for (std::size_t k = 0; k < pieces.size(); ++k)
    if (count[k] >= 10 && pieces[k].duration_s >= opt.min_piece_s) used[k] = K++;
  std::vector<const MagAttitudeSample*> data;
  for (const MagAttitudeSample& m : samples)
    if (used[m.piece] >= 0) data.push_back(&m);
  if (K == 0 || data.size() < 30) return std::nullopt;
  std::vector<PieceFrame> frame(K);
  std::vector<const MagPiece*> piece(K);
  for (std::size_t k = 0; k < pieces.size(); ++k)
    if (used[k] >= 0) {
      frame[used[k]] = piece_frame(pieces[k].up);
      piece[used[k]] = &pieces[k];
    }

  // Start: S = I and a free field per piece, linear in (h, m0_k): Δ h + m0_k = Δ m.
  AttitudeParams p;
  p.psi.assign(K, 0.0);
  p.db.assign(K, {0.0, 0.0, 0.0});
  {
    const int n = 3 + 3 * K;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
    for (const MagAttitudeSample* m : data) {
      Eigen::Matrix<double, 3, Eigen::Dynamic> row = Eigen::MatrixXd::Zero(3, n);
      row.leftCols<3>() = m->R_anchor_imu;
      row.block<3, 3>(0, 3 + 3 * used[m->piece]).setIdentity();
      A += row.transpose() * row;
      b += row.transpose() * (m->R_anchor_imu * m->raw_ut);
    }
    const double ridge = std::pow(opt.sigma_ut / opt.hard_iron_prior_ut, 2);
    for (int i = 0; i < 3; ++i) A(i, i) += ridge;
    const Eigen::VectorXd x = A.ldlt().solve(b);
    double bh = 0.0, bv = 0.0;
    for (int k = 0; k < K; ++k) {
      const Vec3d m0 = x.segment<3>(3 + 3 * k);
      bv += m0.dot(frame[k].u);
      bh += (m0 - m0.dot(frame[k].u) * frame[k].u).norm();
      p.psi[k] = std::atan2(m0.dot(frame[k].e2), m0.dot(frame[k].e1));
    }
    for (int i = 0; i < 3; ++i) p.h[i] = x[i];
    p.f[0] = bh / K;
    p.f[1] = bv / K;
  }

  // Accelerometer windows: consecutive samples of one piece over acc_window_s.
  struct AccWindow {
    int piece = 0;
    std::vector<Mat3d> R;
    std::vector<StrapdownJacobian> K;
    std::vector<Vec3d> a;
  };
  std::vector<AccWindow> windows;
  {
    double t_start = 0.0;
    for (const MagAttitudeSample* m : data) {
      const int k = used[m->piece];
      if (windows.empty() || windows.back().piece != k || m->t_s - t_start >= opt.acc_window_s) {
        windows.push_back(AccWindow{k, {}, {}, {}});
        t_start = m->t_s;
      }
      windows.back().R.push_back(m->R_anchor_imu);
      windows.back().K.push_back(m->K);
      windows.back().a.push_back(m->acc_m_s2);
    }
  }

  auto build = [&](ceres::Problem& problem, double sigma, double sigma_a,
                   const std::vector<const MagAttitudeSample*>& use, bool robust) {
    for (const MagAttitudeSample* m : use) {
      const int k = used[m->piece];
      problem.AddResidualBlock(
          MagAttitudeCost::Create(*m, frame[k].u, frame[k].e1, frame[k].e2, sigma),
          robust ? new ceres::CauchyLoss(opt.robust_scale_sigma) : nullptr, p.s, p.h, p.f,
          &p.psi[k], p.db[k].data(), p.e);
    }
    if (opt.use_accelerometer) {
      for (const AccWindow& w : windows)
        problem.AddResidualBlock(
            AccAttitudeCost::Create(w.R, w.K, w.a, piece[w.piece]->rest_acc_m_s2, sigma_a),
            robust ? new ceres::CauchyLoss(opt.robust_scale_sigma) : nullptr, p.db[w.piece].data(),
            p.e, p.ba);
      problem.AddResidualBlock(
          BlockPrior<3>::Create(Vec3d::Zero(), Vec3d::Constant(opt.acc_bias_prior_m_s2)), nullptr,
          p.ba);
    }
    for (int k = 0; k < K; ++k) {
      problem.AddResidualBlock(
          BlockPrior<3>::Create(Vec3d::Zero(), Vec3d::Constant(opt.gyr_bias_prior_rad_s)), nullptr,
          p.db[k].data());
    }
    Eigen::Matrix<double, 6, 1> s0;
    s0 << 1, 0, 0, 1, 0, 1;
    problem.AddResidualBlock(
        BlockPrior<6>::Create(s0, Eigen::Matrix<double, 6, 1>::Constant(opt.soft_iron_prior)),
        nullptr, p.s);
    // The data fix S and m0 only up to a common factor (r is linear in both): without a tie the
    // fit shrinks both (S at 0.2-0.4 on simulated hands, the prior outweighed by the samples).
    // trace S = 3 holds the scale where the prior puts it; the magnitude convention is set below.
    problem.AddResidualBlock(SoftIronTraceCost::Create(kSoftIronTraceSigma), nullptr, p.s);
    problem.AddResidualBlock(
        BlockPrior<3>::Create(Vec3d::Zero(), Vec3d::Constant(opt.hard_iron_prior_ut)), nullptr,
        p.h);
    problem.AddResidualBlock(
        BlockPrior<9>::Create(Eigen::Matrix<double, 9, 1>::Zero(),
                              Eigen::Matrix<double, 9, 1>::Constant(opt.gyr_scale_prior)),
        nullptr, p.e);
    if (!opt.fit_gyr_scale) problem.SetParameterBlockConstant(p.e);
  };
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 100;
  so.logging_type = ceres::SILENT;

  // Residuals (unwhitened) at the current parameters.
  auto residuals = [&]() {
    std::vector<Vec3d> r;
    r.reserve(data.size());
    for (const MagAttitudeSample* m : data) {
      const int k = used[m->piece];
      MagAttitudeCost c(*m, frame[k].u, frame[k].e1, frame[k].e2, 1.0);
      Vec3d v;
      c(p.s, p.h, p.f, &p.psi[k], p.db[k].data(), p.e, v.data());
      r.push_back(v);
    }
    return r;
  };

  auto acc_residuals = [&]() {
    std::vector<Vec3d> r;
    r.reserve(windows.size());
    for (const AccWindow& w : windows) {
      AccAttitudeCost c(w.R, w.K, w.a, piece[w.piece]->rest_acc_m_s2, 1.0);
      Vec3d v;
      c(p.db[w.piece].data(), p.e, p.ba, v.data());
      r.push_back(v);
    }
    return r;
  };
  // The sd of a residual series from its spread (1.4826 MAD), inflated by √τ for its
  // correlation in time (τ by batch means of 20 samples).
  auto spread_sd = [&](const std::vector<Vec3d>& r, std::size_t batch) {
    std::vector<double> all;
    for (const Vec3d& v : r)
      for (int i = 0; i < 3; ++i) all.push_back(std::abs(v[i]));
    const double spread = std::max(1e-3, 1.4826 * median(all));
    double tau = 1.0;
    for (int i = 0; i < 3; ++i) {
      std::vector<double> x;
      for (const Vec3d& v : r) x.push_back(std::clamp(v[i], -3 * spread, 3 * spread));
      tau = std::max(tau, correlation_time(x, batch));
    }
    return spread * std::sqrt(tau);
  };

  // Pass 1 at the nominal sds, pass 2 at the sds of pass 1's residuals.
  double sigma = opt.sigma_ut, sigma_a = opt.acc_sigma_m_s2;
  for (int pass = 0; pass < 2; ++pass) {
    ceres::Problem problem;
    build(problem, sigma, sigma_a, data, true);
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (pass == 0) {
      sigma = spread_sd(residuals(), 20);
      if (opt.use_accelerometer) sigma_a = std::max(0.01, spread_sd(acc_residuals(), 1));
    }
  }

  // Magnitude convention of the ellipsoid fit (fit_magnetometer): the corrected field's mean
  // magnitude equals the mean raw deviation |m - h|, so the hand's corrected field and the
  // fingertips' agree in magnitude for the estimator's magnetometer-pair gates.
  {
    Mat3d S;
    S << p.s[0], p.s[1], p.s[2], p.s[1], p.s[3], p.s[4], p.s[2], p.s[4], p.s[5];
    const Vec3d h(p.h[0], p.h[1], p.h[2]);
    double raw = 0.0, corrected = 0.0;
    for (const MagAttitudeSample* m : data) {
      raw += (m->raw_ut - h).norm();
      corrected += (S * (m->raw_ut - h)).norm();
    }
    if (corrected > 0.0) {
      const double k = raw / corrected;
      for (double& v : p.s) v *= k;
      p.f[0] *= k;
      p.f[1] *= k;
    }
  }

  AttitudeMagCalibration out;
  out.soft_iron << p.s[0], p.s[1], p.s[2], p.s[1], p.s[3], p.s[4], p.s[2], p.s[4], p.s[5];
  out.hard_iron_ut = Vec3d(p.h[0], p.h[1], p.h[2]);
  out.field_horizontal_ut = p.f[0];
  out.field_vertical_ut = p.f[1];
  out.sigma_ut = sigma;
  out.acc_sigma_m_s2 = opt.use_accelerometer ? sigma_a : 0.0;
  out.acc_bias_m_s2 = Vec3d(p.ba[0], p.ba[1], p.ba[2]);
  out.pieces = static_cast<std::size_t>(K);
  out.samples = data.size();
  {
    const std::vector<Vec3d> r = residuals();
    double ss = 0.0;
    for (const Vec3d& v : r) ss += v.squaredNorm();
    out.residual_rms_ut = std::sqrt(ss / (3.0 * r.size()));
  }
  for (const MagAttitudeSample* m : data)
    out.rotation_deg =
        std::max(out.rotation_deg, Eigen::AngleAxisd(m->R_anchor_imu).angle() * 180.0 / M_PI);

  // Information: Gauss-Newton JᵀJ of every residual and prior, the sample residuals' Jacobians
  // taken at the fitted (noise-free) readings m̂ = h + S⁻¹ Exp(Kθ) Δᵀ m0 — at the measured ones
  // the noise itself would look like excitation of S — over the inliers (residual < 3 σ).
  std::vector<MagAttitudeSample> clean;
  {
    const std::vector<Vec3d> r = residuals();
    const Mat3d Sinv = out.soft_iron.inverse();
    Eigen::Matrix<double, 12, 1> th;
    for (std::size_t i = 0; i < data.size(); ++i) {
      if (r[i].norm() > opt.robust_scale_sigma * sigma) continue;
      const MagAttitudeSample& m = *data[i];
      const int k = used[m.piece];
      for (int j = 0; j < 3; ++j) th[j] = p.db[k][j];
      for (int j = 0; j < 9; ++j) th[3 + j] = p.e[j];
      const Vec3d m0 =
          p.f[0] * (std::cos(p.psi[k]) * frame[k].e1 + std::sin(p.psi[k]) * frame[k].e2) +
          p.f[1] * frame[k].u;
      const Vec3d a = m.K * th, v = m.R_anchor_imu.transpose() * m0;
      Vec3d w;
      ceres::AngleAxisRotatePoint(a.data(), v.data(), w.data());
      MagAttitudeSample c = m;
      c.raw_ut = out.hard_iron_ut + Sinv * w;
      clean.push_back(c);
    }
  }
  std::vector<const MagAttitudeSample*> clean_ptr;
  for (const MagAttitudeSample& c : clean) clean_ptr.push_back(&c);
  ceres::Problem problem;
  build(problem, sigma, sigma_a, clean_ptr, false);
  std::vector<double*> wanted = {p.s, p.h, p.f};
  for (int k = 0; k < K; ++k) wanted.push_back(&p.psi[k]);
  for (int k = 0; k < K; ++k) wanted.push_back(p.db[k].data());
  if (opt.fit_gyr_scale) wanted.push_back(p.e);
  if (opt.use_accelerometer) wanted.push_back(p.ba);
  // A piece whose samples were all dropped as outliers above has no residual, so its blocks are
  // not in the problem (Ceres aborts on an unknown block): the information covers the others.
  // s and h come first, so the hard iron's rows stay at 6-8.
  std::vector<double*> blocks;
  for (double* b : wanted)
    if (problem.HasParameterBlock(b)) blocks.push_back(b);
  if (blocks.size() < 2 || blocks[0] != p.s || blocks[1] != p.h) return out;
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  ceres::CRSMatrix crs;
  problem.Evaluate(eo, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(crs.num_cols, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row)
    for (int a = crs.rows[row]; a < crs.rows[row + 1]; ++a)
      for (int b = crs.rows[row]; b < crs.rows[row + 1]; ++b)
        info(crs.cols[a], crs.cols[b]) += crs.values[a] * crs.values[b];
  const Eigen::MatrixXd cov =
      info.ldlt().solve(Eigen::MatrixXd::Identity(info.rows(), info.cols()));
  const Mat3d Ch_model = cov.block<3, 3>(6, 6);
  for (int i = 0; i < 3; ++i)
    out.hard_iron_model_sd_ut[i] = std::sqrt(std::max(0.0, Ch_model(i, i)));
  Mat3d Ch = Ch_model;
  if (opt.use_accelerometer && opt.own_acceleration_covariance) {
    // The hand's own acceleration in the windows (see AttitudeMagCalibration): per window the
    // mean square of d_i = |a_i - b_a| - g less the accelerometer's white noise (half the mean
    // square of successive differences), as an error of the window's mean that does not average
    // down over the window, propagated with the windows' rows of the information.
    const int n_mag = 3 * static_cast<int>(clean.size());
    const Vec3d ba(p.ba[0], p.ba[1], p.ba[2]);
    Eigen::MatrixXd own = Eigen::MatrixXd::Zero(info.rows(), info.cols());
    double q_sum = 0.0;
    for (std::size_t w = 0; w < windows.size(); ++w) {
      const double g0 = (piece[windows[w].piece]->rest_acc_m_s2 - ba).norm();
      const std::vector<Vec3d>& acc = windows[w].a;
      double ms = 0.0, diff = 0.0, prev = 0.0;
      for (std::size_t i = 0; i < acc.size(); ++i) {
        const double d = (acc[i] - ba).norm() - g0;
        ms += d * d;
        if (i > 0) diff += (d - prev) * (d - prev);
        prev = d;
      }
      ms /= static_cast<double>(acc.size());
      const double noise = acc.size() > 1 ? 0.5 * diff / static_cast<double>(acc.size() - 1) : 0.0;
      const double q = std::max(0.0, ms - noise);
      q_sum += q;
      // The window's whitened rows (3 × parameters) from the information's Jacobian.
      Eigen::MatrixXd Jw = Eigen::MatrixXd::Zero(3, info.cols());
      for (int j = 0; j < 3; ++j) {
        const int row = n_mag + 3 * static_cast<int>(w) + j;
        for (int a = crs.rows[row]; a < crs.rows[row + 1]; ++a) Jw(j, crs.cols[a]) = crs.values[a];
      }
      own += (q / (sigma_a * sigma_a)) * Jw.transpose() * Jw;
    }
    out.own_acc_rms_m_s2 = windows.empty() ? 0.0 : std::sqrt(q_sum / windows.size());
    Ch = Ch_model + (cov * own * cov).block<3, 3>(6, 6);
  }
  const Eigen::Matrix<double, 6, 6> Cs = cov.block<6, 6>(0, 6 - 6);
  for (int i = 0; i < 3; ++i) out.hard_iron_sd_ut[i] = std::sqrt(std::max(0.0, Ch(i, i)));
  Eigen::SelfAdjointEigenSolver<Mat3d> esh(Ch_model);
  out.hard_iron_min_information = 1.0 / std::max(1e-300, esh.eigenvalues()[2]);
  out.hard_iron_worst_direction = esh.eigenvectors().col(2);
  const int sidx[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      out.soft_iron_sd(i, j) = std::sqrt(std::max(0.0, Cs(sidx[i][j], sidx[i][j])));
  {
    // Shape of S: the complement of its scale direction (1, 0, 0, 1, 0, 1)/√3.
    Eigen::Matrix<double, 6, 1> nrm;
    nrm << 1, 0, 0, 1, 0, 1;
    nrm.normalize();
    const Eigen::Matrix<double, 6, 6> P =
        Eigen::Matrix<double, 6, 6>::Identity() - nrm * nrm.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> esP(P);
    const Eigen::Matrix<double, 6, 5> Q = esP.eigenvectors().rightCols<5>();  // eigenvalue 1
    const Eigen::Matrix<double, 5, 5> Cshape = Q.transpose() * Cs * Q;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 5, 5>> esS(Cshape);
    out.soft_iron_shape_ratio =
        std::sqrt(std::max(0.0, esS.eigenvalues()[4])) / opt.soft_iron_prior;
  }

  // Verdicts, with the reason in words.
  const double worst_sd = std::sqrt(1.0 / std::max(1e-300, out.hard_iron_min_information));
  const std::string how = "attitude-aided fit (strapdown from " + std::to_string(K) +
                          " rest(s), largest turn " + fmt(out.rotation_deg, 3) + " deg, " +
                          std::to_string(out.samples) + " samples, residual sd " +
                          fmt(out.sigma_ut, 2) + " uT)";
  if (worst_sd <= opt.identified_sd_ut) {
    out.hard_iron_verdict = Verdict::kIdentified;
    out.hard_iron_reason = how + ": hard-iron sd " + vec_str(out.hard_iron_sd_ut) +
                           " uT (model alone " + vec_str(out.hard_iron_model_sd_ut) +
                           ", own acceleration rms " + fmt(out.own_acc_rms_m_s2, 2) + " m/s^2)";
  } else if (worst_sd <= opt.weak_sd_ut) {
    out.hard_iron_verdict = Verdict::kWeak;
    out.hard_iron_reason = how + ": hard iron weakly determined along " +
                           vec_str(out.hard_iron_worst_direction) + " (sd " + fmt(worst_sd, 2) +
                           " uT)";
  } else {
    out.hard_iron_verdict = Verdict::kNotExcited;
    out.hard_iron_reason = how +
                           ": the sensor did not turn about enough axes; hard iron not "
                           "identified along " +
                           vec_str(out.hard_iron_worst_direction) + " (sd " + fmt(worst_sd, 2) +
                           " uT)";
  }
  const std::string prior = "prior toward I (sd " + fmt(opt.soft_iron_prior, 2) + " per entry)";
  if (out.soft_iron_shape_ratio <= opt.weak_ratio) {
    out.soft_iron_verdict = Verdict::kIdentified;
    out.soft_iron_reason = how + ": soft-iron shape identified (posterior/prior sd " +
                           fmt(out.soft_iron_shape_ratio, 2) + "); its scale from the " + prior;
  } else if (out.soft_iron_shape_ratio <= opt.not_excited_ratio) {
    out.soft_iron_verdict = Verdict::kWeak;
    out.soft_iron_reason = how + ": soft-iron shape weakly determined (posterior/prior sd " +
                           fmt(out.soft_iron_shape_ratio, 2) + "), pulled to the " + prior;
  } else {
    out.soft_iron_verdict = Verdict::kNotExcited;
    out.soft_iron_reason = how + ": the turns do not determine the soft iron (posterior/prior sd " +
                           fmt(out.soft_iron_shape_ratio, 2) + "): S is the " + prior;
  }
  return out;
}

std::optional<AttitudeMagCalibration> fit_magnetometer_attitude(
    const std::vector<CalibRecording>& recs, SensorId s, const DataOptions& data,
    const AttitudeMagOptions& options) {
  std::size_t total = 0;
  for (const CalibRecording& r : recs)
    if (r.has_sensor(s)) total += r.sensors[s].mag_ut.size();
  if (total == 0) return std::nullopt;
  const std::size_t stride = std::max<std::size_t>(
      1, (total + options.max_samples - 1) / std::max<std::size_t>(1, options.max_samples));
  std::vector<MagPiece> pieces;
  std::vector<MagAttitudeSample> samples;
  for (const CalibRecording& r : recs) collect_mag_pieces(r, s, data, stride, pieces, samples);
  return fit_magnetometer_attitude(pieces, samples, options);
}

std::vector<std::pair<double, double>> allan_deviation(const std::vector<double>& x, double dt,
                                                       const std::vector<std::size_t>& cluster) {
  // Overlapping Allan variance from the integral θ_k = Σ x dt:
  //   σ²(τ) = Σ_k (θ_{k+2m} - 2 θ_{k+m} + θ_k)² / (2 τ² (N - 2m)),  τ = m dt.
  std::vector<double> theta(x.size() + 1, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) theta[i + 1] = theta[i] + x[i] * dt;
  const std::size_t N = theta.size();
  std::vector<std::pair<double, double>> out;
  for (std::size_t m : cluster) {
    if (m == 0 || 2 * m >= N) continue;
    const double tau = m * dt;
    double ss = 0.0;
    for (std::size_t k = 0; k + 2 * m < N; ++k) {
      const double d = theta[k + 2 * m] - 2 * theta[k + m] + theta[k];
      ss += d * d;
    }
    out.emplace_back(tau, std::sqrt(ss / (2.0 * tau * tau * static_cast<double>(N - 2 * m))));
  }
  return out;
}

AllanFit fit_allan(const std::vector<double>& x, double dt) {
  std::vector<std::size_t> cluster;
  for (double m = 1; m < x.size() / 9.0; m *= 1.25) {
    const std::size_t c = static_cast<std::size_t>(m);
    if (cluster.empty() || c != cluster.back()) cluster.push_back(c);
  }
  const auto ad = allan_deviation(x, dt, cluster);
  AllanFit fit;
  if (ad.size() < 3) return fit;
  // Weighted least squares on σ² (relative errors), non-negative by trying every subset of the
  // three terms and keeping the best feasible one.
  double best = 1e300;
  for (int mask = 1; mask < 8; ++mask) {
    std::vector<int> cols;
    for (int c = 0; c < 3; ++c)
      if (mask & (1 << c)) cols.push_back(c);
    Eigen::MatrixXd A(ad.size(), cols.size());
    Eigen::VectorXd y(ad.size());
    for (std::size_t i = 0; i < ad.size(); ++i) {
      const double tau = ad[i].first, s2 = ad[i].second * ad[i].second;
      const double basis[3] = {1.0 / tau, 1.0, tau / 3.0};
      for (std::size_t c = 0; c < cols.size(); ++c) A(i, c) = basis[cols[c]] / s2;
      y[i] = 1.0;
    }
    const Eigen::VectorXd coef = A.colPivHouseholderQr().solve(y);
    if ((coef.array() < 0).any()) continue;
    const double cost = (A * coef - y).squaredNorm();
    if (cost < best) {
      best = cost;
      double c3[3] = {0, 0, 0};
      for (std::size_t c = 0; c < cols.size(); ++c) c3[cols[c]] = coef[c];
      fit.noise_density = std::sqrt(c3[0]);
      fit.random_walk = std::sqrt(c3[2]);
    }
  }
  return fit;
}

// ---- Gyroscope bias and its standard deviation -------------------------------------------------

namespace {

/// A = Σ_n Σ_m w_n w_m min(t_n, t_m) over indices [begin, end) (t_n = n dt), by prefix sums:
/// Σ_m w_m min(t_n, t_m) = Σ_{m≤n} w_m t_m + t_n Σ_{m>n} w_m.
double walk_form(const std::vector<double>& w, std::size_t begin, std::size_t end, double dt) {
  double total = 0.0;
  for (std::size_t n = begin; n < end; ++n) total += w[n];
  double below_wt = 0.0, below_w = 0.0, A = 0.0;
  for (std::size_t n = begin; n < end; ++n) {
    if (w[n] == 0.0) continue;
    const double t = static_cast<double>(n) * dt;
    below_wt += w[n] * t;
    below_w += w[n];
    A += w[n] * (below_wt + t * (total - below_w));
  }
  return A;
}

/// The 95 % quantile of χ²(d) / d (Wilson-Hilferty): a scatter ratio above it is significant.
double chi2_95_ratio(double d) {
  const double c = 2.0 / (9.0 * d);
  return std::pow(1.0 - c + 1.645 * std::sqrt(c), 3);
}

/// The variance factor for a scatter ratio with d degrees of freedom: the ratio where it is
/// significant (95 %), else 1 (max(1, ratio) always would inflate a correct sd by 14 % on
/// average with 3 degrees of freedom).
double inflation_for(double ratio, double d) {
  return d > 0.0 && ratio > chi2_95_ratio(d) ? ratio : 1.0;
}

}  // namespace

std::optional<GyrBiasEstimate> gyr_bias_estimate(const CalibRecording& rec, SensorId s, double K) {
  if (!rec.has_sensor(s) || !rec.gyr_bias_rad_s[s]) return std::nullopt;
  const std::size_t N = std::min(rec.size, rec.sensors[s].gyr_rad_s.size());
  // Multiplicities as make_recording() sums them (overlapping spans count twice).
  std::vector<double> w(N, 0.0);
  for (const PhaseSpan& p : rec.phases) {
    if (p.label != "rest" && p.label != "flat") continue;
    for (std::size_t n = p.begin; n < std::min(p.end, N); ++n) w[n] += 1.0;
  }
  const double count = std::accumulate(w.begin(), w.end(), 0.0);
  if (count <= 0.0) return std::nullopt;
  for (double& v : w) v /= count;
  const double dt = rec.dt_s, T = static_cast<double>(rec.size) * dt;
  const Vec3d b0 = *rec.gyr_bias_rad_s[s];
  auto x = [&](std::size_t n) -> Vec3d { return rec.sensors[s].gyr_rad_s[n] + b0; };

  // Rests: contiguous runs of rest samples.
  struct Rest {
    std::size_t begin, end;
    double W = 0.0, sw2 = 0.0, A = 0.0;
    Vec3d mean = Vec3d::Zero();
  };
  std::vector<Rest> rests;
  for (std::size_t n = 0; n < N;) {
    if (w[n] == 0.0) {
      ++n;
      continue;
    }
    Rest r{n, n};
    while (r.end < N && w[r.end] > 0.0) ++r.end;
    n = r.end;
    rests.push_back(r);
  }
  // Pooled white-noise variance and correlation time per axis (batches of 20 samples).
  constexpr std::size_t kBatch = 20;
  Vec3d ss = Vec3d::Zero(), vb = Vec3d::Zero();
  double dof = 0.0, bdof = 0.0, rest_samples = 0.0;
  Vec3d bhat = Vec3d::Zero();
  double sw2 = 0.0;
  for (Rest& r : rests) {
    const std::size_t len = r.end - r.begin;
    rest_samples += static_cast<double>(len);
    Vec3d mu = Vec3d::Zero();
    for (std::size_t n = r.begin; n < r.end; ++n) {
      mu += x(n);
      r.W += w[n];
      r.mean += w[n] * x(n);
      r.sw2 += w[n] * w[n];
    }
    mu /= static_cast<double>(len);
    bhat += r.mean;
    sw2 += r.sw2;
    r.mean /= r.W;
    r.A = walk_form(w, r.begin, r.end, dt) / (r.W * r.W);
    for (std::size_t n = r.begin; n < r.end; ++n) ss += (x(n) - mu).cwiseAbs2();
    dof += static_cast<double>(len) - 1.0;
    const std::size_t nb = len / kBatch;
    if (nb >= 2) {
      std::vector<Vec3d> bm(nb, Vec3d::Zero());
      Vec3d mb = Vec3d::Zero();
      for (std::size_t b = 0; b < nb; ++b) {
        for (std::size_t i = 0; i < kBatch; ++i) bm[b] += x(r.begin + b * kBatch + i);
        bm[b] /= static_cast<double>(kBatch);
        mb += bm[b];
      }
      mb /= static_cast<double>(nb);
      for (const Vec3d& v : bm) vb += (v - mb).cwiseAbs2();
      bdof += static_cast<double>(nb) - 1.0;
    }
  }
  Vec3d white_var = Vec3d::Zero();  // σ² τ per axis
  for (int a = 0; a < 3; ++a) {
    const double var = dof > 0.0 ? ss[a] / dof : 0.0;
    const double tau =
        bdof >= 4.0 && var > 0.0 ? std::max(1.0, kBatch * (vb[a] / bdof) / var) : 1.0;
    white_var[a] = var * tau;
  }
  const double A = walk_form(w, 0, N, dt);
  double lin = 0.0;  // Σ w_n (t_n - t_n² / 2T)
  for (std::size_t n = 0; n < N; ++n)
    if (w[n] > 0.0) {
      const double t = static_cast<double>(n) * dt;
      lin += w[n] * (t - t * t / (2.0 * T));
    }
  const double Q = std::max(0.0, A - 2.0 * lin + 0.5 * T);

  GyrBiasEstimate out;
  out.bias_rad_s = bhat;
  out.rests = static_cast<int>(rests.size());
  out.recordings = 1;
  out.rest_s = rest_samples * dt;
  out.white_sd_rad_s = (white_var * sw2).cwiseSqrt();
  out.walk_sd_rad_s = Vec3d::Constant(K * std::sqrt(Q));
  if (rests.size() >= 2) {
    double obs = 0.0, pred = 0.0;
    for (int a = 0; a < 3; ++a) {
      for (const Rest& r : rests) {
        obs += r.W * std::pow(r.mean[a] - bhat[a], 2);
        pred += r.W * (white_var[a] * r.sw2 / (r.W * r.W) + K * K * r.A);
      }
      pred -= white_var[a] * sw2 + K * K * A;
    }
    if (pred > 0.0) out.spread_ratio = obs / pred;
    out.inflation = inflation_for(out.spread_ratio, 3.0 * (static_cast<double>(rests.size()) - 1));
  }
  const Vec3d var = out.white_sd_rad_s.cwiseAbs2() + out.walk_sd_rad_s.cwiseAbs2();
  out.sd_rad_s = (out.inflation * var).cwiseSqrt();
  return out;
}

std::optional<GyrBiasEstimate> gyr_bias_estimate(const std::vector<CalibRecording>& recs,
                                                 SensorId s, double K) {
  std::vector<GyrBiasEstimate> e;
  for (const CalibRecording& r : recs)
    if (auto g = gyr_bias_estimate(r, s, K)) e.push_back(*g);
  if (e.empty()) return std::nullopt;
  if (e.size() == 1) return e.front();
  const double R = static_cast<double>(e.size());
  GyrBiasEstimate out;
  out.recordings = static_cast<int>(e.size());
  Vec3d V = Vec3d::Zero(), white = Vec3d::Zero(), walk = Vec3d::Zero();
  for (const GyrBiasEstimate& g : e) {
    out.bias_rad_s += g.bias_rad_s / R;
    V += g.sd_rad_s.cwiseAbs2();
    white += g.white_sd_rad_s.cwiseAbs2();
    walk += g.walk_sd_rad_s.cwiseAbs2();
    out.rests += g.rests;
    out.rest_s += g.rest_s;
  }
  V /= R * R;
  out.white_sd_rad_s = white.cwiseSqrt() / R;
  out.walk_sd_rad_s = walk.cwiseSqrt() / R;
  // The recordings' spread against what their variances predict.
  double obs = 0.0, pred = 0.0;
  for (const GyrBiasEstimate& g : e)
    for (int a = 0; a < 3; ++a) {
      obs += std::pow(g.bias_rad_s[a] - out.bias_rad_s[a], 2);
      pred += g.sd_rad_s[a] * g.sd_rad_s[a] * (1.0 - 2.0 / R) + V[a];
    }
  if (pred > 0.0) out.spread_ratio = obs / pred;
  const double f = inflation_for(out.spread_ratio, 3.0 * (R - 1.0));
  out.sd_rad_s = (f * V).cwiseSqrt();
  const Vec3d base = out.white_sd_rad_s.cwiseAbs2() + out.walk_sd_rad_s.cwiseAbs2();
  out.inflation = base.sum() > 0.0 ? out.sd_rad_s.cwiseAbs2().sum() / base.sum() : 1.0;
  return out;
}

namespace {

/// Allan fit of each axis of a channel (more than 1000 samples), appended to N and K.
void allan_per_axis(const RawChannel& ch, std::vector<double>& N, std::vector<double>& K) {
  if (ch.v.size() <= 1000) return;
  const double dt = median_step(ch.t_s);
  std::vector<double> x;
  x.reserve(ch.v.size());
  for (int a = 0; a < 3; ++a) {
    x.clear();
    for (const Vec3d& v : ch.v) x.push_back(v[a]);
    const AllanFit f = fit_allan(x, dt);
    N.push_back(f.noise_density);
    K.push_back(f.random_walk);
  }
}

}  // namespace

void add_intrinsics(const std::vector<CalibRecording>& recs, const FitOptions& options,
                    HandModel& model) {
  // Below this coverage the ellipsoid's centre is poorly determined along the missing directions
  // (the simulated hand, 0.03-0.04, gave hard irons 70-80 µT off; fingertips, 0.08-0.17, within
  // 0.4 µT; docs/calibration.md): the attitude-aided fit instead.
  constexpr double kMarginalCoverage = 0.06;
  FitReport* report = model.fit ? &*model.fit : nullptr;
  auto verdict = [&](const std::string& path, Verdict v, const std::string& why) {
    if (report) report->verdicts.push_back({path, v, why});
  };
  // Noise: Allan variance of the static recordings (median over sensors and axes).
  std::vector<double> gN, gK, aN, aK;
  for (const CalibRecording& r : recs) {
    if (r.meta.protocol != "static") continue;
    const std::size_t before = gN.size() + aN.size();
    std::size_t most = 0;
    for (SensorId s = 0; s < kNumSensors; ++s) {
      allan_per_axis(r.raw[s].gyr, gN, gK);
      allan_per_axis(r.raw[s].acc, aN, aK);
      most = std::max({most, r.raw[s].gyr.v.size(), r.raw[s].acc.v.size()});
    }
    if (gN.size() + aN.size() == before)
      io::warn(r.name + ": a 'static' recording too short for the Allan variance (" +
               std::to_string(most) +
               " samples per channel at most, expected more than 1000; SPEC §7's static is "
               "minutes long): it gives no noise densities");
  }
  std::optional<ImuNoise> noise;
  if (!gN.empty() && !aN.empty()) {
    noise = ImuNoise{};
    noise->gyroscope_noise_density = median(gN);
    noise->gyroscope_random_walk = median(gK);
    noise->accelerometer_noise_density = median(aN);
    noise->accelerometer_random_walk = median(aK);
  }
  // The gyroscope bias's random walk: the static recording's, else the typical figure.
  const double gyr_walk = noise ? noise->gyroscope_random_walk : kDefaultGyrRandomWalk;
  const std::string walk_source =
      noise ? "the static recording's Allan fit" : "typical MEMS figure, no static recording";
  for (SensorId s = 0; s < kNumSensors; ++s) {
    bool present = false;
    for (const CalibRecording& r : recs) present = present || r.has_sensor(s);
    if (!present) continue;
    const std::string base = "intrinsics." + sensor_name(s);
    // Gyroscope bias: the mean over the rest phases (the estimate that the fit removed), the
    // plain mean over the recordings that have one, with its sd (gyr_bias_estimate).
    if (const auto gb = gyr_bias_estimate(recs, s, gyr_walk)) {
      model.intrinsics[s].gyr_bias_rad_s = gb->bias_rad_s;
      if (model.uncertainty) model.uncertainty->intrinsics[s].gyr_bias_rad_s = gb->sd_rad_s;
      verdict(base + ".gyr_bias_rad_s", Verdict::kIdentified,
              "mean over " + std::to_string(gb->rests) + " rest(s) (" + fmt(gb->rest_s, 3) +
                  " s) of " + std::to_string(gb->recordings) + " recording(s): sd " +
                  vec_str(gb->sd_rad_s * 1e3, 3) + " mrad/s (white noise " +
                  vec_str(gb->white_sd_rad_s * 1e3, 3) + ", bias random walk " + fmt(gyr_walk, 2) +
                  " rad/s^2/sqrt(Hz) (" + walk_source + ") " + vec_str(gb->walk_sd_rad_s * 1e3, 3) +
                  ", spread between rests " + fmt(gb->spread_ratio, 2) +
                  " of the expected, variance x" + fmt(gb->inflation, 3) + ")");
    } else {
      verdict(base + ".gyr_bias_rad_s", Verdict::kNotExcited,
              "no rest phase of 0.5 s: gyroscope bias not identified");
    }
    // Magnetometer.
    std::vector<Vec3d> mag;
    for (const CalibRecording& r : recs) {
      const RawChannel& ch = r.raw[s].mag;
      const std::size_t stride = std::max<std::size_t>(1, ch.v.size() / 4000);
      for (std::size_t i = 0; i < ch.v.size(); i += stride) mag.push_back(ch.v[i]);
    }
    if (!mag.empty()) {
      const auto mc = fit_magnetometer(mag);
      if (mc && mc->coverage >= kMarginalCoverage) {
        model.intrinsics[s].mag_hard_iron_ut = mc->hard_iron_ut;
        model.intrinsics[s].mag_soft_iron = mc->soft_iron;
        const std::string how = "ellipsoid fit: residual " + fmt(mc->residual_rms_ut) + " uT (sd " +
                                fmt(mc->sigma_ut, 2) + " uT, correlation time " +
                                fmt(mc->correlation_time, 2) + "), coverage " +
                                fmt(mc->coverage, 2);
        if (mc->hard_iron_sd_ut.maxCoeff() < 1e8) {
          if (model.uncertainty)
            model.uncertainty->intrinsics[s].mag_hard_iron_ut = mc->hard_iron_sd_ut;
          verdict(base + ".mag_hard_iron_ut", Verdict::kIdentified,
                  how + ": hard-iron sd " + vec_str(mc->hard_iron_sd_ut, 2) +
                      " uT (bootstrap bias " + vec_str(mc->hard_iron_bias_ut, 2) +
                      " uT removed); soft-iron sd up to " + fmt(mc->soft_iron_sd.maxCoeff(), 2) +
                      " per entry (not in the uncertainty block)");
        } else {
          verdict(base + ".mag_hard_iron_ut", Verdict::kWeak,
                  how + ": no sd (the ellipsoid fit's information is singular)");
        }
        verdict(base + ".mag_soft_iron", Verdict::kIdentified, how);
      } else {
        // Directions not covering the sphere (or only marginally): the attitude-aided fit, which
        // needs turns about two axes, not a sphere of directions.
        const auto am = fit_magnetometer_attitude(recs, s, options.data);
        if (am && am->hard_iron_verdict != Verdict::kNotExcited) {
          model.intrinsics[s].mag_hard_iron_ut = am->hard_iron_ut;
          model.intrinsics[s].mag_soft_iron = am->soft_iron;
          // Its sd in the uncertainty block where the fit wrote one (not the paper method's).
          if (model.uncertainty)
            model.uncertainty->intrinsics[s].mag_hard_iron_ut = am->hard_iron_sd_ut;
          verdict(base + ".mag_hard_iron_ut", am->hard_iron_verdict, am->hard_iron_reason);
          verdict(base + ".mag_soft_iron", am->soft_iron_verdict, am->soft_iron_reason);
        } else {
          verdict(base + ".mag_soft_iron", Verdict::kNotExcited,
                  "the sensor did not turn through enough directions for an ellipsoid fit (" +
                      (mc ? "coverage " + fmt(mc->coverage, 2) : std::string("no ellipsoid")) +
                      "), " +
                      (am ? am->hard_iron_reason
                          : std::string("and no rest to integrate the gyroscope from")) +
                      ": magnetometer hard and soft iron not identified");
        }
      }
    }
  }
  if (noise) {
    model.imu_noise = noise;
    verdict("imu_noise", Verdict::kIdentified, "Allan variance of the static recording");
  } else {
    verdict("imu_noise", Verdict::kNotExcited,
            "no 'static' recording given: noise densities and random walks not identified");
  }
}

}  // namespace handkin::calib
