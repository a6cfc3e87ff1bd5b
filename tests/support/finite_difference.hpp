// Central finite-difference checks for every differentiable part of colearn (activations,
// learners' gradients and Jacobians), in double, through one helper so that the step and
// the tolerance are stated once and reported with every failure.
//
//     using namespace colearn::test;
//     FdReport r = check_jacobian(f, x, analytic_jacobian);      // f: (x, y) -> fills y
//     COLEARN_CHECK_FD(r);                                          // Catch2: CHECK + report
//
// The central difference (f(x+h) - f(x-h)) / 2h has truncation error O(h^2 f''') and
// rounding error O(eps |f| / h); h ~ 1e-6 * max(1, |x_i|) balances the two for smooth
// functions of moderate size, leaving about 1e-9..1e-8 absolute error. Points within h of
// a kink (leaky ReLU at 0) are not differentiable there: tests must not sample them.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include <Eigen/Core>

namespace colearn::test {

/// Step and tolerance of a check. An entry passes when
///     |analytic - numeric| <= abs_tol + rel_tol * max(|analytic|, |numeric|).
struct FdOptions {
  double step = 1e-6;     // h_i = step * max(1, |x_i|)
  double abs_tol = 1e-7;  // absolute part of the tolerance
  double rel_tol = 1e-6;  // relative part of the tolerance
};

/// Outcome of one check: the worst entry and both matrices, for the failure message.
struct FdReport {
  bool ok = true;
  double max_abs_error = 0.0;
  double worst_excess = 0.0;  // max over entries of |a - n| - (abs_tol + rel_tol * max(|a|,|n|))
  Eigen::Index worst_row = -1, worst_col = -1;
  double worst_analytic = 0.0, worst_numeric = 0.0;
  FdOptions options;
  Eigen::MatrixXd analytic, numeric;  // (outputs x inputs); a gradient is (1 x n)
  std::string what;                   // "jacobian", "gradient", "elementwise derivative"

  /// One paragraph: what was checked, step, tolerance, the worst entry; small matrices in full.
  std::string describe() const {
    std::ostringstream out;
    out.precision(10);
    out << what << " check (central differences, step " << options.step << " * max(1,|x_i|), tolerance "
        << options.abs_tol << " + " << options.rel_tol << " * |value|): " << (ok ? "passed" : "FAILED")
        << "; max |analytic - numeric| = " << max_abs_error;
    if (worst_row >= 0)
      out << "; worst entry (" << worst_row << ", " << worst_col << "): analytic " << worst_analytic << ", numeric "
          << worst_numeric;
    if (!ok && analytic.size() <= 64) {
      const Eigen::IOFormat fmt(8, 0, ", ", "\n", "  [", "]");
      out << "\nanalytic:\n" << analytic.format(fmt) << "\nnumeric:\n" << numeric.format(fmt);
    }
    return out.str();
  }
};

namespace detail {

/// The exactly representable step for coordinate value x: (x + h) - x, so that the
/// difference quotient divides by the step actually taken.
inline double representable_step(double x, double step) {
  const double h = step * std::max(1.0, std::abs(x));
  volatile double shifted = x + h;  // volatile: keep the rounding, no algebraic shortcut
  return shifted - x;
}

inline FdReport compare(const Eigen::MatrixXd& analytic, Eigen::MatrixXd numeric, const FdOptions& options,
                        std::string what) {
  FdReport report;
  report.options = options;
  report.what = std::move(what);
  if (analytic.rows() != numeric.rows() || analytic.cols() != numeric.cols()) {
    report.ok = false;
    report.what += " (size mismatch: analytic " + std::to_string(analytic.rows()) + "x" +
                   std::to_string(analytic.cols()) + ", numeric " + std::to_string(numeric.rows()) + "x" +
                   std::to_string(numeric.cols()) + ")";
    report.analytic = analytic;
    report.numeric = std::move(numeric);
    return report;
  }
  report.worst_excess = -std::numeric_limits<double>::infinity();
  for (Eigen::Index c = 0; c < analytic.cols(); ++c) {
    for (Eigen::Index r = 0; r < analytic.rows(); ++r) {
      const double a = analytic(r, c), n = numeric(r, c);
      const double err = std::abs(a - n);
      const double allowed = options.abs_tol + options.rel_tol * std::max(std::abs(a), std::abs(n));
      // NaN on either side must fail: !(err <= allowed) is true for NaN.
      const double excess = std::isfinite(err) ? err - allowed : std::numeric_limits<double>::infinity();
      if (!(err <= allowed)) report.ok = false;
      if (std::isfinite(err)) report.max_abs_error = std::max(report.max_abs_error, err);
      else report.max_abs_error = std::numeric_limits<double>::infinity();
      if (excess > report.worst_excess) {
        report.worst_excess = excess;
        report.worst_row = r;
        report.worst_col = c;
        report.worst_analytic = a;
        report.worst_numeric = n;
      }
    }
  }
  report.analytic = analytic;
  report.numeric = std::move(numeric);
  return report;
}

}  // namespace detail

/// Numeric Jacobian (m x n) of f: R^n -> R^m at x, where f(x, y) fills y (size m, pre-sized).
template <class F>
Eigen::MatrixXd numeric_jacobian(F&& f, const Eigen::VectorXd& x, Eigen::Index output_dim, double step = 1e-6) {
  Eigen::MatrixXd jacobian(output_dim, x.size());
  Eigen::VectorXd xp = x, y_plus(output_dim), y_minus(output_dim);
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = detail::representable_step(x(i), step);
    xp(i) = x(i) + h;
    f(static_cast<const Eigen::VectorXd&>(xp), y_plus);
    xp(i) = x(i) - h;
    f(static_cast<const Eigen::VectorXd&>(xp), y_minus);
    xp(i) = x(i);
    jacobian.col(i) = (y_plus - y_minus) / (2.0 * h);
  }
  return jacobian;
}

