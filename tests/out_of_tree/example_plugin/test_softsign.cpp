// Known values and a central-difference check of the derivative (step 1e-6, tolerance 1e-8).
#include <cmath>
#include <cstdio>

#include "softsign.hpp"

int main() {
  const softsign::Softsign activation(colearn::make_params(softsign::softsign_params(), {}), {});
  Eigen::VectorXd z(5), s(5), ds(5);
  z << -3.0, -0.5, 0.0, 1.0, 4.0;
  activation.value(z, s);
  activation.derivative(z, s, ds);
  int failures = 0;
  const double expected[] = {-0.75, -1.0 / 3.0, 0.0, 0.5, 0.8};
  for (int i = 0; i < 5; ++i) {
    if (std::abs(s(i) - expected[i]) > 1e-15) {
      std::printf("softsign(%g) = %.17g, expected %.17g\n", z(i), s(i), expected[i]);
      ++failures;
    }
    const double h = 1e-6, zi = z(i);
    const double numeric = ((zi + h) / (1 + std::abs(zi + h)) - (zi - h) / (1 + std::abs(zi - h))) / (2 * h);
    if (zi != 0.0 && std::abs(ds(i) - numeric) > 1e-8) {  // |z| is not differentiable at 0
      std::printf("softsign'(%g) = %.17g, central difference %.17g\n", zi, ds(i), numeric);
      ++failures;
    }
  }
  if (ds(2) != 1.0 || activation.slope_bound() != 1.0) ++failures;
  std::printf("%s\n", failures == 0 ? "test_softsign: ok" : "test_softsign: FAILED");
  return failures == 0 ? 0 : 1;
}
