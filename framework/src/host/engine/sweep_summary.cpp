// The end of a sweep (sweep_summary.hpp): its tables, figures, page and outcome.
#include "host/engine/sweep_summary.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "host/base/statistics.hpp"
#include "host/config/resolve.hpp"
#include "host/report/report.hpp"
#include "host/run/console/interrupt.hpp"
#include "host/run/files/metrics_table.hpp"
#include "host/run/files/run_state.hpp"
#include "host/run/plots/study_figures.hpp"

namespace colearn::host::run {

namespace {

struct CellStats {
  std::string label;
  std::vector<std::string> values;  // one per grid axis
  std::size_t runs = 0;
  std::map<RunStatus, std::size_t> statuses;
  std::map<std::string, std::vector<double>> finals;  // completed runs only, in seed order
};

using base::MeanStd;
using base::mean_std;

const RunStatus kStatuses[] = {RunStatus::Completed, RunStatus::Diverged, RunStatus::Failed, RunStatus::Interrupted,
                               RunStatus::Preempted};

/// sweep.csv holds every metric; sweep.md the headline ones (every metric if no run declared any).
void write_tables(const RunFolder& folder, const config::Experiment& experiment, const std::vector<CellStats>& cells,
                  const std::vector<std::string>& headline) {
  std::set<std::string> metric_names;
  for (const auto& c : cells)
    for (const auto& [name, _] : c.finals) metric_names.insert(name);
  std::vector<std::string> md_metrics;
  for (const std::string& h : headline)
    if (metric_names.count(h)) md_metrics.push_back(h);
  if (md_metrics.empty()) md_metrics.assign(metric_names.begin(), metric_names.end());

  std::vector<std::string> header{"cell"};
  for (const auto& axis : experiment.sweep.grid) header.push_back(axis.first);
  header.push_back("runs");
  for (RunStatus s : kStatuses) header.push_back(to_string(s));
  for (const auto& m : metric_names) {
    header.push_back(m + "_mean");
    header.push_back(m + "_std");
    header.push_back(m + "_n");
  }
  MetricsTable csv(header);
  std::string md = fmt::format("# Sweep {}\n\n{} grid cell(s); mean ± sample std (n) over the completed seeds.\n\n",
                               experiment.name, cells.size());
  std::vector<std::string> md_header{"cell"};
  for (const auto& axis : experiment.sweep.grid) md_header.push_back(axis.first);
  md_header.push_back("runs");
  md_header.push_back("status");
  for (const auto& m : md_metrics) md_header.push_back(m);
  md += fmt::format("| {} |\n|{}\n", fmt::join(md_header, " | "), [&] {
    std::string s;
    for (std::size_t i = 0; i < md_header.size(); ++i) s += "---|";
    return s;
  }());

  for (std::size_t i = 0; i < cells.size(); ++i) {
    const CellStats& c = cells[i];
    std::vector<MetricsTable::Cell> row{static_cast<double>(i + 1)};
    std::vector<std::string> md_row{std::to_string(i + 1)};
    for (const auto& v : c.values) {
      row.emplace_back(v);
      md_row.push_back(v);
    }
    row.emplace_back(static_cast<double>(c.runs));
    md_row.push_back(std::to_string(c.runs));
    std::vector<std::string> status_parts;
    for (RunStatus s : kStatuses) {
      const auto it = c.statuses.find(s);
      const std::size_t count = it == c.statuses.end() ? 0 : it->second;
      row.emplace_back(static_cast<double>(count));
      if (count) status_parts.push_back(fmt::format("{} {}", count, to_string(s)));
    }
    md_row.push_back(fmt::format("{}", fmt::join(status_parts, ", ")));
    for (const auto& m : metric_names) {
      const auto it = c.finals.find(m);
      const MeanStd ms = it == c.finals.end() ? MeanStd{} : mean_std(it->second);
      row.emplace_back(ms.mean);
      row.emplace_back(ms.std);
      row.emplace_back(static_cast<double>(ms.n));
    }
    for (const auto& m : md_metrics) {
      const auto it = c.finals.find(m);
      const MeanStd ms = it == c.finals.end() ? MeanStd{} : mean_std(it->second);
      if (ms.n == 0) md_row.push_back("");
      else if (ms.n == 1) md_row.push_back(fmt::format("{:.6g} (1)", ms.mean));
      else md_row.push_back(fmt::format("{:.6g} ± {:.3g} ({})", ms.mean, ms.std, ms.n));
    }
    csv.append(std::move(row));
    md += fmt::format("| {} |\n", fmt::join(md_row, " | "));
  }
  csv.write(folder, "sweep.csv");
  folder.write_file_atomic("sweep.md", md);
}

/// How a sweep ended, for the console, sweep.log and the exit code.
struct SweepOutcome {
  std::string counts;         // "120 point(s): 118 completed, 2 failed"
  std::string first_problem;  // the first point (in sweep order) that did not complete, and why
  bool all_completed = true;
  int exit_code = 0;          // 130 if any point was interrupted, else 1 if any failed, else 0
};

SweepOutcome sweep_outcome(const std::vector<SweepPoint>& points, const std::vector<RunResult>& results) {
  std::map<RunStatus, std::size_t> counts;
  SweepOutcome outcome;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const RunResult& r = results[i];
    ++counts[r.status];
    if (r.status == RunStatus::Completed || !outcome.first_problem.empty()) continue;
    outcome.first_problem = fmt::format("first point not completed: {} {}{}", points[i].name, to_string(r.status),
                                        r.message.empty() ? "" : ": " + r.message);
  }
  std::vector<std::string> count_text;
  for (RunStatus s : kStatuses)
    if (counts[s]) count_text.push_back(fmt::format("{} {}", counts[s], to_string(s)));
  outcome.counts = fmt::format("{} point(s): {}", results.size(), fmt::join(count_text, ", "));
  outcome.all_completed = counts[RunStatus::Completed] == results.size();
  outcome.exit_code = counts[RunStatus::Interrupted]  ? kInterruptedExitCode
                      : counts[RunStatus::Preempted] ? kPreemptedExitCode
                      : counts[RunStatus::Failed]    ? 1
                                                     : 0;
  return outcome;
}

}  // namespace

