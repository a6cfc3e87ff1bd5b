// A study's figures from its runs (study_figures.hpp): `cells` averages each cell's
// completed seeds, `trace` draws chosen runs' tables. What a figure selects was checked
// against the sweep when the experiment was read (figure_settings.cpp).
#include "host/run/plots/study_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "host/base/statistics.hpp"
#include "host/config/suggest.hpp"
#include "host/run/plots/chart_plots.hpp"

namespace colearn::host::run {

namespace fs = std::filesystem;

namespace {

bool selected(const StudyRun& run, const config::FigureSpec& figure) {
  for (const auto& selection : figure.select) {
    const std::string& key = selection.first;
    const std::vector<std::string>& texts = selection.second;
    const auto value = std::find_if(run.values.begin(), run.values.end(), [&](const auto& v) { return v.first == key; });
    if (value == run.values.end()) return false;
    const std::vector<std::string>& names = value->second.names;
    if (std::none_of(texts.begin(), texts.end(),
                     [&](const std::string& t) { return std::find(names.begin(), names.end(), t) != names.end(); }))
      return false;
  }
  return true;
}

/// The axes (grid keys and seed, `skip_seed` leaving it out) whose shown values differ
/// among `runs`: what tells a category or a curve from the others.
std::vector<std::string> differing_axes(const std::vector<const StudyRun*>& runs, bool skip_seed) {
  std::vector<std::string> keys;
  if (runs.empty()) return keys;
  for (std::size_t k = 0; k < runs.front()->values.size(); ++k) {
    const std::string& key = runs.front()->values[k].first;
    if (skip_seed && key == "seed") continue;
    std::set<std::string> shown;
    for (const StudyRun* r : runs)
      if (k < r->values.size()) shown.insert(r->values[k].second.shown);
    if (shown.size() > 1) keys.push_back(key);
  }
  return keys;
}

/// A value that says what it is by itself (a name such as sigmoid or latency1), rather than
/// a number or a boolean that needs its key beside it.
bool names_itself(const std::string& value) {
  if (value == "true" || value == "false" || value.empty()) return false;
  char* end = nullptr;
  std::strtod(value.c_str(), &end);
  return *end != '\0';
}

/// `run`'s values of `keys`: "sigmoid / latency1" (a category), or for a legend the same
/// with the key's last part before a number or boolean ("sigmoid / l0=0.05").
std::string shown_values(const StudyRun& run, const std::vector<std::string>& keys, bool legend) {
  std::vector<std::string> parts;
  for (const std::string& key : keys)
    for (const auto& [k, value] : run.values)
      if (k == key) {
        const std::size_t dot = key.rfind('.');
        const std::string last = dot == std::string::npos ? key : key.substr(dot + 1);
        parts.push_back(!legend || names_itself(value.shown) ? value.shown : fmt::format("{}={}", last, value.shown));
      }
  return fmt::format("{}", fmt::join(parts, " / "));
}

std::string cells_figure(const config::FigureSpec& figure, const std::vector<const StudyRun*>& chosen,
                         const std::string& png) {
  // The cells in sweep order, each with its completed runs.
  std::vector<std::vector<const StudyRun*>> cells;
  std::vector<std::size_t> cell_ids;
  for (const StudyRun* run : chosen) {
    auto it = std::find(cell_ids.begin(), cell_ids.end(), run->cell);
    if (it == cell_ids.end()) {
      cell_ids.push_back(run->cell);
      cells.emplace_back();
      it = cell_ids.end() - 1;
    }
    cells[static_cast<std::size_t>(it - cell_ids.begin())].push_back(run);
  }
  BarChart chart;
  chart.title = figure.title;
  chart.x_label = figure.x_label;
  chart.y_label = figure.y_label;
  chart.log_y = figure.log_y;
  chart.y_lines = figure.lines;
  const std::vector<std::string> keys = differing_axes(chosen, true);
  for (const auto& runs : cells) chart.categories.push_back(keys.empty() ? "all" : shown_values(*runs.front(), keys, false));
  std::set<std::string> every_measure;
  for (const StudyRun* run : chosen)
    for (const auto& [name, _] : run->finals) every_measure.insert(name);
  for (const std::string& measure : figure.measures) {
    if (!every_measure.count(measure)) {
      const std::vector<std::string> known(every_measure.begin(), every_measure.end());
      return fmt::format("no run of it has the measure '{}'{}", measure, config::did_you_mean(measure, known));
    }
    BarSeries series{measure, {}, {}};
    for (const auto& runs : cells) {
      std::vector<double> xs;
      for (const StudyRun* run : runs)
        if (const auto f = run->finals.find(measure); run->completed && f != run->finals.end())
          xs.push_back(f->second * figure.scale);
      const base::MeanStd m = base::mean_std(xs);  // as sweep.csv
      series.values.push_back(m.mean);
      series.errors.push_back(m.std);
    }
    chart.series.push_back(std::move(series));
  }
  return plot_bars(chart, png);
}

std::string trace_figure(const config::FigureSpec& figure, const std::vector<const StudyRun*>& chosen,
                         const std::string& png) {
  TraceFigure trace;
  trace.title = figure.title;
  trace.x_label = figure.x_label;
  trace.x_column = figure.x;
  trace.y_lines = figure.lines;
  const std::vector<std::string> keys = differing_axes(chosen, false);
  for (const config::FigurePanel& p : figure.panels) {
    TracePanel panel{p.title, p.y_label, p.log_y, {}};
    for (const StudyRun* run : chosen) {
      std::error_code ec;
      if (!fs::is_regular_file(fs::path(run->folder) / p.table, ec)) continue;  // a run that failed before it
      // What tells the runs apart; a run alone needs no legend, several alike their folders.
      std::string title = shown_values(*run, keys, true);
      if (title.empty() && chosen.size() > 1) title = fs::path(run->folder).filename().string();
      panel.curves.push_back({(fs::path(run->folder) / p.table).string(), p.column, p.scale, title});
    }
    if (panel.curves.empty()) return fmt::format("none of the {} run(s) it selects wrote {}", chosen.size(), p.table);
    trace.panels.push_back(std::move(panel));
  }
  return plot_traces(trace, png);
}

}  // namespace

std::vector<std::string> draw_study_figures(const std::vector<config::FigureSpec>& figures,
                                            const std::vector<StudyRun>& runs, const std::string& folder) {
  std::vector<std::string> problems;
  for (const config::FigureSpec& figure : figures) {
    std::vector<const StudyRun*> chosen;
    for (const StudyRun& run : runs)
      if (selected(run, figure)) chosen.push_back(&run);
    std::string problem;
    const std::string png = (fs::path(folder) / "figures" / (figure.name + ".png")).string();
    if (chosen.empty()) problem = "no run has the values it selects";
    else if (figure.kind == "cells") problem = cells_figure(figure, chosen, png);
    else problem = trace_figure(figure, chosen, png);
    if (!problem.empty()) problems.push_back(fmt::format("figure '{}': {}", figure.name, problem));
  }
  return problems;
}

}  // namespace colearn::host::run
