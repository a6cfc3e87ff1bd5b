// The mean and sample standard deviation over seeds: one definition for sweep.csv, the
// report's groups and reference tables, and the study figures, so they never disagree.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace colearn::host::base {

struct MeanStd {
  double mean = NAN;
  double std = NAN;  // sample standard deviation (n - 1); NaN for fewer than 2 values
  std::size_t n = 0;
};

inline MeanStd mean_std(const std::vector<double>& xs) {
  MeanStd m;
  m.n = xs.size();
  if (xs.empty()) return m;
  double sum = 0;
  for (double x : xs) sum += x;
  m.mean = sum / static_cast<double>(xs.size());
  if (xs.size() > 1) {
    double squares = 0;
    for (double x : xs) squares += (x - m.mean) * (x - m.mean);
    m.std = std::sqrt(squares / static_cast<double>(xs.size() - 1));
  }
  return m;
}

}  // namespace colearn::host::base
