// Checks every activation plugin must pass (Catch2 assertions inside), shared by the
// tests in plugins/activation/*/ and usable for any new activation:
// derivative against central differences, float agrees with double, aliasing, the
// slope bound is the true sup, extreme inputs stay finite without FP overflow, sizes.
#pragma once

#include <cfenv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include <Eigen/Core>
#include <catch2/catch.hpp>

#include "colearn/activation.hpp"
#include "colearn/error.hpp"
#include "colearn/random.hpp"
#include "finite_difference.hpp"

namespace colearn::test {

/// Uniform in [0, 1) from the top 53 bits of one mt19937_64 draw: the same numbers on
/// every standard library (std::uniform_real_distribution is not specified bit for bit).

/// n points uniform in [lo, hi) from `seed`, each at least `avoid_radius` away from 0
/// (keeps central differences off a kink at 0).
inline Eigen::VectorXd sample_points(Eigen::Index n, double lo, double hi, std::uint64_t seed,
                                     double avoid_radius = 0.0) {
  std::mt19937_64 rng(seed);
  Eigen::VectorXd z(n);
  for (Eigen::Index i = 0; i < n;) {
    const double v = lo + (hi - lo) * uniform01(rng);
    if (std::abs(v) < avoid_radius) continue;
    z(i++) = v;
  }
  return z;
}

/// sigma' against central differences of sigma, in double, at z.
inline void check_derivative_by_finite_differences(const Activation& act, const Eigen::VectorXd& z,
                                                   const FdOptions& options = {}) {
  auto value = [&act](const Eigen::VectorXd& in, Eigen::VectorXd& out) {
    act.value(in, out);
  };
  auto derivative = [&act](const Eigen::VectorXd& in, const Eigen::VectorXd& s, Eigen::VectorXd& ds) {
    act.derivative(in, s, ds);
  };
  INFO(act.describe());
  COLEARN_CHECK_FD(check_elementwise_derivative(value, derivative, z, options));
}

/// The float path agrees with the double path on the same (float-representable) inputs to
/// `tolerance` * max(1, |value|), for the value and the derivative.
inline void check_float_matches_double(const Activation& act, const Eigen::VectorXd& z_in, double tolerance = 2e-6) {
  const Eigen::VectorXf zf = z_in.cast<float>();
  const Eigen::VectorXd zd = zf.cast<double>();
  Eigen::VectorXf sf(zf.size()), dsf(zf.size());
  Eigen::VectorXd sd(zd.size()), dsd(zd.size());
  act.value(zf, sf);
  act.value(zd, sd);
  act.derivative(zf, sf, dsf);
  act.derivative(zd, sd, dsd);
  double worst_value = 0.0, worst_derivative = 0.0;
  for (Eigen::Index i = 0; i < zd.size(); ++i) {
    worst_value = std::max(worst_value, std::abs(sf(i) - sd(i)) / std::max(1.0, std::abs(sd(i))));
    worst_derivative = std::max(worst_derivative, std::abs(dsf(i) - dsd(i)) / std::max(1.0, std::abs(dsd(i))));
  }
  INFO(act.describe() << ": worst float/double difference, value " << worst_value << ", derivative "
                      << worst_derivative << " (tolerance " << tolerance << ")");
  CHECK(worst_value <= tolerance);
  CHECK(worst_derivative <= tolerance);
}

/// value(z, z) and derivative(.., ds aliasing s or z) give the same bits as separate buffers.
template <class Scalar>
void check_aliasing_as(const Activation& act, const Eigen::VectorXd& z_in) {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  const Vector z = z_in.cast<Scalar>();
  Vector s(z.size()), ds(z.size());
  act.value(z, s);
  act.derivative(z, s, ds);

  Vector in_place = z;
  act.value(in_place, in_place);  // s aliases z
  CHECK((in_place.array() == s.array()).all());

  Vector ds_over_s = s;
  act.derivative(z, ds_over_s, ds_over_s);  // ds aliases s
  CHECK((ds_over_s.array() == ds.array()).all());

  Vector ds_over_z = z;
  act.derivative(ds_over_z, s, ds_over_z);  // ds aliases z
  CHECK((ds_over_z.array() == ds.array()).all());
}

inline void check_aliasing(const Activation& act, const Eigen::VectorXd& z) {
  INFO(act.describe());
  check_aliasing_as<float>(act, z);
  check_aliasing_as<double>(act, z);
}

/// slope_bound() is sup |sigma'|: no sampled |sigma'(z)| exceeds it, and the largest one
/// reaches it to 1e-9 (samples: a fine grid over [-60, 60] with 0 on it, plus random).
inline void check_slope_bound_is_sup(const Activation& act) {
  const Eigen::Index grid = 240001;  // step 5e-4, hits z = 0 exactly
  Eigen::VectorXd z(grid + 10000);
  z.head(grid) = Eigen::VectorXd::LinSpaced(grid, -60.0, 60.0);
  z(grid / 2) = 0.0;
  z.tail(10000) = sample_points(10000, -1e3, 1e3, 7);
  Eigen::VectorXd s(z.size()), ds(z.size());
  act.value(z, s);
  act.derivative(z, s, ds);
  const double largest = ds.cwiseAbs().maxCoeff();
  const double bound = act.slope_bound();
  INFO(act.describe() << ": slope_bound " << bound << ", largest sampled |sigma'| " << largest);
  CHECK(largest <= bound);
  CHECK(largest >= bound * (1.0 - 1e-9));
}

/// Huge and infinite-free extreme inputs give finite values and derivatives, and raise
/// neither FE_OVERFLOW nor FE_INVALID (no exp overflow inside).
template <class Scalar>
void check_extremes_as(const Activation& act) {
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  const Scalar big = std::numeric_limits<Scalar>::max();
  Vector z(10);
  z << -big, Scalar(-1e30), Scalar(-1e3), Scalar(-100), Scalar(-50), Scalar(50), Scalar(100), Scalar(1e3),
      Scalar(1e30), big;
  Vector s(z.size()), ds(z.size());
  std::feclearexcept(FE_ALL_EXCEPT);
  act.value(z, s);
  act.derivative(z, s, ds);
  const bool overflow = std::fetestexcept(FE_OVERFLOW) != 0;
  const bool invalid = std::fetestexcept(FE_INVALID) != 0;
  INFO(act.describe() << " (" << sizeof(Scalar) * 8 << "-bit): z = " << z.transpose() << "\ns = " << s.transpose()
                      << "\nds = " << ds.transpose());
  CHECK(s.allFinite());
  CHECK(ds.allFinite());
  CHECK_FALSE(overflow);
  CHECK_FALSE(invalid);
}

inline void check_extremes(const Activation& act) {
  check_extremes_as<float>(act);
  check_extremes_as<double>(act);
}

/// Mismatched sizes are refused with colearn::Error naming the argument, not UB.
inline void check_size_mismatch_refused(const Activation& act) {
  Eigen::VectorXd z = Eigen::VectorXd::Zero(3), s_short(2), ds(3);
  CHECK_THROWS_WITH(act.value(z, s_short), Catch::Contains("expected 3, got 2"));
  Eigen::VectorXd s(3);
  act.value(z, s);
  Eigen::VectorXd ds_short(2);
  CHECK_THROWS_AS(act.derivative(z, s, ds_short), Error);
}

/// All of the above over `z` (which must stay away from any kink by more than the FD step).
inline void check_activation_contract(const Activation& act, const Eigen::VectorXd& z) {
  check_derivative_by_finite_differences(act, z);
  check_float_matches_double(act, z);
  check_aliasing(act, z);
  check_slope_bound_is_sup(act);
  check_extremes(act);
  check_size_mismatch_refused(act);
}

}  // namespace colearn::test
