// The standard plots of a supervised run's metrics.csv (plots/accuracy.png, gains.png,
// errors.png), drawn with plot_csv_columns.
#pragma once

#include <string>
#include <vector>

namespace colearn::host::run {

class RunFolder;

/// Draws whichever plots the columns of `<folder>/<csv>` allow (nothing if it is absent
/// or has no rows); returns the problems (empty: all drawn). A missing gnuplot gives a
/// single problem and no plots.
std::vector<std::string> plot_metrics(const RunFolder& folder, const std::string& csv = "metrics.csv");

}  // namespace colearn::host::run
