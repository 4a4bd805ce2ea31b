// Ceres residuals of the functional calibration. Each is a templated functor (automatic
// differentiation with ceres::Jet) with a static Create() and its formula here; every residual is
// whitened (divided by its standard deviation), so that the solver's cost is a sum of squares of
// unit-variance terms and ceres::Covariance gives standard deviations in the parameters' units.
//
// Notation: p is the parent segment of a joint (the hand for an MCP / CMC), c its child; ω_i and
// a_i are the gyroscope (rad/s) and accelerometer (m/s²) readings of IMU i at one instant, in
// IMU i's axes; ω̇_i the angular acceleration (rad/s²). Parameters are in the IMUs' own axes:
//   x_i   (unit 3-vector, SphereManifold)  IMU i's "up" in the flat calibration pose (segment x)
//   j_p, j_c (unit 3-vectors, SphereManifold)  the joint's flexion axis in the parent's and the
//         child's IMU axes (one physical axis; the sign is carried by the initial value)
//   c_p, c_c (3-vectors, mm)  the joint centre in the parent's and the child's IMU axes
//   L, B  (mm)  hand length and hand breadth of the anthropometric regression
#pragma once

#include <ceres/ceres.h>

#include <cmath>

#include "handkin/model/rotation.h"

namespace handkin::calib {

/// Segment axes in IMU coordinates from the flat-pose up direction x and the flexion axis j
/// (SPEC §2): z = (j - (j·x) x) / |...|, y = z × x. Returns R_imu_seg = [x y z] (columns).
template <typename T>
Mat3<T> segment_axes_in_imu(const Vec3<T>& x_in, const Vec3<T>& j) {
  const Vec3<T> x = x_in.normalized();
  const Vec3<T> z = (j - j.dot(x) * x).normalized();
  const Vec3<T> y = z.cross(x);
  Mat3<T> R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return R;
}

/// Hand frame axes in hand-IMU coordinates (SPEC §2): x from the flat pose, y toward the middle
/// MCP centre c (made perpendicular to x), z = x × y. Returns R_imu_H = [x y z].
template <typename T>
Mat3<T> hand_axes_in_imu(const Vec3<T>& x_in, const Vec3<T>& c) {
  const Vec3<T> x = x_in.normalized();
  const Vec3<T> y = (c - c.dot(x) * x).normalized();
  Mat3<T> R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = x.cross(y);
  return R;
}

/// sqrt(|v|² + eps²): a norm that is differentiable at 0.
template <typename T>
T smooth_norm(const Vec3<T>& v, double eps) {
  using std::sqrt;
  return sqrt(v.squaredNorm() + T(eps * eps));
}

/* Flat pose: the mean specific force ā_i over the flat phase, less the IMU's accelerometer bias
 * b_i (m/s², a parameter: AccBiasPrior), points along the segment's x:
 *
 *   r = (x_i - (ā_i - b_i) / |ā_i - b_i|) / σ          (3 residuals; σ in rad)
 *
 * σ is the direction's own spread (noise, a table that is not quite flat); without the bias the
 * flat pose alone cannot tell a tilted IMU from a biased one (0.1 m/s² across x is 0.6°): the
 * lever arm (LeverArmCost) at many orientations separates them.
 */
struct FlatUpCost {
  FlatUpCost(const Vec3d& mean_acc_m_s2, double sigma_rad) : a_(mean_acc_m_s2), s_(sigma_rad) {}
  template <typename T>
  bool operator()(const T* x, const T* b, T* r) const {
    const Eigen::Map<const Vec3<T>> bb(b);
    const Vec3<T> u = (a_.cast<T>() - bb).normalized();
    for (int i = 0; i < 3; ++i) r[i] = (x[i] - u[i]) / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(const Vec3d& mean_acc_m_s2, double sigma_rad) {
    return new ceres::AutoDiffCostFunction<FlatUpCost, 3, 3, 3>(
        new FlatUpCost(mean_acc_m_s2, sigma_rad));
  }
  Vec3d a_;
  double s_;
};

/* Population prior of one IMU's accelerometer bias b (m/s², IMU axes; corrected specific force
 * a - b), σ per axis:
 *
 *   r = b / σ          (3 residuals)
 */
struct AccBiasPrior {
  explicit AccBiasPrior(double sigma_m_s2) : s_(sigma_m_s2) {}
  template <typename T>
  bool operator()(const T* b, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = b[i] / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(double sigma_m_s2) {
    return new ceres::AutoDiffCostFunction<AccBiasPrior, 3, 3>(new AccBiasPrior(sigma_m_s2));
  }
  double s_;
};

/* Hinge (Seel, Schauer & Raisch 2012, eq. 1): the child's angular velocity differs from the
 * parent's only along the joint axis, ω_c = R_c_p ω_p + θ̇ j_c, so the component perpendicular to
 * the axis has the same length seen from either IMU, without knowing their orientations:
 *
 *   r = ( |ω_p × j_p|_ε - |ω_c × j_c|_ε ) / σ          |v|_ε = sqrt(|v|² + ε²)
 *
 * σ (rad/s) covers gyroscope noise and soft-tissue motion; ε (rad/s) keeps the norm smooth where
 * an IMU rotates about the axis alone. For a 2-DoF joint (MCP, CMC) this holds while it moves
 * without abduction (the `flex` phase).
 */
struct HingeGyroCost {
  HingeGyroCost(const Vec3d& w_p, const Vec3d& w_c, double sigma_rad_s, double eps_rad_s = 1e-3)
      : w_p_(w_p), w_c_(w_c), s_(sigma_rad_s), eps_(eps_rad_s) {}
  template <typename T>
  bool operator()(const T* j_p, const T* j_c, T* r) const {
    const Eigen::Map<const Vec3<T>> jp(j_p), jc(j_c);
    const Vec3<T> up = w_p_.cast<T>().cross(jp);
    const Vec3<T> uc = w_c_.cast<T>().cross(jc);
    r[0] = (smooth_norm(up, eps_) - smooth_norm(uc, eps_)) / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(const Vec3d& w_p, const Vec3d& w_c, double sigma_rad_s,
                                     double eps_rad_s = 1e-3) {
    return new ceres::AutoDiffCostFunction<HingeGyroCost, 1, 3, 3>(
        new HingeGyroCost(w_p, w_c, sigma_rad_s, eps_rad_s));
  }
  Vec3d w_p_, w_c_;
  double s_, eps_;
};

/// Orthonormal frame [x̂, n, x̂ × n] with n = (x̂ × j)/|x̂ × j|: fixed by an up direction x and an
/// axis j (TRIAD). Two IMUs that see the same x and the same j have R_a_b = T_a T_bᵀ.
template <typename T>
Mat3<T> triad(const Vec3<T>& x_in, const Vec3<T>& j) {
  const Vec3<T> x = x_in.normalized();
  const Vec3<T> n = x.cross(j).normalized();
  Mat3<T> M;
  M.col(0) = x;
  M.col(1) = n;
  M.col(2) = x.cross(n);
  return M;
}

/* Flexion with coupled pronation (SPEC §2 angles with pro = c · flex): a joint that flexes by φ
 * about its axis f and pronates by c φ about the child's y, R = Rot(f, φ) Ry(c φ), turns (in the
 * child's axes) about
 *   g(φ) = Ry(-c φ) f + c y,     y = z × x, z = f ⊥ x          (g(0) = f + c y)
 * A fixed hinge fit would take g for the flexion axis and tilt z about x by c; c shows as the
 * drift of g with φ. Returns g(φ) in the child IMU's axes (f = j_c, x = x_c there).
 *
 * Soft tissue (optional e, rad/rad): an IMU that turns on its segment by t φ (t in its axes, per
 * radian of this joint's flexion; the parent's, t_p, counts with a minus sign) adds to the
 * relative rate, to first order in t and φ, φ̇ (d - φ d × z) with d = t_c - t_p (child axes).
 * By components in the segment's axes: d_z only scales φ̇ (the residual u × ĝ does not see it);
 * d_y is exactly the coupling's signature (constant d_y y, drift -φ d_y x): inseparable from c,
 * and harmless for z since c absorbs it; d_x gives a constant d_x x, a tilt toward the up that
 * z = f ⊥ x and triad() ignore, and a drift of the axis's azimuth about x, +φ d_x y, which a
 * fixed axis averages into a rotation of z about x. e models d_x: the child turning by e φ
 * about its x as well, R = Rot(f, φ) Ry(c φ) Rx(e φ), turns about
 *   g(φ) = Rx(-e φ) (Ry(-c φ) f + c y) + e x          (exact for that R; e = 0: as above)
 * The flat-pose quantities (R0, the elevation) take e = 0: the tissue has not moved there.
 */
template <typename T>
Vec3<T> coupled_axis(const Vec3<T>& x_c, const Vec3<T>& j_c, const T& c, double phi, const T& e) {
  using std::cos;
  using std::sin;
  const Mat3<T> R = segment_axes_in_imu<T>(x_c, j_c);
  const Vec3<T> x = R.col(0);
  const Vec3<T> y = R.col(1);
  const Vec3<T> f = j_c.normalized();
  const T th = -c * T(phi);
  const Vec3<T> g = f * cos(th) + y.cross(f) * sin(th) + y * (y.dot(f)) * (T(1) - cos(th)) + c * y;
  const T te = -e * T(phi);
  return g * cos(te) + x.cross(g) * sin(te) + x * (x.dot(g)) * (T(1) - cos(te)) + e * x;
}

template <typename T>
Vec3<T> coupled_axis(const Vec3<T>& x_c, const Vec3<T>& j_c, const T& c, double phi) {
  return coupled_axis<T>(x_c, j_c, c, phi, T(0));
}

/* Hinge on the relative angular velocity. In the flat pose both IMUs see the same up (x_p, x_c)
 * and the joint axis (j_p, j_c) is one physical axis, so their relative orientation there is
 *   R0 = R_imup_imuc(flat) = T(x_p, j_p) T(x_c, g(0))ᵀ           (triad(), exact for a hinge).
 * Strapdown of both gyroscopes from that flat pose gives each IMU's rotation since then, Δ_p(t),
 * Δ_c(t) (R_G_imu(t) = R_G_imu(flat) Δ(t)), hence R_imup_imuc(t) = Δ_pᵀ R0 Δ_c and the joint's
 * relative angular velocity in the child's axes, which for a hinge lies along j_c:
 *
 *   u = ω_c - Δ_cᵀ R0ᵀ v_p,   v_p = Δ_p ω_p (parent rate in its flat-pose axes),
 *   r = (u × ĝ(φ)) / σ          (3 residuals, 2 independent; σ in rad/s)
 * with ĝ(φ) the axis of coupled_axis() at the sample's flexion φ (rad, from the strapdown; c the
 * joint's pronation per flexion and e the soft tissue's azimuth drift, parameters) and R0 built
 * with g(0), the axis in the flat pose (e does not enter it: the tissue has not moved there).
 *
 * Unlike HingeGyroCost this does not degenerate when parent and child turn about nearly the same
 * axis (a finger flexing MCP and PIP together), and it fixes j_p's azimuth about x_p (the joint
 * neutral) even when the parent hardly turns. j_p's elevation from x_p does not enter
 * (HingeElevationCost ties it to j_c's).
 */
struct RelativeHingeCost {
  RelativeHingeCost(const Vec3d& w_c, const Vec3d& v_p, const Mat3d& D_c, double phi_rad,
                    double sigma_rad_s)
      : w_c_(w_c), v_p_(v_p), D_c_(D_c), phi_(phi_rad), s_(sigma_rad_s) {}
  /// e: the soft tissue's azimuth drift per flexion (coupled_axis(); 0 and held constant where
  /// not fitted).
  template <typename T>
  bool operator()(const T* x_p, const T* x_c, const T* j_p, const T* j_c, const T* c, const T* e,
                  T* r) const {
    const Eigen::Map<const Vec3<T>> xp(x_p), xc(x_c), jp(j_p), jc(j_c);
    const Vec3<T> g0 = coupled_axis<T>(xc, jc, c[0], 0.0);
    const Mat3<T> R0 = triad<T>(xp, jp) * triad<T>(xc, g0).transpose();
    const Vec3<T> u =
        w_c_.cast<T>() - D_c_.cast<T>().transpose() * (R0.transpose() * v_p_.cast<T>());
    const Vec3<T> g = coupled_axis<T>(xc, jc, c[0], phi_, e[0]).normalized();
    const Vec3<T> err = u.cross(g);
    for (int i = 0; i < 3; ++i) r[i] = err[i] / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(const Vec3d& w_c, const Vec3d& v_p, const Mat3d& D_c,
                                     double phi_rad, double sigma_rad_s) {
    return new ceres::AutoDiffCostFunction<RelativeHingeCost, 3, 3, 3, 3, 3, 1, 1>(
        new RelativeHingeCost(w_c, v_p, D_c, phi_rad, sigma_rad_s));
  }
  Vec3d w_c_, v_p_;
  Mat3d D_c_;
  double phi_, s_;
};

/* RelativeHingeCost with e = 0 and no e block (x_p, x_c, j_p, j_c, c): where the tissue drift is
 * not fitted (FitOptions::tissue_drift_sigma = 0, the default) e would be a constant block, which
 * still widens every Jet by one derivative (14 → 13). Same residual, same Jacobians.
 */
struct RelativeHingeNoDriftCost {
  RelativeHingeNoDriftCost(const Vec3d& w_c, const Vec3d& v_p, const Mat3d& D_c, double phi_rad,
                           double sigma_rad_s)
      : cost_(w_c, v_p, D_c, phi_rad, sigma_rad_s) {}
  template <typename T>
  bool operator()(const T* x_p, const T* x_c, const T* j_p, const T* j_c, const T* c, T* r) const {
    const T e(0.0);
    return cost_(x_p, x_c, j_p, j_c, c, &e, r);
  }
  static ceres::CostFunction* Create(const Vec3d& w_c, const Vec3d& v_p, const Mat3d& D_c,
                                     double phi_rad, double sigma_rad_s) {
    return new ceres::AutoDiffCostFunction<RelativeHingeNoDriftCost, 3, 3, 3, 3, 3, 1>(
        new RelativeHingeNoDriftCost(w_c, v_p, D_c, phi_rad, sigma_rad_s));
  }
  RelativeHingeCost cost_;
};

/* RelativeHingeNoDriftCost with the soft tissue's neighbour terms. The child IMU turns on its
 * segment with the next joint's flexion too, by exp(τ_n φ_next), and the parent IMU with the
 * previous joint's, by exp(τ_p φ_prev) (each in its own axes). The IMUs' relative rate u (from
 * their strapdown, exact whatever the tissue) then gains φ̇_next τ_n and, from the parent,
 * -Δ_cᵀ R0ᵀ Δ_p φ̇_prev τ_p, and the joint's axis in the child IMU turns by exp(-τ_n φ_next):
 *
 *   u' = (ω_c - φ̇_next τ_n) - Δ_cᵀ R0ᵀ (v_p - φ̇_prev Δ_p τ_p)
 *   ĝ' = ĝ(φ) - φ_next τ_n × ĝ(φ)            (first order in τ)
 *   r  = (u' × ĝ') / σ
 *
 * with φ_next, φ̇_next, φ̇_prev the neighbouring joints' flexion and rates at the sample
 * (RelativeSample; from their strapdown, fixed). While the joints flex in a fixed ratio no fixed
 * axis of this joint can take those terms up (the tilt ρ τ of the apparent axis) and the τ trade
 * against the axes; the ratios the flex phase varies separate them (docs/calibration.md, "Soft
 * tissue"). Blocks: x_p, x_c, j_p, j_c, c, τ_n, τ_p (constant zero blocks where a neighbour is
 * absent).
 */
struct RelativeHingeNextTissueFunctor {
  RelativeHingeNextTissueFunctor(const Vec3d& w_c, const Vec3d& v_p, const Mat3d& D_c,
                                 double phi_rad, double phi_next_rad, double rate_next,
                                 double sigma_rad_s)
      : w_c_(w_c),
        v_p_(v_p),
        D_c_(D_c),
        phi_(phi_rad),
        phi_n_(phi_next_rad),
        rn_(rate_next),
        s_(sigma_rad_s) {}
  template <typename T>
  bool operator()(const T* x_p, const T* x_c, const T* j_p, const T* j_c, const T* c, const T* t_n,
                  T* r) const {
    const Eigen::Map<const Vec3<T>> xp(x_p), xc(x_c), jp(j_p), jc(j_c), tn(t_n);
    const Vec3<T> g0 = coupled_axis<T>(xc, jc, c[0], 0.0);
    const Mat3<T> R0 = triad<T>(xp, jp) * triad<T>(xc, g0).transpose();
    const Vec3<T> u = w_c_.cast<T>() - T(rn_) * tn -
                      D_c_.cast<T>().transpose() * (R0.transpose() * v_p_.cast<T>());
    const Vec3<T> g = coupled_axis<T>(xc, jc, c[0], phi_, T(0)).normalized();
    const Vec3<T> g_eff = g - T(phi_n_) * tn.cross(g);
    const Vec3<T> err = u.cross(g_eff);
    for (int i = 0; i < 3; ++i) r[i] = err[i] / T(s_);
    return true;
  }
  Vec3d w_c_, v_p_;  ///< v_p_ less the parent's term (set by RelativeHingeTissueCost)
  Mat3d D_c_;
  double phi_, phi_n_, rn_, s_;
};

class RelativeHingeTissueCost final : public ceres::SizedCostFunction<3, 3, 3, 3, 3, 1, 3, 3> {
 public:
  RelativeHingeTissueCost(const Vec3d& w_c, const Vec3d& v_p, const Mat3d& D_p, const Mat3d& D_c,
                          double phi_rad, double phi_next_rad, double rate_next, double rate_prev,
                          double sigma_rad_s)
      : v_p_(v_p),
        D_p_(D_p),
        D_c_(D_c),
        phi_(phi_rad),
        phi_n_(phi_next_rad),
        rp_(rate_prev),
        s_(sigma_rad_s),
        functor_(new RelativeHingeNextTissueFunctor(w_c, v_p, D_c, phi_rad, phi_next_rad, rate_next,
                                                    sigma_rad_s)),
        inner_(functor_) {}
  /// τ_p enters only the parent's rate: the inner cost (automatic derivatives over the other
  /// blocks, 16 coordinates) is evaluated at v_p - φ̇_prev Δ_p τ_p, and τ_p's Jacobian is
  /// written out, with r = -[ĝ']× u' / σ:  ∂r/∂τ_p = -φ̇_prev [ĝ']× Δ_cᵀ R0ᵀ Δ_p / σ. (Less than
  /// the cost per evaluation of differentiating all 19.) Evaluate sets the inner cost's rate,
  /// so one object must not be evaluated from two threads at once (Ceres evaluates each
  /// residual block from one thread).
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Vec3d> tp(parameters[6]);
    functor_->v_p_ = v_p_ - rp_ * (D_p_ * tp);
    if (!inner_.Evaluate(parameters, residuals, jacobians)) return false;
    if (jacobians == nullptr || jacobians[6] == nullptr) return true;
    const Eigen::Map<const Vec3d> xp(parameters[0]), xc(parameters[1]), jp(parameters[2]),
        jc(parameters[3]), tn(parameters[5]);
    const double c = parameters[4][0];
    const Vec3d g = coupled_axis<double>(xc, jc, c, phi_).normalized();
    const Vec3d g_eff = g - phi_n_ * tn.cross(g);
    const Vec3d g0 = coupled_axis<double>(xc, jc, c, 0.0);
    const Mat3d R0 = triad<double>(xp, jp) * triad<double>(xc, g0).transpose();
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J_p(jacobians[6]);
    J_p = (-rp_ / s_) * skew<double>(g_eff) * D_c_.transpose() * R0.transpose() * D_p_;
    return true;
  }
  static ceres::CostFunction* Create(const Vec3d& w_c, const Vec3d& v_p, const Mat3d& D_p,
                                     const Mat3d& D_c, double phi_rad, double phi_next_rad,
                                     double rate_next, double rate_prev, double sigma_rad_s) {
    return new RelativeHingeTissueCost(w_c, v_p, D_p, D_c, phi_rad, phi_next_rad, rate_next,
                                       rate_prev, sigma_rad_s);
  }

