// Every Ceres cost of the calibration against numerical derivatives (ceres::GradientChecker).
// The Jacobians are compared in the ambient space: the functors normalise their unit-vector
// parameters, so the ambient derivative is defined off the sphere too, and the SphereManifold's
// own Jacobian is Ceres's (its numerical tangent-space probe in Ceres 2.1 differs from the exact
// value by ~1e-5 relative, which would hide nothing of ours).
#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <vector>

#include "handkin/calib/costs.h"
#include "handkin/calib/intrinsics.h"

namespace handkin::calib {
namespace {

Vec3d rnd(std::mt19937& rng, double s = 1.0) {
  std::normal_distribution<double> n(0.0, s);
  return Vec3d(n(rng), n(rng), n(rng));
}

/// d residual[row] / d params[block][coord] by central differences with step h.
double central_difference(ceres::CostFunction* cost, std::vector<double*> params, int block,
                          int coord, int row, double h) {
  const int nres = cost->num_residuals();
  std::vector<double> rp(nres), rm(nres);
  double* x = params[block] + coord;
  const double x0 = *x;
  *x = x0 + h;
  cost->Evaluate(params.data(), rp.data(), nullptr);
  *x = x0 - h;
  cost->Evaluate(params.data(), rm.data(), nullptr);
  *x = x0;
  return (rp[row] - rm[row]) / (2 * h);
}

/// Checks one cost at the given parameters; manifolds[i] may be null.
void check(ceres::CostFunction* cost, std::vector<double*> params,
           std::vector<const ceres::Manifold*> manifolds) {
  std::unique_ptr<ceres::CostFunction> owned(cost);
  ceres::NumericDiffOptions nd;
  nd.relative_step_size = 1e-7;
  ceres::GradientChecker checker(cost, &manifolds, nd);
  ceres::GradientChecker::ProbeResults results;
  checker.Probe(params.data(), 1e-6, &results);
  ASSERT_TRUE(results.return_value) << results.error_log;
  // Mixed absolute / relative tolerance in the tangent space: an entry that is zero by
  // construction (a residual that vanishes identically) is compared absolutely.
  double total = 0.0;
  for (std::size_t b = 0; b < results.local_jacobians.size(); ++b) {
    const Eigen::MatrixXd& J = results.local_jacobians[b];
    const Eigen::MatrixXd& N = results.local_numeric_jacobians[b];
    ASSERT_EQ(J.rows(), N.rows());
    ASSERT_EQ(J.cols(), N.cols());
    for (int r = 0; r < J.rows(); ++r)
      for (int c = 0; c < J.cols(); ++c) {
        const double tol = 1e-6 * std::max({1.0, std::abs(J(r, c)), std::abs(N(r, c))});
        if (std::abs(J(r, c) - N(r, c)) <= tol) continue;
        // The checker's numerical value is off for a few entries of the costs built on
        // segment_axes_in_imu (a Ceres 2.1 quirk, deterministic whatever its step); such an entry
        // must then agree with a plain central difference at steps 1e-4 and 1e-5.
        for (double h : {1e-4, 1e-5}) {
          const double central = central_difference(cost, params, static_cast<int>(b), c, r, h);
          EXPECT_NEAR(J(r, c), central, tol) << "block " << b << " row " << r << " col " << c;
        }
      }
    total += J.norm();
  }
  // The check must be able to fail: the Jacobians are not all zero.
  EXPECT_GT(total, 0.0);
}

class CostGradients : public ::testing::TestWithParam<int> {};

TEST_P(CostGradients, MatchNumericalDifferences) {
  std::mt19937 rng(42 + GetParam());
  const ceres::Manifold* sphere = nullptr;  // see the file comment
  Vec3d x = rnd(rng).normalized(), jp = rnd(rng).normalized(), jc = rnd(rng).normalized();
  // Joint axes are far from the dorsal direction (the axis construction divides by |j ⊥ x|).
  jc = (x.cross(rnd(rng)).normalized() + 0.3 * rnd(rng)).normalized();
  Vec3d cp = rnd(rng, 20.0), cc = rnd(rng, 20.0), cm = rnd(rng, 40.0);
  double L = 185.0, B = 83.0, tip = 19.0;

  Vec3d bp = rnd(rng, 0.1), bc = rnd(rng, 0.1);
  check(FlatUpCost::Create(9.81 * rnd(rng).normalized(), 0.01), {x.data(), bp.data()},
        {sphere, nullptr});
  check(AccBiasPrior::Create(0.1), {bp.data()}, {nullptr});
  check(HingeGyroCost::Create(rnd(rng, 3.0), rnd(rng, 3.0), 0.05), {jp.data(), jc.data()},
        {sphere, sphere});
  const Mat3d Gp = LeverArmCost::lever_matrix(rnd(rng, 3.0), rnd(rng, 20.0));
  const Mat3d Gc = LeverArmCost::lever_matrix(rnd(rng, 3.0), rnd(rng, 20.0));
  check(LeverArmCost::Create(rnd(rng, 9.0), Gp, rnd(rng, 9.0), Gc, 0.2),
        {cp.data(), cc.data(), bp.data(), bc.data()}, {nullptr, nullptr, nullptr, nullptr});
  Eigen::Matrix<double, 6, 1> sp, sc;
  sp << rnd(rng, 0.01), rnd(rng, 0.006);
  sc << rnd(rng, 0.01), rnd(rng, 0.006);
  check(LeverArmScaledCost::Create(rnd(rng, 9.0), Gp, rnd(rng, 9.0), Gc, 0.2),
        {cp.data(), cc.data(), bp.data(), bc.data(), sp.data(), sc.data()},
        {nullptr, nullptr, nullptr, nullptr, nullptr, nullptr});
  check(AccScalePrior::Create(0.01, 0.006), {sp.data()}, {nullptr});
  check(AxisOffsetPrior::Create(3.0), {cc.data(), jc.data(), x.data()}, {nullptr, sphere, sphere});
  check(SegmentLengthPrior::Create(0.245, 2.3), {cp.data(), cc.data(), &L},
        {nullptr, nullptr, nullptr});
  check(TipLengthPrior::Create(0.097, 1.0), {&tip, &L}, {nullptr, nullptr});
  check(NextCentreLateralPrior::Create(2.0), {cp.data(), cc.data(), jc.data(), x.data()},
        {nullptr, nullptr, sphere, sphere});
  check(RootCentrePrior::Create(Vec3d(0, 0.22, 0), Vec3d(-0.12, 0, 0.26), Vec3d(2, 4, 3)),
        {x.data(), cm.data(), cp.data(), &L, &B}, {sphere, nullptr, nullptr, nullptr, nullptr});
  check(MiddleRootCentrePrior::Create(Vec3d(0, 0.23, 0), Vec3d(-0.12, 0, 0), Vec3d(2, 4, 3)),
        {x.data(), cm.data(), &L, &B}, {sphere, nullptr, nullptr, nullptr});
  check(HandDimensionsPrior::Create(190, 10, 85, 5), {&L, &B}, {nullptr, nullptr});
  check(MountingPrior::Create(8.0, 0.5, 0.245, Vec3d(4, 10, 3)),
        {cc.data(), jc.data(), x.data(), &L}, {nullptr, sphere, sphere, nullptr});
  // The relative-rate costs (strapdown rotations Δ as matrices) and the neutral prior.
  double cpl = 0.04, drift = -0.03;
  Vec3d xc = (x + 0.2 * rnd(rng)).normalized(), ac = (xc + 0.1 * rnd(rng)).normalized();
  const Mat3d Dp = Quatd(Eigen::AngleAxisd(0.8, rnd(rng).normalized())).toRotationMatrix();
  const Mat3d Dc = Quatd(Eigen::AngleAxisd(1.3, rnd(rng).normalized())).toRotationMatrix();
  check(RelativeHingeCost::Create(rnd(rng, 3.0), rnd(rng, 3.0), Dc, 0.6, 0.05),
        {x.data(), xc.data(), jp.data(), jc.data(), &cpl, &drift},
        {sphere, sphere, sphere, sphere, nullptr, nullptr});
  check(RelativeHingeNoDriftCost::Create(rnd(rng, 3.0), rnd(rng, 3.0), Dc, 0.6, 0.05),
        {x.data(), xc.data(), jp.data(), jc.data(), &cpl},
        {sphere, sphere, sphere, sphere, nullptr});
  Vec3d tn = 0.02 * rnd(rng), tp = 0.02 * rnd(rng);
  check(RelativeHingeTissueCost::Create(rnd(rng, 3.0), rnd(rng, 3.0), Dp, Dc, 0.6, 0.9, 1.7, -2.2,
                                        0.05),
        {x.data(), xc.data(), jp.data(), jc.data(), &cpl, tn.data(), tp.data()},
        {sphere, sphere, sphere, sphere, nullptr, nullptr, nullptr});
  check(UniversalJointCost::Create(Dp, Dc, 0.01),
        {x.data(), xc.data(), jp.data(), jc.data(), &cpl, ac.data()},
        {sphere, sphere, sphere, sphere, nullptr, sphere});
  check(HingeElevationCost::Create(1e-3), {x.data(), xc.data(), jp.data(), jc.data(), &cpl},
        {sphere, sphere, sphere, sphere, nullptr});
  check(NeutralPrior::Create(true, 0.05, 0.1),
        {x.data(), cm.data(), jp.data(), xc.data(), jc.data(), &cpl},
        {sphere, nullptr, sphere, sphere, sphere, nullptr});
  check(NeutralPrior::Create(false, 0.0, 0.05),
        {x.data(), jc.data(), jp.data(), xc.data(), jc.data(), &cpl},
        {sphere, sphere, sphere, sphere, sphere, nullptr});
  check(CouplingPrior::Create(0.1), {&cpl}, {nullptr});
  double s[6] = {1.1, 0.05, -0.02, 0.95, 0.03, 1.02};
  Vec3d h = rnd(rng, 10.0);
  check(MagEllipsoidCost::Create(rnd(rng, 40.0), 48.0, 0.5), {s, h.data()}, {nullptr, nullptr});
}

INSTANTIATE_TEST_SUITE_P(Seeds, CostGradients, ::testing::Values(0, 1, 2, 3));

TEST(Costs, HingeResidualVanishesForAHinge) {
  // ω_c = R_c_p ω_p + θ̇ j_c: the residual is zero for the true axes, not for others.
  std::mt19937 rng(3);
  const Quatd q_c_p = Quatd(Eigen::AngleAxisd(0.7, rnd(rng).normalized()));
  const Vec3d j_c = rnd(rng).normalized();
  const Vec3d j_p = q_c_p.conjugate() * j_c;
  Vec3d jp = j_p, jc = j_c;
  double worst = 0.0, wrong = 0.0;
  Vec3d other = (j_c + 0.3 * rnd(rng)).normalized();
  for (int i = 0; i < 50; ++i) {
    const Vec3d w_p = rnd(rng, 2.0);
    const Vec3d w_c = q_c_p * w_p + 1.7 * rnd(rng)[0] * j_c;
    double r = 0.0;
    const double* ps[2] = {jp.data(), jc.data()};
    std::unique_ptr<ceres::CostFunction> c(HingeGyroCost::Create(w_p, w_c, 1.0));
    c->Evaluate(ps, &r, nullptr);
    worst = std::max(worst, std::abs(r));
    const double* qs[2] = {jp.data(), other.data()};
    c->Evaluate(qs, &r, nullptr);
    wrong = std::max(wrong, std::abs(r));
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(wrong, 1e-2);
}

/// A joint R_p_c(φ) = R0 Rot(f, φ) Ry(c φ) Rx(e φ) in IMU axes (segment = IMU frame here, x up;
/// e: the child IMU turning on its segment about x as the joint flexes, soft tissue), both IMUs
/// turning in space; relative-rate samples at t = 0.05 i, i < n.
struct TissueJoint {
  Vec3d x_c = Vec3d::UnitX();
  Vec3d f = Vec3d(0.06, 0.0, 1.0).normalized();
  double c = 0.05, e = 0.03;
  Quatd q0{Eigen::AngleAxisd(0.05, Vec3d::UnitX())};  // neutral: about the common up
  Vec3d y() const { return segment_axes_in_imu<double>(x_c, f).col(1); }
  Vec3d x_p() const { return q0 * x_c; }
  Vec3d j_p() const { return q0 * coupled_axis<double>(x_c, f, c, 0.0); }
  static double phi(double s) { return 1.2 * std::sin(1.3 * s); }
  Quatd joint(double p) const {
    return Quatd(Eigen::AngleAxisd(p, f)) * Quatd(Eigen::AngleAxisd(c * p, y())) *
           Quatd(Eigen::AngleAxisd(e * p, Vec3d::UnitX()));
  }
  Quatd q_G_p(double s) const {  // the parent turns in space
    return Quatd(Eigen::AngleAxisd(0.7 * s, Vec3d(0.3, 0.5, 0.8).normalized()));
  }
  Quatd q_G_c(double s) const { return q_G_p(s) * q0 * joint(phi(s)); }
  std::vector<ceres::CostFunction*> costs(int n) const {
    std::vector<ceres::CostFunction*> out;
    for (int i = 0; i < n; ++i) {
      const double t = 0.05 * i, h = 1e-6;
      auto rate = [&](auto q_of) {
        return Vec3d(quat_log<double>(q_of(t - h).conjugate() * q_of(t + h)) / (2 * h));
      };
      const Vec3d w_p = rate([&](double s) { return q_G_p(s); });
      const Vec3d w_c = rate([&](double s) { return q_G_c(s); });
      const Mat3d Dp = (q_G_p(0).conjugate() * q_G_p(t)).toRotationMatrix();
      const Mat3d Dc = (q_G_c(0).conjugate() * q_G_c(t)).toRotationMatrix();
      out.push_back(RelativeHingeCost::Create(w_c, Dp * w_p, Dc, phi(t), 1.0));
    }
    return out;
  }
};

TEST(Costs, RelativeHingeResidualVanishesForACoupledHinge) {
  // The residual vanishes for the true f, c, e, R0 and not with c = 0 or e = 0.
  for (const double e : {0.0, 0.03}) {
    TissueJoint J;
    J.e = e;
    Vec3d xp = J.x_p(), xc = J.x_c, jc = J.f, jp = J.j_p();
    double cpl = J.c, drift = J.e, zero = 0.0;
    double worst = 0.0, uncoupled = 0.0, no_drift = 0.0;
    for (ceres::CostFunction* raw : J.costs(40)) {
      std::unique_ptr<ceres::CostFunction> cost(raw);
      double r[3];
      const double* ps[6] = {xp.data(), xc.data(), jp.data(), jc.data(), &cpl, &drift};
      cost->Evaluate(ps, r, nullptr);
      worst = std::max(worst, Vec3d(r[0], r[1], r[2]).norm());
      const double* qs[6] = {xp.data(), xc.data(), jp.data(), jc.data(), &zero, &drift};
      cost->Evaluate(qs, r, nullptr);
      uncoupled = std::max(uncoupled, Vec3d(r[0], r[1], r[2]).norm());
      const double* ds[6] = {xp.data(), xc.data(), jp.data(), jc.data(), &cpl, &zero};
      cost->Evaluate(ds, r, nullptr);
      no_drift = std::max(no_drift, Vec3d(r[0], r[1], r[2]).norm());
    }
    EXPECT_LT(worst, 1e-6) << "e = " << e;
    EXPECT_GT(uncoupled, 1e-3) << "e = " << e;
    if (e != 0.0) {
      EXPECT_GT(no_drift, 1e-3);
    }
  }
}

TEST(Costs, RelativeHingeRecoversTheTissueDrift) {
  // Noise-free samples of a joint whose child IMU turns on its segment by e φ about x: a
  // least-squares fit from perturbed axes, c = 0 and e = 0 recovers c, e and the child's axis
  // (the ups are held: the flat pose gives them).
  TissueJoint J;
  Vec3d xp = J.x_p(), xc = J.x_c;
  Vec3d jc = (J.f + Vec3d(0.0, 0.05, -0.02)).normalized();
  Vec3d jp = (J.j_p() + Vec3d(0.02, -0.04, 0.0)).normalized();
  double cpl = 0.0, drift = 0.0;
  ceres::Problem problem;
  for (ceres::CostFunction* cost : J.costs(60))
    problem.AddResidualBlock(cost, nullptr, xp.data(), xc.data(), jp.data(), jc.data(), &cpl,
                             &drift);
  problem.AddResidualBlock(HingeElevationCost::Create(1e-3), nullptr, xp.data(), xc.data(),
                           jp.data(), jc.data(), &cpl);
  problem.SetParameterBlockConstant(xp.data());
  problem.SetParameterBlockConstant(xc.data());
  problem.SetManifold(jp.data(), new ceres::SphereManifold<3>());
  problem.SetManifold(jc.data(), new ceres::SphereManifold<3>());
  ceres::Solver::Options so;
  so.max_num_iterations = 200;
  so.function_tolerance = so.gradient_tolerance = so.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  EXPECT_NEAR(drift, J.e, 1e-6) << summary.BriefReport();
  EXPECT_NEAR(cpl, J.c, 1e-6);
  EXPECT_LT(std::acos(std::min(1.0, std::abs(jc.normalized().dot(J.f)))), 1e-6);
}

// The variant without the tissue-drift block is the full residual at e = 0 (values and
// Jacobians of the shared blocks), and differs from it at e != 0.
TEST(Costs, RelativeHingeWithoutDriftIsTheResidualAtZeroDrift) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    Vec3d xp = rnd(rng).normalized(), xc = (xp + 0.2 * rnd(rng)).normalized();
    Vec3d jp = xp.cross(rnd(rng)).normalized(), jc = xc.cross(rnd(rng)).normalized();
    double c = 0.05 * (trial - 2), e = 0.0;
    const Vec3d w_c = rnd(rng, 3.0), v_p = rnd(rng, 3.0);
    const Mat3d Dc =
        Quatd(Eigen::AngleAxisd(0.4 + trial, rnd(rng).normalized())).toRotationMatrix();
    std::unique_ptr<ceres::CostFunction> full(RelativeHingeCost::Create(w_c, v_p, Dc, 0.7, 0.05));
    std::unique_ptr<ceres::CostFunction> lean(
        RelativeHingeNoDriftCost::Create(w_c, v_p, Dc, 0.7, 0.05));
    ASSERT_EQ(full->num_residuals(), 3);
    ASSERT_EQ(lean->num_residuals(), 3);
    ASSERT_EQ(lean->parameter_block_sizes().size(), 5u);
    const double* pf[6] = {xp.data(), xc.data(), jp.data(), jc.data(), &c, &e};
    double rf[3], rl[3];
    double Jf[5][9], Jl[5][9], Je[3];
    double* jf[6] = {Jf[0], Jf[1], Jf[2], Jf[3], Jf[4], Je};
    double* jl[5] = {Jl[0], Jl[1], Jl[2], Jl[3], Jl[4]};
    ASSERT_TRUE(full->Evaluate(pf, rf, jf));
    ASSERT_TRUE(lean->Evaluate(pf, rl, jl));
    double size = 0.0;
    for (int r = 0; r < 3; ++r) {
      EXPECT_DOUBLE_EQ(rl[r], rf[r]);
      size += std::abs(rf[r]);
    }
    EXPECT_GT(size, 1e-3);  // a residual that is not trivially zero
    for (int b = 0; b < 5; ++b)
      for (int k = 0; k < (b == 4 ? 3 : 9); ++k) EXPECT_DOUBLE_EQ(Jl[b][k], Jf[b][k]);
    // With a drift the full residual moves; the lean one cannot see it.
    e = 0.05;
    ASSERT_TRUE(full->Evaluate(pf, rf, nullptr));
    double moved = 0.0;
    for (int r = 0; r < 3; ++r) moved += std::abs(rf[r] - rl[r]);
    EXPECT_GT(moved, 1e-4);
  }
}

TEST(Costs, LeverArmResidualVanishesAtTheJointCentre) {
  // Two rigid bodies sharing a point: the point's acceleration from either IMU agrees in norm.
  std::mt19937 rng(5);
  const Vec3d r_p = rnd(rng, 0.02), r_c = rnd(rng, 0.02);  // centre from each IMU, m
  for (int i = 0; i < 20; ++i) {
    const Quatd q_G_p(Eigen::AngleAxisd(1.0 + i, rnd(rng).normalized()));
    const Quatd q_G_c(Eigen::AngleAxisd(0.3 * i, rnd(rng).normalized()));
    const Vec3d acc_centre_G = rnd(rng, 3.0) + Vec3d(0, 0, 9.81);
    const Vec3d w_p = rnd(rng, 3.0), dw_p = rnd(rng, 30.0);
    const Vec3d w_c = rnd(rng, 3.0), dw_c = rnd(rng, 30.0);
    const Mat3d Gp = LeverArmCost::lever_matrix(w_p, dw_p),
                Gc = LeverArmCost::lever_matrix(w_c, dw_c);
    // Specific force of each IMU: the centre's minus the lever-arm terms (in IMU axes), as
    // a_centre = a_imu + ω̇ × r + ω × (ω × r) for the centre at r from the IMU.
    const Vec3d a_p = q_G_p.conjugate() * acc_centre_G - Gp * r_p;
    const Vec3d a_c = q_G_c.conjugate() * acc_centre_G - Gc * r_c;
    Vec3d cp = 1e3 * r_p, cc = 1e3 * r_c;
    // Biased accelerometers: the residual vanishes with the true biases and not without them.
    const Vec3d b_p = rnd(rng, 0.1), b_c = rnd(rng, 0.1);
    const Vec3d a_p_raw = a_p + b_p, a_c_raw = a_c + b_c;
    Vec3d bp = b_p, bc = b_c, zero = Vec3d::Zero();
    double r = 1.0;
    const double* ps[4] = {cp.data(), cc.data(), zero.data(), zero.data()};
    std::unique_ptr<ceres::CostFunction> c(LeverArmCost::Create(a_p, Gp, a_c, Gc, 1.0));
    c->Evaluate(ps, &r, nullptr);
    EXPECT_LT(std::abs(r), 1e-12);
    Vec3d off = cc + Vec3d(5, 0, 0);
    const double* qs[4] = {cp.data(), off.data(), zero.data(), zero.data()};
    c->Evaluate(qs, &r, nullptr);
    EXPECT_GT(std::abs(r), 1e-6);
    std::unique_ptr<ceres::CostFunction> cb(LeverArmCost::Create(a_p_raw, Gp, a_c_raw, Gc, 1.0));
    const double* bs[4] = {cp.data(), cc.data(), bp.data(), bc.data()};
    cb->Evaluate(bs, &r, nullptr);
    EXPECT_LT(std::abs(r), 1e-12);
    cb->Evaluate(ps, &r, nullptr);
    EXPECT_GT(std::abs(r), 1e-4);
    // Accelerometers with a symmetric scale/misalignment error too, raw = C a + b: the scaled
    // residual vanishes with S = C⁻¹ - I and the bias in corrected units C⁻¹ b, not with S = 0.
    auto sym6 = [](const Mat3d& m) {
      Eigen::Matrix<double, 6, 1> v;
      v << m(0, 0), m(1, 1), m(2, 2), m(0, 1), m(0, 2), m(1, 2);
      return v;
    };
    Mat3d Ep = Mat3d::Zero(), Ec = Mat3d::Zero();
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b) {
        Ep(a, b) = Ep(b, a) = a == b ? 0.02 * (rng() % 2 ? 1 : -1) : 0.01;
        Ec(a, b) = Ec(b, a) = a == b ? -0.015 : 0.008 * (rng() % 2 ? 1 : -1);
      }
    const Mat3d Cp = Mat3d::Identity() + Ep, Cc = Mat3d::Identity() + Ec;
    const Mat3d Tp = Cp.inverse(), Tc = Cc.inverse();
    Eigen::Matrix<double, 6, 1> sp = sym6(Tp - Mat3d::Identity()),
                                sc = sym6(Tc - Mat3d::Identity()), s0;
    s0.setZero();
    Vec3d bps = Tp * b_p, bcs = Tc * b_c;
    std::unique_ptr<ceres::CostFunction> cs(
        LeverArmScaledCost::Create(Cp * a_p + b_p, Gp, Cc * a_c + b_c, Gc, 1.0));
    const double* ss[6] = {cp.data(), cc.data(), bps.data(), bcs.data(), sp.data(), sc.data()};
    cs->Evaluate(ss, &r, nullptr);
    EXPECT_LT(std::abs(r), 1e-12);
    const double* s0s[6] = {cp.data(), cc.data(), bps.data(), bcs.data(), s0.data(), s0.data()};
    cs->Evaluate(s0s, &r, nullptr);
    EXPECT_GT(std::abs(r), 1e-4);
  }
}

