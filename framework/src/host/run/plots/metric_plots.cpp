#include "host/run/plots/metric_plots.hpp"

#include <fstream>
#include <sstream>

#include "host/run/plots/plots.hpp"
#include "host/run/files/run_folder.hpp"

namespace colearn::host::run {

namespace {
bool starts_with(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }

struct Columns {
  std::vector<std::string> names;
  bool has_column(const std::string& name) const {
    for (const auto& n : names)
      if (n == name) return true;
    return false;
  }
};

/// Suffixes x of the columns named `prefix` + x, in table order.
std::vector<std::string> suffixes(const Columns& table, const std::string& prefix) {
  std::vector<std::string> out;
  for (const auto& c : table.names)
    if (starts_with(c, prefix)) out.push_back(c.substr(prefix.size()));
  return out;
}
}  // namespace

std::vector<std::string> plot_metrics(const RunFolder& folder, const std::string& csv) {
  std::vector<std::string> problems;
  std::ifstream in(folder.file(csv));
  std::string header, first_row;
  if (!std::getline(in, header) || !std::getline(in, first_row)) return problems;  // nothing to plot
  Columns table;
  std::stringstream fields(header);
  for (std::string field; std::getline(fields, field, ',');) table.names.push_back(field);
  if (!gnuplot_available()) return {"gnuplot (with the pngcairo terminal) was not found on PATH: no plots"};
  auto draw = [&](PlotRequest request) {
    if (request.series.empty()) return;
    request.csv = csv;
    request.x_column = "epoch";
    request.x_label = "epoch";
    const std::string problem = plot_csv_columns(folder, request);
    if (!problem.empty()) problems.push_back(problem);
  };

  PlotRequest accuracy{};
  accuracy.title = "accuracy per epoch (test solid, train dashed)";
  accuracy.y_label = "accuracy";
  accuracy.png = "plots/accuracy.png";
  for (const std::string& o : suffixes(table, "test_acc_")) {
    accuracy.series.push_back({"test_acc_" + o, "test " + o, false});
    if (table.has_column("train_acc_" + o)) accuracy.series.push_back({"train_acc_" + o, "train " + o, true});
  }
  draw(accuracy);

  PlotRequest gains{};
  gains.title = "gain used (solid) vs its convergence bound (dashed)";
  gains.y_label = "gain";
  gains.png = "plots/gains.png";
  gains.log_y = true;
  for (const std::string& x : suffixes(table, "gain_")) {
    if (starts_with(x, "bound_") || !table.has_column("gain_bound_" + x)) continue;
    gains.series.push_back({"gain_" + x, "gain " + x, false});
    gains.series.push_back({"gain_bound_" + x, "bound " + x, true});
  }
  draw(gains);

  PlotRequest errors{};
  errors.title = "mean squared error per epoch (train solid, test dashed)";
  errors.y_label = "MSE";
  errors.png = "plots/errors.png";
  errors.log_y = true;
  for (const std::string& o : suffixes(table, "train_mse_")) {
    errors.series.push_back({"train_mse_" + o, "train " + o, false});
    if (table.has_column("test_mse_" + o)) errors.series.push_back({"test_mse_" + o, "test " + o, true});
  }
  draw(errors);
  return problems;
}

}  // namespace colearn::host::run