 private:
  Vec3d v_p_;
  Mat3d D_p_, D_c_;
  double phi_, phi_n_, rp_, s_;
  RelativeHingeNextTissueFunctor* functor_;  ///< owned by inner_
  ceres::AutoDiffCostFunction<RelativeHingeNextTissueFunctor, 3, 3, 3, 3, 3, 1, 3> inner_;
};

/* Prior of a joint's pronation per flexion c (rad/rad; coupled_axis()): r = c / σ. Also the
 * prior of the tissue drift e (same form). */
struct CouplingPrior {
  explicit CouplingPrior(double sigma) : s_(sigma) {}
  template <typename T>
  bool operator()(const T* c, T* r) const {
    r[0] = c[0] / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(double sigma) {
    return new ceres::AutoDiffCostFunction<CouplingPrior, 1, 1>(new CouplingPrior(sigma));
  }
  double s_;
};

/* Two-axis (universal) root joint, MCP / CMC, wherever it moves (abduction included): the
 * flexion axis is fixed in the parent, the abduction axis a_c in the child, so the angle between
 * them never changes. With the relative orientation R_imup_imuc(t) = Δ_pᵀ R0 Δ_c of
 * RelativeHingeCost (strapdown from the flat pose, R0 from x_p, x_c, j_p, j_c):
 *
 *   r = ( ĵ_p · (Δ_pᵀ R0 Δ_c â_c) - ĵ_p · (R0 â_c) ) / σ          (dimensionless)
 *
 * Where the hand turns a lot (the `free` phase) this fixes R0's rotation about the common up,
 * i.e. the root joint's axis in the hand IMU, which the flex phase's small hand sway leaves weak.
 */
struct UniversalJointCost {
  UniversalJointCost(const Mat3d& D_p, const Mat3d& D_c, double sigma)
      : D_p_(D_p), D_c_(D_c), s_(sigma) {}
  template <typename T>
  bool operator()(const T* x_p, const T* x_c, const T* j_p, const T* j_c, const T* c, const T* a_c,
                  T* r) const {
    const Eigen::Map<const Vec3<T>> xp(x_p), xc(x_c), jp(j_p), jc(j_c), ac(a_c);
    const Vec3<T> g0 = coupled_axis<T>(xc, jc, c[0], 0.0);
    const Mat3<T> R0 = triad<T>(xp, jp) * triad<T>(xc, g0).transpose();
    const Vec3<T> a = ac.normalized(), j = jp.normalized();
    const Vec3<T> a_now = D_p_.cast<T>().transpose() * (R0 * (D_c_.cast<T>() * a));
    r[0] = (j.dot(a_now) - j.dot(R0 * a)) / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(const Mat3d& D_p, const Mat3d& D_c, double sigma) {
    return new ceres::AutoDiffCostFunction<UniversalJointCost, 1, 3, 3, 3, 3, 1, 3>(
        new UniversalJointCost(D_p, D_c, sigma));
  }
  Mat3d D_p_, D_c_;
  double s_;
};

/* One physical axis makes the same angle with the common up in both IMUs:
 *
 *   r = ( x̂_p · ĵ_p - x̂_c · ĝ(0) ) / σ          (g(0) of coupled_axis())
 */
struct HingeElevationCost {
  explicit HingeElevationCost(double sigma) : s_(sigma) {}
  template <typename T>
  bool operator()(const T* x_p, const T* x_c, const T* j_p, const T* j_c, const T* c, T* r) const {
    const Eigen::Map<const Vec3<T>> xp(x_p), xc(x_c), jp(j_p), jc(j_c);
    const Vec3<T> g0 = coupled_axis<T>(xc, jc, c[0], 0.0);
    r[0] = (xp.normalized().dot(jp.normalized()) - xc.normalized().dot(g0.normalized())) / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(double sigma) {
    return new ceres::AutoDiffCostFunction<HingeElevationCost, 1, 3, 3, 3, 3, 1>(
        new HingeElevationCost(sigma));
  }
  double s_;
};

/* Rotating lever arm (Seel, Schauer & Raisch 2012, eq. 3; Crabolu et al. 2017): the joint centre
 * is one point of both segments, so its acceleration computed from either IMU must agree. From
 * IMU i with the centre at c_i (in IMU i's axes, relative to its origin) and the accelerometer
 * bias b_i (m/s², IMU axes) that specific force is
 *   a_i - b_i + Γ_i c_i,    Γ_i = [ω_i]×² + [ω̇_i]×   (centripetal and tangential terms),
 * and, the orientations being unknown, its norms are compared:
 *
 *   r = ( |a_p - b_p + Γ_p c_p| - |a_c - b_c + Γ_c c_c| ) / σ     (c in mm, converted to m; σ in
 * m/s²)
 *
 * Each norm changes by ê·b with a bias, ê the direction of that specific force in the IMU: as the
 * segments turn against gravity and against each other, ê sweeps the IMU's axes and the biases
 * become observable (for a hinge, all but a common component along the axes).
 * For a hinge the centre may slide along the axis: AxisOffsetPrior removes that null space.
 */
struct LeverArmCost {
  LeverArmCost(const Vec3d& a_p, const Mat3d& G_p, const Vec3d& a_c, const Mat3d& G_c,
               double sigma_m_s2)
      : a_p_(a_p), a_c_(a_c), G_p_(G_p), G_c_(G_c), s_(sigma_m_s2) {}
  template <typename T>
  bool operator()(const T* c_p, const T* c_c, const T* b_p, const T* b_c, T* r) const {
    const Eigen::Map<const Vec3<T>> cp(c_p), cc(c_c), bp(b_p), bc(b_c);
    const Vec3<T> ep = a_p_.cast<T>() - bp + G_p_.cast<T>() * (T(1e-3) * cp);
    const Vec3<T> ec = a_c_.cast<T>() - bc + G_c_.cast<T>() * (T(1e-3) * cc);
    r[0] = (ep.norm() - ec.norm()) / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(const Vec3d& a_p, const Mat3d& G_p, const Vec3d& a_c,
                                     const Mat3d& G_c, double sigma_m_s2) {
    return new ceres::AutoDiffCostFunction<LeverArmCost, 1, 3, 3, 3, 3>(
        new LeverArmCost(a_p, G_p, a_c, G_c, sigma_m_s2));
  }
  /// Γ = [ω]×² + [ω̇]× of one IMU at one instant.
  static Mat3d lever_matrix(const Vec3d& w, const Vec3d& dw) {
    const Mat3d W = skew(w);
    return W * W + skew(dw);
  }
  /// The unwhitened residual (m/s²) for given centres (mm) and biases (m/s²).
  double error(const Vec3d& c_p, const Vec3d& c_c, const Vec3d& b_p, const Vec3d& b_c) const {
    return (a_p_ - b_p + G_p_ * (1e-3 * c_p)).norm() - (a_c_ - b_c + G_c_ * (1e-3 * c_c)).norm();
  }
  Vec3d a_p_, a_c_;
  Mat3d G_p_, G_c_;
  double s_;
};

/// (I + S) a for the symmetric S = [s0 s3 s4; s3 s1 s5; s4 s5 s2].
template <typename T>
Vec3<T> sym_corrected(const T* s, const Vec3<T>& a) {
  return Vec3<T>(a[0] + s[0] * a[0] + s[3] * a[1] + s[4] * a[2],
                 a[1] + s[3] * a[0] + s[1] * a[1] + s[5] * a[2],
                 a[2] + s[4] * a[0] + s[5] * a[1] + s[2] * a[2]);
}

/* LeverArmCost with each accelerometer's scale and misalignment, the symmetric part S of its
 * correction (6 numbers, see sym_corrected): the specific force is (I + S) a - b,
 *
 *   r = ( |(I + S_p) a_p - b_p + Γ_p c_p| - |(I + S_c) a_c - b_c + Γ_c c_c| ) / σ.
 *
 * A chip's response raw = C a + b has C = I + E with E ≈ 1 % scale and 0.5° misalignment; its
 * correction C⁻¹ ≈ I - E. The norms do not see the antisymmetric part of E (a rotation of the
 * accelerometer's axes, |R v| = |v|) to first order, hence only S. Where the IMUs turn against
 * gravity and against each other, (I + S) a sweeps directions that a constant b cannot mimic,
 * and S and b separate (FitOptions::acc_scale_sigma).
 */
struct LeverArmScaledCost {
  LeverArmScaledCost(const Vec3d& a_p, const Mat3d& G_p, const Vec3d& a_c, const Mat3d& G_c,
                     double sigma_m_s2)
      : a_p_(a_p), a_c_(a_c), G_p_(G_p), G_c_(G_c), s_(sigma_m_s2) {}
  template <typename T>
  bool operator()(const T* c_p, const T* c_c, const T* b_p, const T* b_c, const T* s_p,
                  const T* s_c, T* r) const {
    const Eigen::Map<const Vec3<T>> cp(c_p), cc(c_c), bp(b_p), bc(b_c);
    const Vec3<T> ep = sym_corrected<T>(s_p, a_p_.cast<T>()) - bp + G_p_.cast<T>() * (T(1e-3) * cp);
    const Vec3<T> ec = sym_corrected<T>(s_c, a_c_.cast<T>()) - bc + G_c_.cast<T>() * (T(1e-3) * cc);
    r[0] = (ep.norm() - ec.norm()) / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(const Vec3d& a_p, const Mat3d& G_p, const Vec3d& a_c,
                                     const Mat3d& G_c, double sigma_m_s2) {
    return new ceres::AutoDiffCostFunction<LeverArmScaledCost, 1, 3, 3, 3, 3, 6, 6>(
        new LeverArmScaledCost(a_p, G_p, a_c, G_c, sigma_m_s2));
  }
  Vec3d a_p_, a_c_;
  Mat3d G_p_, G_c_;
  double s_;
};

/* Population prior of one accelerometer's S (LeverArmScaledCost): σ_scale on the diagonal (the
 * scale factors), σ_mis off it (half the sum of two cross-axis terms, so the misalignment's sd
 * over √2):
 *
 *   r = [s0 s1 s2] / σ_scale, [s3 s4 s5] / σ_mis          (6 residuals)
 */
struct AccScalePrior {
  AccScalePrior(double scale_sigma, double mis_sigma) : ss_(scale_sigma), sm_(mis_sigma) {}
  template <typename T>
  bool operator()(const T* s, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = s[i] / T(ss_);
    for (int i = 3; i < 6; ++i) r[i] = s[i] / T(sm_);
    return true;
  }
  static ceres::CostFunction* Create(double scale_sigma, double mis_sigma) {
    return new ceres::AutoDiffCostFunction<AccScalePrior, 6, 6>(
        new AccScalePrior(scale_sigma, mis_sigma));
  }
  double ss_, sm_;
};

/* Where along a hinge axis the centre lies is not observable from the hinge's own motion; the
 * glove's boards sit on the dorsal midline of the segment, so the IMU origin is taken to lie in
 * the plane through the joint centre perpendicular to the axis, within σ:
 *
 *   r = (z_c · c_c) / σ,      z_c = the child segment's z in its IMU axes (from x_c, j_c)
 *
 * i.e. the z component of p_seg_imu (= -R_seg_imu c_c) is 0 ± σ mm.
 */
struct AxisOffsetPrior {
  explicit AxisOffsetPrior(double sigma_mm) : s_(sigma_mm) {}
  template <typename T>
  bool operator()(const T* c_c, const T* j_c, const T* x_c, T* r) const {
    const Eigen::Map<const Vec3<T>> cc(c_c), jc(j_c), xc(x_c);
    const Mat3<T> R = segment_axes_in_imu<T>(xc, jc);
    r[0] = R.col(2).dot(cc) / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(double sigma_mm) {
    return new ceres::AutoDiffCostFunction<AxisOffsetPrior, 1, 3, 3, 3>(
        new AxisOffsetPrior(sigma_mm));
  }
  double s_;
};

/* Segment length between its proximal joint centre c_prox and its distal joint centre c_dist,
 * both in the segment's IMU axes (so no rotation is needed), against the regression
 * length = k · L (Buchholz et al. 1992) with its residual spread σ:
 *
 *   r = ( |c_dist - c_prox| - k L ) / σ
 */
struct SegmentLengthPrior {
  SegmentLengthPrior(double coefficient, double sigma_mm) : k_(coefficient), s_(sigma_mm) {}
  template <typename T>
  bool operator()(const T* c_dist, const T* c_prox, const T* L, T* r) const {
    const Eigen::Map<const Vec3<T>> cd(c_dist), cp(c_prox);
    r[0] = ((cd - cp).norm() - T(k_) * L[0]) / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(double coefficient, double sigma_mm) {
    return new ceres::AutoDiffCostFunction<SegmentLengthPrior, 1, 3, 3, 1>(
        new SegmentLengthPrior(coefficient, sigma_mm));
  }
  double k_, s_;
};

/* The next joint centre near the bone's long axis (SPEC §2: next_centre_mm is "close to, but not
 * exactly on, the y axis"). c_dist (the distal joint's centre) and c_prox (the segment's proximal
 * joint centre) are both in the segment's IMU axes; with R_imu_seg from the segment's up
 * direction x_c and flexion axis j_c, next_centre = R_imu_segᵀ (c_dist − c_prox), and
 *
 *   r = ( next_centre_x / σ, next_centre_z / σ )
 *
 * The data leave the distal centre's position along the flexion axes free (a point on the axis
 * of a joint that only flexes is anywhere on that axis, and the proximal joint's axis is nearly
 * parallel to the distal one's); this prior holds it at the population's spread.
 */
struct NextCentreLateralPrior {
  explicit NextCentreLateralPrior(double sigma_mm) : s_(sigma_mm) {}
  template <typename T>
  bool operator()(const T* c_dist, const T* c_prox, const T* j_c, const T* x_c, T* r) const {
    const Eigen::Map<const Vec3<T>> cd(c_dist), cp(c_prox), jc(j_c), xc(x_c);
    const Mat3<T> R_imu_seg = segment_axes_in_imu<T>(xc, jc);
    const Vec3<T> d = cd - cp;
    r[0] = R_imu_seg.col(0).dot(d) / T(s_);
    r[1] = R_imu_seg.col(2).dot(d) / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(double sigma_mm) {
    return new ceres::AutoDiffCostFunction<NextCentreLateralPrior, 2, 3, 3, 3, 3>(
        new NextCentreLateralPrior(sigma_mm));
  }
  double s_;
};

/* Fingertip length (joint centre to tip, a scalar parameter ℓ, mm) against the regression:
 *
 *   r = ( ℓ - k L ) / σ
 */
struct TipLengthPrior {
  TipLengthPrior(double coefficient, double sigma_mm) : k_(coefficient), s_(sigma_mm) {}
  template <typename T>
  bool operator()(const T* tip, const T* L, T* r) const {
    r[0] = (tip[0] - T(k_) * L[0]) / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(double coefficient, double sigma_mm) {
    return new ceres::AutoDiffCostFunction<TipLengthPrior, 1, 1, 1>(
        new TipLengthPrior(coefficient, sigma_mm));
  }
  double k_, s_;
};

/* Root joint centre (MCP; thumb CMC) in H against the regression of root_centre_mm(), which is
 * linear in hand length and breadth: p0 = A L + B_c B. With R_imu_H from the hand's flat-pose up
 * x_H and the middle MCP centre c_m (both in hand-IMU axes):
 *
 *   r = ( R_imu_H^T c_root - (A L + B_c B) ) / σ          (3 residuals, σ per axis, mm)
 */
struct RootCentrePrior {
  RootCentrePrior(const Vec3d& per_length, const Vec3d& per_breadth, const Vec3d& sigma_mm)
      : A_(per_length), B_(per_breadth), s_(sigma_mm) {}
  template <typename T>
  bool operator()(const T* x_H, const T* c_m, const T* c_root, const T* L, const T* B, T* r) const {
    return eval<T>(x_H, c_m, c_root, L, B, r);
  }
  template <typename T>
  bool eval(const T* x_H, const T* c_m, const T* c_root, const T* L, const T* B, T* r) const {
    const Eigen::Map<const Vec3<T>> x(x_H), cm(c_m), cr(c_root);
    const Mat3<T> R_imu_H = hand_axes_in_imu<T>(x, cm);
    const Vec3<T> p_H = R_imu_H.transpose() * cr;
    const Vec3<T> p0 = A_.cast<T>() * L[0] + B_.cast<T>() * B[0];
    for (int i = 0; i < 3; ++i) r[i] = (p_H[i] - p0[i]) / T(s_[i]);
    return true;
  }
  static ceres::CostFunction* Create(const Vec3d& per_length, const Vec3d& per_breadth,
                                     const Vec3d& sigma_mm) {
    return new ceres::AutoDiffCostFunction<RootCentrePrior, 3, 3, 3, 3, 1, 1>(
        new RootCentrePrior(per_length, per_breadth, sigma_mm));
  }
  Vec3d A_, B_, s_;
};

/* The same prior for the middle finger, whose MCP centre also defines H's y (so c_root = c_m and
 * its z in H is 0 by construction):
 *
 *   r = ( R_imu_H^T c_m - (A L + B_c B) ) / σ
 */
struct MiddleRootCentrePrior {
  MiddleRootCentrePrior(const Vec3d& per_length, const Vec3d& per_breadth, const Vec3d& sigma_mm)
      : inner_(per_length, per_breadth, sigma_mm) {}
  template <typename T>
  bool operator()(const T* x_H, const T* c_m, const T* L, const T* B, T* r) const {
    return inner_.eval<T>(x_H, c_m, c_m, L, B, r);
  }
  static ceres::CostFunction* Create(const Vec3d& per_length, const Vec3d& per_breadth,
                                     const Vec3d& sigma_mm) {
    return new ceres::AutoDiffCostFunction<MiddleRootCentrePrior, 3, 3, 3, 1, 1>(
        new MiddleRootCentrePrior(per_length, per_breadth, sigma_mm));
  }
  RootCentrePrior inner_;
};

/* Population prior of the two hand measures (mm):
 *
 *   r = ( (L - L0) / σ_L,  (B - B0) / σ_B )
 */
struct HandDimensionsPrior {
  HandDimensionsPrior(double L0, double sL, double B0, double sB)
      : L0_(L0), sL_(sL), B0_(B0), sB_(sB) {}
  template <typename T>
  bool operator()(const T* L, const T* B, T* r) const {
    r[0] = (L[0] - T(L0_)) / T(sL_);
    r[1] = (B[0] - T(B0_)) / T(sB_);
    return true;
  }
  static ceres::CostFunction* Create(double L0, double sL, double B0, double sB) {
    return new ceres::AutoDiffCostFunction<HandDimensionsPrior, 2, 1, 1>(
        new HandDimensionsPrior(L0, sL, B0, sB));
  }
  double L0_, sL_, B0_, sB_;
};

}  // namespace handkin::calib

namespace handkin::calib {

/* Joint neutral prior. In the flat pose every joint is at its neutral, a rotation about x by the
 * angle α that takes the child's z onto the joint axis seen from the parent segment:
 *   j = R_imup_parᵀ R0 z_c,  α = atan2(-j_y, j_z)
 * (R0 the flat-pose relative orientation of RelativeHingeCost, z_c the child's z)
 * with R_imu_par the parent's axes in its IMU: the hand's (hand_axes_in_imu(x_p, v), v the middle
 * MCP centre) for a root joint, a segment's (segment_axes_in_imu(x_p, v), v the parent joint's
 * j_c) otherwise. A hand flat on a table holds its fingers straight and splayed by the
 * population's angle (anthropometry.h flat_pose_splay_rad), within a few degrees:
 *
 *   r = wrap(α - α0) / σ          (rad)
 *
 * For the middle MCP this is what fixes H's y about x where the lever arm hardly sees the
 * centre's position along the MCP axis (the hand turns slowly).
 */
struct NeutralPrior {
  NeutralPrior(bool parent_is_hand, double alpha0_rad, double sigma_rad)
      : hand_(parent_is_hand), a0_(alpha0_rad), s_(sigma_rad) {}
  template <typename T>
  bool operator()(const T* x_p, const T* v, const T* j_p, const T* x_c, const T* j_c, const T* c,
                  T* r) const {
    using std::atan2;
    const Eigen::Map<const Vec3<T>> xp(x_p), vv(v), jp(j_p), xc(x_c), jc(j_c);
    const Mat3<T> R = hand_ ? hand_axes_in_imu<T>(xp, vv) : segment_axes_in_imu<T>(xp, vv);
    const Vec3<T> g0 = coupled_axis<T>(xc, jc, c[0], 0.0);
    const Mat3<T> R0 = triad<T>(xp, jp) * triad<T>(xc, g0).transpose();
    const Vec3<T> z_c = segment_axes_in_imu<T>(xc, jc).col(2);
    const Vec3<T> j = R.transpose() * (R0 * z_c);
    T d = atan2(-j.y(), j.z()) - T(a0_);
    if (d > T(kPi)) d -= T(2 * kPi);
    if (d < T(-kPi)) d += T(2 * kPi);
    r[0] = d / T(s_);
    return true;
  }
  static ceres::CostFunction* Create(bool parent_is_hand, double alpha0_rad, double sigma_rad) {
    return new ceres::AutoDiffCostFunction<NeutralPrior, 1, 3, 3, 3, 3, 3, 1>(
        new NeutralPrior(parent_is_hand, alpha0_rad, sigma_rad));
  }
  bool hand_;
  double a0_, s_;
};

/* Mounting prior: the IMU origin in the segment frame, p_seg_imu = R_seg_imu (0 - c_c) with
 * R_imu_seg from (x_c, j_c), against the glove's nominal placement on the dorsal surface at
 * mid-segment, p0 = (h, f k L, 0) (h the board's height over the joint axis, f the fraction of
 * the segment, k L the regression length):
 *
 *   r = ( p_seg_imu - p0 ) / σ          (3 residuals, σ per axis, mm)
 *
 * It is weak (σ of several mm); it matters only where the data say nothing (the position along
 * a hinge axis, or a joint that did not move).
 */
struct MountingPrior {
  MountingPrior(double height_mm, double fraction, double coefficient, const Vec3d& sigma_mm)
      : h_(height_mm), f_(fraction), k_(coefficient), s_(sigma_mm) {}
  template <typename T>
  bool operator()(const T* c_c, const T* j_c, const T* x_c, const T* L, T* r) const {
    const Eigen::Map<const Vec3<T>> cc(c_c), jc(j_c), xc(x_c);
    const Mat3<T> R_imu_seg = segment_axes_in_imu<T>(xc, jc);
    const Vec3<T> p = -(R_imu_seg.transpose() * cc);
    r[0] = (p[0] - T(h_)) / T(s_[0]);
    r[1] = (p[1] - T(f_ * k_) * L[0]) / T(s_[1]);
    r[2] = p[2] / T(s_[2]);
    return true;
  }
  static ceres::CostFunction* Create(double height_mm, double fraction, double coefficient,
                                     const Vec3d& sigma_mm) {
    return new ceres::AutoDiffCostFunction<MountingPrior, 3, 3, 3, 3, 1>(
        new MountingPrior(height_mm, fraction, coefficient, sigma_mm));
  }
  double h_, f_, k_;
  Vec3d s_;
};

}  // namespace handkin::calib
