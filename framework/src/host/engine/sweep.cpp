// Sweeps: expansion of grid x seeds, a thread pool over points, sweep.csv / sweep.md.
#include "host/engine/sweep.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <set>
#include <thread>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "colearn/error.hpp"
#include "host/config/limits.hpp"
#include "host/config/node.hpp"
#include "host/config/resolve.hpp"
#include "host/run/console/interrupt.hpp"
#include "host/run/files/metrics_table.hpp"
#include "host/run/files/run_folder.hpp"
#include "host/run/files/run_log.hpp"

namespace colearn::host::run {

namespace {

std::string value_text(const config::Node& node) {
  if (node.is_scalar()) return node.scalar;
  std::string text = config::to_yaml(node);
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

config::Node seed_node(std::uint64_t seed, const config::SourceLocation& where) {
  config::Node node;
  node.kind = config::Node::Kind::Scalar;
  node.scalar = std::to_string(seed);
  node.where = where;
  return node;
}

}  // namespace

namespace {
/// Position of `value` in grid axis `axis`.
std::size_t axis_position(const config::Sweep& sweep, std::size_t axis, const config::Node& value) {
  const auto& values = sweep.grid[axis].second;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (values[i] == value) return i;
  return values.size();
}
}  // namespace

std::string axis_label(const config::Sweep& sweep, std::size_t axis, std::size_t value) {
  const auto it = sweep.labels.find(sweep.grid[axis].first);
  return it == sweep.labels.end() || value >= it->second.size() ? std::string() : it->second[value];
}

std::vector<SweepPoint> sweep_points(const config::Experiment& experiment) {
  const auto& grid = experiment.sweep.grid;
  const bool seed_axis = !experiment.sweep.seeds.empty();
  const std::vector<std::uint64_t> seeds = seed_axis ? experiment.sweep.seeds : std::vector<std::uint64_t>{experiment.seed};
  // parse_experiment refused larger sweeps; an Experiment made in code is checked here,
  // before anything is allocated for its points.
  std::size_t cells = 1;
  for (const auto& axis : grid) {
    if (axis.second.empty() || axis.second.size() > config::limits::kMaxSweepPoints / cells)
      throw Error(fmt::format("sweep: more than {} points, or an empty axis ({})", config::limits::kMaxSweepPoints,
                              config::limits::excerpt(axis.first)));
    cells *= axis.second.size();
  }
  if (seeds.size() > config::limits::kMaxSweepPoints / cells)
    throw Error(fmt::format("sweep: more than {} points", config::limits::kMaxSweepPoints));
  const std::size_t total = cells * seeds.size();
  const int width = std::max<int>(3, static_cast<int>(std::to_string(total).size()));

  std::vector<SweepPoint> points;
  points.reserve(total);
  for (std::size_t cell = 0; cell < cells; ++cell) {
    // Mixed radix, last axis fastest: the grid in reading order.
    std::vector<std::size_t> index(grid.size());
    std::size_t rest = cell;
    for (std::size_t k = grid.size(); k-- > 0;) {
      index[k] = rest % grid[k].second.size();
      rest /= grid[k].second.size();
    }
    std::vector<std::string> parts, short_parts;
    std::vector<std::pair<std::string, config::Node>> values;
    for (std::size_t k = 0; k < grid.size(); ++k) {
      const config::Node& v = grid[k].second[index[k]];
      values.emplace_back(grid[k].first, v);
      const std::string label = axis_label(experiment.sweep, k, index[k]);
      parts.push_back(grid[k].first + "=" + (label.empty() ? value_text(v) : label));
      // A map or list value without a label is named by its position in the axis in folder
      // names (its text is in the point's config.yaml and the sweep table).
      short_parts.push_back(grid[k].first + "=" +
                            (!label.empty() ? label : v.is_scalar() ? v.scalar : fmt::format("#{}", index[k] + 1)));
    }
    const std::string cell_label = parts.empty() ? "(all)" : fmt::format("{}", fmt::join(parts, " "));
    for (std::uint64_t seed : seeds) {
      SweepPoint point;
      point.values = values;
      point.cell = cell;
      point.cell_label = cell_label;
      std::vector<std::string> name_parts = short_parts;
      if (seed_axis) {
        point.values.emplace_back("seed", seed_node(seed, experiment.sweep.where));
        name_parts.push_back(fmt::format("seed={}", seed));
      }
      point.name = safe_file_name(
          fmt::format("{:0{}}-{}", points.size() + 1, width, fmt::join(name_parts, "-")), 120);
      points.push_back(std::move(point));
    }
  }
  return points;
}

config::Experiment point_experiment(const config::Experiment& experiment, const SweepPoint& point) {
  // The root without its `sweep:` (which may hold thousands of values): copied per point.
  const config::Node& resolved = experiment.resolved;
  config::Node base;
  base.kind = resolved.kind;
  base.where = resolved.where;
  base.scalar = resolved.scalar;
  base.quoted = resolved.quoted;
  base.items = resolved.items;
  for (std::size_t i = 0; i < resolved.entries.size(); ++i) {
    if (resolved.entries[i].first == "sweep") continue;
    base.entries.push_back(resolved.entries[i]);
    base.key_where.push_back(i < resolved.key_where.size() ? resolved.key_where[i] : resolved.where);
  }
  config::Node root = config::with_values(base, point.values);
  config::Experiment parsed = config::parse_experiment(root, experiment.file);
  parsed.resolved = root;
  return parsed;
}

namespace {

struct CellStats {
  std::string label;
  std::vector<std::string> values;  // one per grid axis
  std::size_t runs = 0;
  std::map<RunStatus, std::size_t> statuses;
  std::map<std::string, std::vector<double>> finals;  // completed runs only, in seed order
};

struct MeanStd {
  double mean = NAN, std = NAN;
  std::size_t n = 0;
};

MeanStd mean_std(const std::vector<double>& xs) {
  MeanStd m;
  m.n = xs.size();
  if (xs.empty()) return m;
  double sum = 0;
  for (double x : xs) sum += x;
  m.mean = sum / static_cast<double>(xs.size());
  if (xs.size() > 1) {
    double sq = 0;
    for (double x : xs) sq += (x - m.mean) * (x - m.mean);
    m.std = std::sqrt(sq / static_cast<double>(xs.size() - 1));  // sample standard deviation
  }
  return m;
}

const RunStatus kStatuses[] = {RunStatus::Completed, RunStatus::Diverged, RunStatus::Failed, RunStatus::Interrupted};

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
  outcome.exit_code = counts[RunStatus::Interrupted] ? 130 : counts[RunStatus::Failed] ? 1 : 0;
  return outcome;
}

}  // namespace

std::pair<std::string, int> run_sweep(const config::Experiment& experiment, const PluginRegistry& registry,
                                      const std::string& parent, const RunOptions& options) {
  const std::vector<SweepPoint> points = sweep_points(experiment);

  const RunFolder folder(create_unique_folder(
      parent, fmt::format("{}-{}-sweep", timestamp_for_folder(), safe_file_name(experiment.name))));
  folder.write_file_atomic("config.yaml", config::to_yaml(config::with_plugin_defaults(experiment, registry)));
  RunLog log;
  log.open(folder.file("sweep.log"), false);
  const std::size_t jobs = static_cast<std::size_t>(std::max(1, options.jobs));
  log.info("sweep '{}': {} point(s), {} at a time", experiment.name, points.size(), std::min(jobs, points.size()));

  std::vector<RunResult> results(points.size());
  std::atomic<std::size_t> next{0};
  std::mutex console;
  std::size_t finished = 0;
  const std::atomic<bool>& interrupted = interrupt_flag();
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= points.size()) return;
      if (interrupted.load()) {
        results[i].status = RunStatus::Interrupted;
        results[i].message = "not started: the sweep was interrupted";
        continue;
      }
      try {
        // Made when it runs (validate_experiment checked it): only `jobs` configurations in memory.
        results[i] = run_one(point_experiment(experiment, points[i]), registry, folder.path(), points[i].name, false,
                             interrupted);
      } catch (const std::exception& error) {  // e.g. the folder could not be created
        results[i].status = RunStatus::Failed;
        results[i].message = error.what();
      }
      std::lock_guard<std::mutex> lock(console);
      ++finished;
      std::string metrics;
      for (const auto& [name, value] : results[i].final_metrics)
        if (name.rfind("test_", 0) == 0) metrics += fmt::format(" {}={:.4g}", name, value);
      const std::size_t warnings = results[i].warnings.size();
      const std::string line =
          fmt::format("[{}/{}] {} {}{} ({:.1f} s){}{}", finished, points.size(), to_string(results[i].status),
                      points[i].name, metrics, results[i].seconds,
                      warnings ? fmt::format(" ({} warning{}: {})", warnings, warnings > 1 ? "s" : "",
                                             results[i].warnings.front())
                               : std::string(),
                      results[i].message.empty() ? "" : ": " + results[i].message);
      log.info(line);
      if (!options.quiet) fmt::print(stderr, "colearn: {}\n", line);
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < std::min(jobs, points.size()); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();

  std::vector<CellStats> cells;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const SweepPoint& p = points[i];
    if (p.cell >= cells.size()) {
      cells.resize(p.cell + 1);
      cells[p.cell].label = p.cell_label;
      for (std::size_t k = 0; k < experiment.sweep.grid.size(); ++k) {
        const std::string label = axis_label(experiment.sweep, k, axis_position(experiment.sweep, k, p.values[k].second));
        cells[p.cell].values.push_back(label.empty() ? value_text(p.values[k].second) : label);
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
  write_tables(folder, experiment, cells, headline);

  const SweepOutcome outcome = sweep_outcome(points, results);
  log.info("sweep finished: {}", outcome.counts);
  if (!outcome.first_problem.empty()) log.warn(outcome.first_problem);
  // A sweep whose points did not all complete says so even with --quiet: the table alone
  // would hide that (a failed point only shows as a missing seed in sweep.md).
  if (!options.quiet || !outcome.all_completed) {
    fmt::print(stderr, "colearn: sweep finished: {}\n", outcome.counts);
    if (!outcome.first_problem.empty()) fmt::print(stderr, "colearn: {}\n", outcome.first_problem);
  }
  return {folder.path(), outcome.exit_code};
}

}  // namespace colearn::host::run