/// Checks `analytic` (m x n) against the central-difference Jacobian of f at x.
template <class F>
FdReport check_jacobian(F&& f, const Eigen::VectorXd& x, const Eigen::MatrixXd& analytic,
                        const FdOptions& options = {}) {
  return detail::compare(analytic, numeric_jacobian(f, x, analytic.rows(), options.step), options, "jacobian");
}

/// Checks an elementwise derivative: value(z, s) fills s = sigma(z), derivative(z, s, ds)
/// fills ds = sigma'(z) given s. Each z_i is perturbed by its own h_i in one vector call
/// (valid only because sigma is elementwise). Report matrices are (n x 1).
template <class Value, class Derivative>
FdReport check_elementwise_derivative(Value&& value, Derivative&& derivative, const Eigen::VectorXd& z,
                                      const FdOptions& options = {}) {
  const Eigen::Index n = z.size();
  Eigen::VectorXd h(n), z_plus(n), z_minus(n), s_plus(n), s_minus(n), s(n), ds(n);
  for (Eigen::Index i = 0; i < n; ++i) h(i) = detail::representable_step(z(i), options.step);
  z_plus = z + h;
  z_minus = z - h;
  value(static_cast<const Eigen::VectorXd&>(z_plus), s_plus);
  value(static_cast<const Eigen::VectorXd&>(z_minus), s_minus);
  value(z, s);
  derivative(z, static_cast<const Eigen::VectorXd&>(s), ds);
  Eigen::VectorXd numeric = ((s_plus - s_minus).array() / (2.0 * h.array())).matrix();
  return detail::compare(ds, std::move(numeric), options, "elementwise derivative");
}

/// Numeric gradient (size n) of a scalar function f: R^n -> R, f(x) returning double.
template <class F>
Eigen::VectorXd numeric_gradient(F&& f, const Eigen::VectorXd& x, double step = 1e-6) {
  Eigen::VectorXd gradient(x.size()), xp = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = detail::representable_step(x(i), step);
    xp(i) = x(i) + h;
    const double f_plus = f(static_cast<const Eigen::VectorXd&>(xp));
    xp(i) = x(i) - h;
    const double f_minus = f(static_cast<const Eigen::VectorXd&>(xp));
    xp(i) = x(i);
    gradient(i) = (f_plus - f_minus) / (2.0 * h);
  }
  return gradient;
}

/// Checks `analytic` (size n) against the central-difference gradient of f: R^n -> R at x.
template <class F>
FdReport check_gradient(F&& f, const Eigen::VectorXd& x, const Eigen::VectorXd& analytic,
                        const FdOptions& options = {}) {
  return detail::compare(analytic.transpose(), numeric_gradient(f, x, options.step).transpose(), options,
                         "gradient");
}

/// Numeric gradient with respect to parameters that live inside an object (a learner's
/// weight matrix seen through Eigen::Map): each entry of `parameters` is perturbed in
/// place, `loss()` (no arguments, returns double) is evaluated, and the entry is restored
/// bit for bit before the next one.
template <class Loss>
Eigen::VectorXd numeric_gradient_in_place(Eigen::Ref<Eigen::VectorXd> parameters, Loss&& loss, double step = 1e-6) {
  Eigen::VectorXd gradient(parameters.size());
  for (Eigen::Index i = 0; i < parameters.size(); ++i) {
    const double original = parameters(i);
    const double h = detail::representable_step(original, step);
    parameters(i) = original + h;
    const double f_plus = loss();
    parameters(i) = original - h;
    const double f_minus = loss();
    parameters(i) = original;
    gradient(i) = (f_plus - f_minus) / (2.0 * h);
  }
  return gradient;
}

/// Checks `analytic` against numeric_gradient_in_place(parameters, loss).
template <class Loss>
FdReport check_gradient_in_place(Eigen::Ref<Eigen::VectorXd> parameters, Loss&& loss,
                                 const Eigen::VectorXd& analytic, const FdOptions& options = {}) {
  return detail::compare(analytic.transpose(), numeric_gradient_in_place(parameters, loss, options.step).transpose(),
                         options, "gradient");
}

}  // namespace colearn::test

/// Catch2: records the report's description and checks that it passed.
#define COLEARN_CHECK_FD(report_expr)                    \
  do {                                                   \
    const ::colearn::test::FdReport& fd_report_ = (report_expr); \
    INFO(fd_report_.describe());                         \
    CHECK(fd_report_.ok);                                \
  } while (false)

#define COLEARN_REQUIRE_FD(report_expr)                  \
  do {                                                   \
    const ::colearn::test::FdReport& fd_report_ = (report_expr); \
    INFO(fd_report_.describe());                         \
    REQUIRE(fd_report_.ok);                              \
  } while (false)
