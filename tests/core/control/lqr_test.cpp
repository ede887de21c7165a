#include "hsc/core/control/lqr.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

namespace hsc::core {
namespace {

bool IsHurwitz(const Eigen::MatrixXd& m) {
  const Eigen::VectorXcd eigenvalues = m.eigenvalues();
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
    if (eigenvalues[i].real() >= 0.0) return false;
  }
  return true;
}

TEST(SolveContinuousLqr, DoubleIntegratorMatchesTheClosedForm) {
  Eigen::MatrixXd a(2, 2);
  a << 0, 1, 0, 0;
  Eigen::MatrixXd b(2, 1);
  b << 0, 1;
  const Eigen::MatrixXd q = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd r = Eigen::MatrixXd::Identity(1, 1);
  const LqrResult lqr = SolveContinuousLqr(a, b, q, r);
  // S = [√3 1; 1 √3], K = [1 √3].
  Eigen::MatrixXd s(2, 2);
  s << std::sqrt(3.0), 1.0, 1.0, std::sqrt(3.0);
  EXPECT_LT((lqr.S - s).norm(), 1e-10) << lqr.S;
  EXPECT_NEAR(lqr.K(0, 0), 1.0, 1e-10);
  EXPECT_NEAR(lqr.K(0, 1), std::sqrt(3.0), 1e-10);
}

TEST(SolveContinuousLqr, DoubleIntegratorWithWeightsMatchesTheClosedForm) {
  // q1 on position, q2 on velocity, r on input: k1 = sqrt(q1/r), k2 = sqrt((q2 + 2 sqrt(q1 r))/r).
  const double q1 = 4.0, q2 = 0.5, rr = 0.3;
  Eigen::MatrixXd a(2, 2);
  a << 0, 1, 0, 0;
  Eigen::MatrixXd b(2, 1);
  b << 0, 1;
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(2, 2);
  q(0, 0) = q1;
  q(1, 1) = q2;
  const LqrResult lqr = SolveContinuousLqr(a, b, q, Eigen::MatrixXd::Constant(1, 1, rr));
  EXPECT_NEAR(lqr.K(0, 0), std::sqrt(q1 / rr), 1e-9);
  EXPECT_NEAR(lqr.K(0, 1), std::sqrt((q2 + 2.0 * std::sqrt(q1 * rr)) / rr), 1e-9);
}

class UprightLqrTest : public ::testing::TestWithParam<Coupling> {};

TEST_P(UprightLqrTest, SolvesTheRiccatiEquationAndStabilisesTheLinearisation) {
  CartPendulumParams model;
  model.coupling = GetParam();
  const LqrParams weights;
  const LqrResult lqr = UprightLqr(model, weights);
  StateJacobian a4;
  InputJacobian b4;
  DynamicsJacobians(model, State::Zero(), 0.0, &a4, &b4);
  const Eigen::MatrixXd a = a4;
  const Eigen::MatrixXd b = b4;
  const Eigen::MatrixXd q = Eigen::Vector4d(200, 0, 50, 10).asDiagonal();
  const Eigen::MatrixXd r = Eigen::MatrixXd::Constant(1, 1, 0.3);
  // Residual computed here, independently of CareRelativeResidual.
  const Eigen::MatrixXd residual =
      a.transpose() * lqr.S + lqr.S * a - lqr.S * b * b.transpose() * lqr.S / 0.3 + q;
  const double scale = 2.0 * (a.transpose() * lqr.S).norm() +
                       (lqr.S * b * b.transpose() * lqr.S / 0.3).norm() + q.norm();
  EXPECT_LE(residual.norm() / scale, 1e-8);
  EXPECT_LE(CareRelativeResidual(a, b, q, r, lqr.S), 1e-8);
  EXPECT_TRUE(IsHurwitz(a - b * lqr.K)) << (a - b * lqr.K).eigenvalues();
  EXPECT_LT((lqr.S - lqr.S.transpose()).norm(), 1e-9 * lqr.S.norm());
  EXPECT_LT((lqr.K - b.transpose() * lqr.S / 0.3).norm(), 1e-9 * lqr.K.norm());
  // S is positive definite here ((A, Q^½) observable through θ and x_c).
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(lqr.S).eigenvalues().minCoeff(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(BothCouplings, UprightLqrTest,
                         ::testing::Values(Coupling::kPaper, Coupling::kPhysical));

TEST(SolveContinuousLqr, RejectsAnUnstabilisablePair) {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd b = Eigen::MatrixXd::Zero(2, 1);
  EXPECT_THROW(
      SolveContinuousLqr(a, b, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1)),
      std::invalid_argument);
}

TEST(SolveContinuousLqr, RejectsInconsistentDimensionsNamingThem) {
  try {
    SolveContinuousLqr(Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(3, 1),
                       Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1));
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("B 3x1"), std::string::npos) << e.what();
  }
}

TEST(HandoverValidate, RequiresTheExitBandOutsideTheEntryBand) {
  HandoverParams box;
  box.exit_theta_rad = 0.1;
  EXPECT_THROW(Validate(box), std::invalid_argument);
  EXPECT_NO_THROW(Validate(HandoverParams{}));
}

}  // namespace
}  // namespace hsc::core