namespace {


/// The sweep's results page (report.html): its points grouped by the grid's keys, so each
/// cell's mean, std and n over the seeds. A page never fails a sweep: a problem is a warning
/// in sweep.log, and when the groups are what failed, the page is written without them.
void write_sweep_page(const SweepRun& s) {
  report::ReportOptions page;
  for (const auto& axis : s.experiment.sweep.grid) page.group_by.push_back(axis.first);
  for (int attempt = 0; attempt < 2; ++attempt) {
    try {
      report::write_html_report(page, s.folder.path());
      return;
    } catch (const std::exception& error) {
      s.log.warn("report.html{}: {}", page.group_by.empty() ? "" : " grouped by the grid", error.what());
    }
    if (page.group_by.empty()) return;
    page.group_by.clear();
  }
}

/// The sweep's `figures:` (those not of each run) from its points (run/plots/
/// study_figures.hpp), drawn whatever output.plots says (they were asked for by name); a
/// figure that cannot be drawn is a warning in sweep.log.
void draw_sweep_figures(const SweepRun& s, const std::vector<SweepPoint>& points, const std::vector<RunResult>& results) {
  std::vector<config::FigureSpec> figures;  // the sweep's own: each point drew its per-run ones
  for (const config::FigureSpec& f : s.experiment.figures)
    if (!f.per_run()) figures.push_back(f);
  if (figures.empty()) return;
  std::vector<StudyRun> runs;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const SweepPoint& p = points[i];
    StudyRun run;
    run.folder = results[i].folder.empty() ? s.folder.file(p.name) : results[i].folder;
    run.cell = p.cell;
    run.completed = results[i].status == RunStatus::Completed;
    run.finals = results[i].final_metrics;
    for (std::size_t k = 0; k < p.values.size(); ++k) {
      const auto& [key, value] = p.values[k];
      const bool grid_axis = k < p.value_index.size();  // else the seed
      const std::string label = grid_axis ? axis_label(s.experiment.sweep, k, p.value_index[k]) : "";
      AxisValue axis{label.empty() ? axis_value_text(value) : label,
                     grid_axis ? config::axis_value_names(s.experiment.sweep, key, p.value_index[k], value)
                               : std::vector<std::string>{value.scalar}};
      run.values.emplace_back(key, std::move(axis));
    }
    runs.push_back(std::move(run));
  }
  for (const std::string& problem : draw_study_figures(figures, runs, s.folder.path()))
    s.log.warn("{}", problem);
}

}  // namespace

/// sweep.csv and sweep.md over every point, its figures, the outcome on the console and in
/// sweep.log; returns the exit code.
int finish_sweep(const SweepRun& s, const std::vector<SweepPoint>& points, const std::vector<RunResult>& results,
                 const RunOptions& options) {
  std::vector<CellStats> cells;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const SweepPoint& p = points[i];
    if (p.cell >= cells.size()) {
      cells.resize(p.cell + 1);
      cells[p.cell].label = p.cell_label;
      for (std::size_t k = 0; k < s.experiment.sweep.grid.size(); ++k) {
        const std::string label = axis_label(s.experiment.sweep, k, p.value_index[k]);
        cells[p.cell].values.push_back(label.empty() ? axis_value_text(p.values[k].second) : label);
      }
    }
    CellStats& c = cells[p.cell];
    ++c.runs;
    ++c.statuses[results[i].status];
    if (results[i].status == RunStatus::Completed)
      for (const auto& [name, value] : results[i].final_metrics) c.finals[name].push_back(value);
  }
  std::vector<std::string> headline;
  for (const RunResult& r : results)
    for (const std::string& h : r.headline)
      if (std::find(headline.begin(), headline.end(), h) == headline.end()) headline.push_back(h);
  write_tables(s.folder, s.experiment, cells, headline);
  draw_sweep_figures(s, points, results);
  write_sweep_page(s);

  const SweepOutcome outcome = sweep_outcome(points, results);
  s.log.info("sweep finished: {}", outcome.counts);
  if (!outcome.first_problem.empty()) s.log.warn(outcome.first_problem);
  // A sweep whose points did not all complete says so even with --quiet: the table alone
  // would hide that (a failed point only shows as a missing seed in sweep.md).
  if (!options.quiet || !outcome.all_completed) {
    fmt::print(stderr, "colearn: sweep finished: {}\n", outcome.counts);
    if (!outcome.first_problem.empty()) fmt::print(stderr, "colearn: {}\n", outcome.first_problem);
  }
  return outcome.exit_code;
}

}  // namespace colearn::host::run