// The lateral prior is zero for a next centre on the segment's y axis and measures the x and z
// components otherwise (in the segment frame built from the IMU's up direction and the axis).
TEST(Costs, NextCentreLateralPriorMeasuresTheOffAxisPart) {
  const Quatd q_imu_seg(Eigen::AngleAxisd(0.7, Vec3d(0.3, -0.5, 0.8).normalized()));
  const Mat3d R = q_imu_seg.toRotationMatrix();  // columns: the segment's x, y, z in IMU axes
  const Vec3d x = R.col(0), j = R.col(2);
  const Vec3d c_prox(3.0, -11.0, 4.0);
  std::unique_ptr<ceres::CostFunction> cost(NextCentreLateralPrior::Create(2.0));
  const double* params[4];
  double r[2];
  const Vec3d on_axis = c_prox + 40.0 * R.col(1);
  params[0] = on_axis.data();
  params[1] = c_prox.data();
  params[2] = j.data();
  params[3] = x.data();
  ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
  EXPECT_NEAR(r[0], 0.0, 1e-12);
  EXPECT_NEAR(r[1], 0.0, 1e-12);
  const Vec3d off = on_axis + 1.5 * R.col(0) - 3.0 * R.col(2);
  params[0] = off.data();
  ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
  EXPECT_NEAR(r[0], 1.5 / 2.0, 1e-12);
  EXPECT_NEAR(r[1], -3.0 / 2.0, 1e-12);
}

