// The finite-difference helper passes right derivatives and catches wrong ones, naming
// the worst entry.
#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "finite_difference.hpp"

using namespace colearn::test;

TEST_CASE("fd: Jacobian of a coupled map passes, a perturbed one fails at its entry", "[support][fd]") {
  // f(x) = [x0 * x1, sin(x2), x0^2 + exp(x1)]: R^3 -> R^3
  auto f = [](const Eigen::VectorXd& x, Eigen::VectorXd& y) {
    y(0) = x(0) * x(1);
    y(1) = std::sin(x(2));
    y(2) = x(0) * x(0) + std::exp(x(1));
  };
  Eigen::VectorXd x(3);
  x << 0.7, -1.3, 2.1;
  Eigen::MatrixXd jacobian(3, 3);
  jacobian << x(1), x(0), 0.0,  //
      0.0, 0.0, std::cos(x(2)),  //
      2.0 * x(0), std::exp(x(1)), 0.0;
  const FdReport good = check_jacobian(f, x, jacobian);
  COLEARN_CHECK_FD(good);
  CHECK(good.max_abs_error < 1e-8);

  Eigen::MatrixXd wrong = jacobian;
  wrong(2, 1) += 1e-4;
  const FdReport bad = check_jacobian(f, x, wrong);
  CHECK_FALSE(bad.ok);
  CHECK(bad.worst_row == 2);
  CHECK(bad.worst_col == 1);
  CHECK_THAT(bad.describe(), Catch::Contains("FAILED") && Catch::Contains("worst entry (2, 1)") &&
                                 Catch::Contains("step 1e-06"));

  const FdReport wrong_size = check_jacobian(f, x, Eigen::MatrixXd::Zero(3, 2));
  CHECK_FALSE(wrong_size.ok);
}

TEST_CASE("fd: scalar gradients, by value and in place", "[support][fd]") {
  Eigen::MatrixXd a(3, 3);
  a << 2.0, 1.0, 0.5, -1.0, 3.0, 0.0, 0.25, 0.0, 1.0;  // not symmetric on purpose
  auto quadratic = [&a](const Eigen::VectorXd& x) { return x.dot(a * x); };
  Eigen::VectorXd x(3);
  x << 0.3, -2.0, 1.5;
  COLEARN_CHECK_FD(check_gradient(quadratic, x, (a + a.transpose()) * x));
  CHECK_FALSE(check_gradient(quadratic, x, 2.0 * a * x).ok);  // the classic mistake

  // A loss over weights that live elsewhere: L(W) = ||W v - t||^2, dL/dW = 2 (W v - t) v^T.
  Eigen::MatrixXd weights(2, 3);
  weights << 0.1, -0.4, 0.9, 1.2, 0.0, -0.7;
  const Eigen::MatrixXd before = weights;
  Eigen::VectorXd v(3), t(2);
  v << 0.5, -1.0, 2.0;
  t << 0.3, -0.2;
  auto loss = [&] { return (weights * v - t).squaredNorm(); };
  const Eigen::MatrixXd gradient = 2.0 * (weights * v - t) * v.transpose();
  Eigen::Map<Eigen::VectorXd> flat(weights.data(), weights.size());
  COLEARN_CHECK_FD(
      check_gradient_in_place(flat, loss, Eigen::Map<const Eigen::VectorXd>(gradient.data(), gradient.size())));
  CHECK((weights.array() == before.array()).all());  // restored bit for bit
  Eigen::MatrixXd off = gradient;
  off(1, 2) *= 1.01;
  CHECK_FALSE(
      check_gradient_in_place(flat, loss, Eigen::Map<const Eigen::VectorXd>(off.data(), off.size())).ok);
}

TEST_CASE("fd: elementwise derivatives, NaN never passes", "[support][fd]") {
  auto value = [](const Eigen::VectorXd& z, Eigen::VectorXd& s) { s = z.array().exp().matrix(); };
  auto right = [](const Eigen::VectorXd&, const Eigen::VectorXd& s, Eigen::VectorXd& ds) { ds = s; };
  auto scaled = [](const Eigen::VectorXd&, const Eigen::VectorXd& s, Eigen::VectorXd& ds) { ds = 1.001 * s; };
  auto nan = [](const Eigen::VectorXd&, const Eigen::VectorXd& s, Eigen::VectorXd& ds) {
    ds = s;
    ds(1) = std::numeric_limits<double>::quiet_NaN();
  };
  const Eigen::VectorXd z = Eigen::VectorXd::LinSpaced(7, -3.0, 3.0);
  COLEARN_CHECK_FD(check_elementwise_derivative(value, right, z));
  CHECK_FALSE(check_elementwise_derivative(value, scaled, z).ok);
  const FdReport with_nan = check_elementwise_derivative(value, nan, z);
  CHECK_FALSE(with_nan.ok);
  CHECK(with_nan.worst_row == 1);
}