// The neighbour terms: an exact hinge whose child IMU's rate gains φ̇_next τ_n (and its axis
// turns by -φ_next τ_n) and whose parent IMU's rate gains φ̇_prev τ_p (each in its own axes)
// gives a zero residual at the true τ, and not at τ = 0 nor with the cost that has no terms;
// without neighbours it is that cost.
TEST(Costs, RelativeHingeTissueTakesOutTheNeighbourTerms) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 5; ++trial) {
    Vec3d xp = rnd(rng).normalized(), xc = (xp + 0.2 * rnd(rng)).normalized();
    Vec3d jp = xp.cross(rnd(rng)).normalized(), jc = xc.cross(rnd(rng)).normalized();
    double c = 0.03 * (trial - 2);
    const double phi = 0.2 + 0.3 * trial, phidot = 2.5, rn = 1.5 - trial, rp = 0.8 * trial - 1.0;
    const Mat3d Dp =
        Quatd(Eigen::AngleAxisd(0.3 + trial, rnd(rng).normalized())).toRotationMatrix();
    const Mat3d Dc =
        Quatd(Eigen::AngleAxisd(0.5 + trial, rnd(rng).normalized())).toRotationMatrix();
    const Vec3d g0 = coupled_axis<double>(xc, jc, c, 0.0);
    const Mat3d R0 = triad<double>(xp, jp) * triad<double>(xc, g0).transpose();
    const Vec3d g = coupled_axis<double>(xc, jc, c, phi).normalized();
    const Vec3d v_seg = rnd(rng, 3.0);  // the parent segment's rate, in its flat-pose axes
    Vec3d tn = 0.02 * rnd(rng), tp = 0.02 * rnd(rng);
    // The child IMU turned by exp(φ_next τ_n) sees the axis at g - φ_next τ_n × g (first order).
    const double phi_n = 0.4 + 0.2 * trial;
    const Vec3d w_seg =
        phidot * (g - phi_n * tn.cross(g)) + Dc.transpose() * (R0.transpose() * v_seg);
    const Vec3d w_c = w_seg + rn * tn, v_p = v_seg + rp * (Dp * tp);
    std::unique_ptr<ceres::CostFunction> cost(
        RelativeHingeTissueCost::Create(w_c, v_p, Dp, Dc, phi, phi_n, rn, rp, 0.05));
    std::unique_ptr<ceres::CostFunction> plain(
        RelativeHingeNoDriftCost::Create(w_c, v_p, Dc, phi, 0.05));
    const double* pt[7] = {xp.data(), xc.data(), jp.data(), jc.data(), &c, tn.data(), tp.data()};
    double r[3], r0[3], rplain[3];
    ASSERT_TRUE(cost->Evaluate(pt, r, nullptr));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(r[k], 0.0, 1e-12);
    ASSERT_TRUE(plain->Evaluate(pt, rplain, nullptr));
    const Vec3d zero = Vec3d::Zero();
    const double* pz[7] = {xp.data(), xc.data(),   jp.data(),  jc.data(),
                           &c,        zero.data(), zero.data()};
    ASSERT_TRUE(cost->Evaluate(pz, r0, nullptr));
    double off = 0.0;
    for (int k = 0; k < 3; ++k) {
      EXPECT_DOUBLE_EQ(r0[k], rplain[k]);
      off += std::abs(r0[k]);
    }
    EXPECT_GT(off, 1e-2);
    // No neighbour rates: the plain residual, whatever τ.
    std::unique_ptr<ceres::CostFunction> still(
        RelativeHingeTissueCost::Create(w_c, v_p, Dp, Dc, phi, 0.0, 0.0, 0.0, 0.05));
    ASSERT_TRUE(still->Evaluate(pt, r, nullptr));
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(r[k], rplain[k]);
  }
}

}  // namespace
}  // namespace handkin::calib
