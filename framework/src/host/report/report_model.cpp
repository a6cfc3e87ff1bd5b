// The report's model: the runs read (collect_runs), the metric columns, each run's values
// at --at, groups, sorting. Everything a renderer shows is decided here; an option that
// matches nothing is an error naming what there is.
#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>

#include "colearn/error.hpp"
#include "host/base/csv_table.hpp"
#include "host/base/text.hpp"
#include "host/config/limits.hpp"
#include "host/base/statistics.hpp"
#include "host/report/report_parts.hpp"

namespace colearn::host::report {

const char* to_string(CertificateState state) {
  switch (state) {
    case CertificateState::Held: return "held";
    case CertificateState::Violated: return "violated";
    case CertificateState::Unchecked: return "unchecked";
    case CertificateState::None: return "none";
    case CertificateState::NotRecorded: return "not_recorded";
  }
  return "unknown";
}

namespace detail {

Report collect_runs(const ReportOptions& options, const LogRequest& log) {
  Discovery found = discover_runs(options.paths);
  Report report;
  report.notes = std::move(found.notes);
  report.at = options.at;
  ConfigColumns columns;
  std::vector<ConfigEntry> entries;
  report.runs.reserve(found.runs.size());
  for (const RunLocation& where : found.runs) {
    report.runs.push_back(read_run(where, log, entries));
    columns.add(entries);
  }
  report.keys = columns.differing();
  for (const std::string& key : options.group_by)
    if (!columns.known(key))
      throw Error(fmt::format("report: --group-by: '{}' is not a config key of these runs; keys that differ "
                              "between them: {}",
                              key, listed(report.keys)));
  std::vector<std::string> shown = report.keys;
  shown.insert(shown.end(), options.group_by.begin(), options.group_by.end());
  columns.fill(report.runs, shown);
  std::set<std::string> seen;
  for (const ReportRun& run : report.runs)
    for (const Certificate& c : run.certificates)
      if (seen.insert(c.name).second) report.certificates.push_back(c.name);
  return report;
}

}  // namespace detail

namespace {

using detail::listed;

/// The --at choice, parsed once.
struct AtChoice {
  ValueSource source = ValueSource::Final;  // Final: "last" (LastLogged for a run that did not finish)
  double epoch = 0;
};

AtChoice parse_at(const std::string& text) {
  AtChoice at;
  if (text == "last") return at;
  if (text == "best") at.source = ValueSource::Best;
  else if (text == "min") at.source = ValueSource::Min;
  else if (text == "max") at.source = ValueSource::Max;
  else if (text.rfind("epoch=", 0) == 0) {
    at.source = ValueSource::Epoch;
    const std::string n = text.substr(6);
    const bool digits = !n.empty() && n.size() <= 15 && std::all_of(n.begin(), n.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (!digits)
      throw Error(fmt::format("report: --at epoch=N: expected an epoch number >= 0, got '{}'",
                              config::limits::excerpt(n)));
    at.epoch = std::stod(n);
  } else {
    throw Error(fmt::format("report: --at: expected last, best, min, max or epoch=N, got '{}'",
                            config::limits::excerpt(text)));
  }
  return at;
}

bool finished(const ReportRun& run) { return run.status == "completed" || run.status == "diverged"; }

using base::starts_with;

/// A run's best values: its summary's; for a run that did not finish, those of its logged
/// epochs, as a run records them (max accuracy, min MSE).
std::map<std::string, double> best_of(const ReportRun& run) {
  if (!run.best.empty() || finished(run)) return run.best;
  std::map<std::string, double> best;
  for (const auto& [name, v] : run.logged.max)
    if (name.find("_acc_") != std::string::npos) best[name] = v;
  for (const auto& [name, v] : run.logged.min)
    if (name.find("_mse_") != std::string::npos) best[name] = v;
  return best;
}

/// A row of the table: where the run's values come from, and the values by name.
struct RunValues {
  ValueSource source = ValueSource::Nothing;
  double epoch = kNoValue;
  std::map<std::string, double> values;
};

RunValues values_at(const ReportRun& run, const AtChoice& at) {
  RunValues v;
  const auto epoch_in = [](const std::map<std::string, double>& values) {
    const auto it = values.find("epoch");
    return it == values.end() ? kNoValue : it->second;
  };
  switch (at.source) {
    case ValueSource::Final:
      if (finished(run)) {
        v = {ValueSource::Final, epoch_in(run.finals), run.finals};
      } else {  // its last logged epoch, under what its summary recorded
        v.values = run.logged.last;
        for (const auto& [name, value] : run.finals) v.values[name] = value;
        v.epoch = std::isfinite(run.logged.last_evaluated_epoch) ? run.logged.last_evaluated_epoch : epoch_in(run.finals);
        v.source = v.values.empty() ? ValueSource::Nothing : ValueSource::LastLogged;
      }
      return v;
    case ValueSource::Best: v = {ValueSource::Best, kNoValue, best_of(run)}; break;
    case ValueSource::Min: v = {ValueSource::Min, kNoValue, run.logged.min}; break;
    case ValueSource::Max: v = {ValueSource::Max, kNoValue, run.logged.max}; break;
    case ValueSource::Epoch: v = {ValueSource::Epoch, at.epoch, run.logged.at_epoch}; break;
    default: break;
  }
  if (v.values.empty()) v.source = ValueSource::Nothing;
  return v;
}

/// '*' matches any text (possibly empty); everything else literally.
bool glob_match(const std::string& pattern, const std::string& text) {
  std::size_t p = 0, t = 0, star = std::string::npos, resume = 0;
  while (t < text.size()) {
    if (p < pattern.size() && pattern[p] == text[t]) {
      ++p;
      ++t;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      resume = t;
    } else if (star != std::string::npos) {
      p = star + 1;
      t = ++resume;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

/// The metric columns: the headline ones (in the runs' headline order), or those asked
/// for, a pattern's matches in headline order and then by name.
std::vector<std::string> metric_columns(const std::vector<ReportRun>& runs, const std::vector<RunValues>& values,
                                        const std::vector<std::string>& wanted, const std::string& at) {
  std::set<std::string> available;
  for (const RunValues& v : values)
    for (const auto& entry : v.values) available.insert(entry.first);
  std::vector<std::string> headline;
  std::set<std::string> in_headline;
  for (const ReportRun& r : runs)
    for (const std::string& h : r.headline)
      if (in_headline.insert(h).second) headline.push_back(h);
  // Headline first, in its order; then the other metrics by name.
  std::vector<std::string> ordered;
  for (const std::string& h : headline)
    if (available.count(h)) ordered.push_back(h);
  for (const std::string& m : available)
    if (!in_headline.count(m)) ordered.push_back(m);

  std::vector<std::string> columns;
  std::set<std::string> chosen;
  const auto add = [&](const std::string& m) {
    if (chosen.insert(m).second) columns.push_back(m);
  };
  if (wanted.empty()) {
    for (const std::string& h : headline) add(h);
    if (columns.empty())  // no run declares a headline (older runs; none finished): their test metrics, else all
      for (const std::string& m : ordered)
        if (starts_with(m, "test_") || m.find("_test_") != std::string::npos) add(m);
    if (columns.empty())
      for (const std::string& m : ordered) add(m);
    return columns;
  }
  for (const std::string& w : wanted) {
    bool matched = false;
    for (const std::string& m : ordered)
      if (w == "all" || glob_match(w, m)) {
        add(m);
        matched = true;
      }
    if (!matched)
      throw Error(fmt::format("report: --metrics: '{}' matches no metric of these runs at --at {}; their metrics: {}",
                              config::limits::excerpt(w), at, listed(ordered)));
  }
  return columns;
}


/// --at epoch=N that no run logged, or --at min/max over runs without a metrics table: an
/// error saying which epochs the runs have.
void check_logged(const std::vector<ReportRun>& runs, const std::vector<RunValues>& values, const AtChoice& at,
                  const std::string& text) {
  if (at.source != ValueSource::Epoch && at.source != ValueSource::Min && at.source != ValueSource::Max) return;
  if (std::any_of(values.begin(), values.end(), [](const RunValues& v) { return v.source != ValueSource::Nothing; }))
    return;
  double first = INFINITY, last = -INFINITY;
  for (const ReportRun& r : runs) {
    if (r.logged.rows == 0) continue;
    first = std::min(first, r.logged.first_epoch);
    last = std::max(last, r.logged.last_epoch);
  }
  if (!std::isfinite(first))
    throw Error(fmt::format("report: --at {}: none of these {} run(s) has logged an epoch (metrics.csv)", text, runs.size()));
  throw Error(fmt::format("report: --at {}: no run logged epoch {}; the epochs in their metrics.csv are {} to {}", text,
                          at.epoch, first, last));
}

GroupStat group_stat(const std::vector<double>& xs) {
  const base::MeanStd m = base::mean_std(xs);  // as sweep.md
  GroupStat s;
  s.mean = m.mean;
  s.std = m.std;
  s.n = m.n;
  return s;
}

/// One group per distinct value of the --group-by keys, in the order the runs come; the
/// statistics over the group's completed runs, as sweep.md makes them over seeds.
std::vector<ReportGroup> make_groups(const Report& report) {
  std::map<std::vector<std::string>, std::size_t> index;
  std::vector<ReportGroup> groups;
  std::vector<std::vector<std::vector<double>>> samples;  // group -> metric -> values
  for (const ReportRow& row : report.rows) {
    const ReportRun& run = report.runs[row.run];
    std::vector<std::string> key;
    for (const std::string& k : report.group_by) {
      const auto it = run.config.find(k);
      key.push_back(it == run.config.end() ? std::string() : it->second);
    }
    const auto [at, added] = index.emplace(key, groups.size());
    if (added) {
      groups.emplace_back();
      groups.back().values = key;
      samples.emplace_back(report.metrics.size());
    }
    ReportGroup& g = groups[at->second];
    ++g.runs;
    ++g.statuses[run.status];
    if (run.certificate_state == CertificateState::Violated) ++g.certificates_violated;
    if (run.certificate_state == CertificateState::Held) ++g.certificates_held;
    g.warnings += run.warning_count;
    if (run.status != "completed") continue;
    for (std::size_t m = 0; m < report.metrics.size(); ++m)
      if (std::isfinite(row.values[m])) samples[at->second][m].push_back(row.values[m]);
  }
  for (std::size_t g = 0; g < groups.size(); ++g)
    for (const std::vector<double>& xs : samples[g]) groups[g].stats.push_back(group_stat(xs));
  return groups;
}

/// What a table is sorted by in one cell: a number, else text; blank cells last.
struct SortKey {
  bool blank = true;
  bool is_number = false;
  double number = 0;
  std::string text;
};

SortKey number_key(double v) {
  SortKey k;
  if (std::isnan(v)) return k;
  k.blank = false;
  k.is_number = true;
  k.number = v;
  return k;
}

SortKey text_key(const std::string& text) {
  SortKey k;
  double v = 0;
  if (base::csv_to_number(text, v) && !std::isnan(v)) return number_key(v);
  k.blank = text.empty();
  k.text = text;
  return k;
}

/// Sorts `items` by the column `spec` ("-NAME": descending) of `columns`, `key_of(item,
/// column index)` giving each cell's key; stable, so equal cells keep their order.
template <class Item, class KeyOf>
void sort_by(std::vector<Item>& items, const std::string& spec, const std::vector<std::string>& columns, KeyOf key_of) {
  if (spec.empty()) return;
  const bool descending = spec[0] == '-';
  const std::string name = descending ? spec.substr(1) : spec;
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end())
    throw Error(fmt::format("report: --sort: '{}' is not a column of this report; columns: {}",
                            config::limits::excerpt(name), listed(columns)));
  const std::size_t column = static_cast<std::size_t>(it - columns.begin());
  std::vector<std::pair<SortKey, std::size_t>> keyed;
  for (std::size_t i = 0; i < items.size(); ++i) keyed.emplace_back(key_of(items[i], column), i);
  std::stable_sort(keyed.begin(), keyed.end(), [&](const auto& a, const auto& b) {
    const SortKey &x = a.first, &y = b.first;
    if (x.blank != y.blank) return y.blank;
    if (x.is_number != y.is_number) return x.is_number;  // numbers before text
    if (x.is_number) return descending ? x.number > y.number : x.number < y.number;
    return descending ? x.text > y.text : x.text < y.text;
  });
  std::vector<Item> sorted;
  sorted.reserve(items.size());
  for (const auto& k : keyed) sorted.push_back(std::move(items[k.second]));
  items = std::move(sorted);
}

void sort_rows(Report& report, const std::string& spec) {
  std::vector<std::string> columns{"run", "status", "epoch", "certificate", "warnings"};
  columns.insert(columns.end(), report.keys.begin(), report.keys.end());
  columns.insert(columns.end(), report.metrics.begin(), report.metrics.end());
  const std::size_t fixed = 5, keys = report.keys.size();
  sort_by(report.rows, spec, columns, [&](const ReportRow& row, std::size_t c) {
    const ReportRun& run = report.runs[row.run];
    switch (c) {
      case 0: return text_key(run.name);
      case 1: return text_key(run.status);
      case 2: return number_key(row.epoch);
      case 3: return text_key(to_string(run.certificate_state));
      case 4: return number_key(static_cast<double>(run.warning_count));
      default: break;
    }
    if (c < fixed + keys) {
      const auto it = run.config.find(report.keys[c - fixed]);
      return it == run.config.end() ? SortKey{} : text_key(it->second);
    }
    return number_key(row.values[c - fixed - keys]);
  });
}

void sort_groups(Report& report, const std::string& spec) {
  std::vector<std::string> columns = report.group_by;
  columns.insert(columns.end(), {"runs", "certificates_violated", "warnings"});
  columns.insert(columns.end(), report.metrics.begin(), report.metrics.end());
  const std::size_t keys = report.group_by.size();
  sort_by(report.groups, spec, columns, [&](const ReportGroup& g, std::size_t c) {
    if (c < keys) return text_key(g.values[c]);
    if (c == keys) return number_key(static_cast<double>(g.runs));
    if (c == keys + 1) return number_key(static_cast<double>(g.certificates_violated));
    if (c == keys + 2) return number_key(static_cast<double>(g.warnings));
    return number_key(g.stats[c - keys - 3].mean);
  });
}

void check_options(const ReportOptions& options) {
  if (options.format != "md" && options.format != "csv" && options.format != "json" && options.format != "html")
    throw Error(fmt::format("report: --format: expected md, csv, json or html, got '{}'", config::limits::excerpt(options.format)));
  if (options.paths.empty()) throw Error("report: expected at least one run or sweep folder");
}

}  // namespace

Report build_report(const ReportOptions& options) {
  check_options(options);
  const AtChoice at = parse_at(options.at);
  detail::LogRequest log;
  log.min_max = at.source == ValueSource::Min || at.source == ValueSource::Max;
  log.epoch = at.source == ValueSource::Epoch;
  log.epoch_value = at.epoch;
  log.best = at.source == ValueSource::Best;
  Report report = detail::collect_runs(options, log);
  std::vector<RunValues> values;
  values.reserve(report.runs.size());
  for (const ReportRun& run : report.runs) values.push_back(values_at(run, at));
  check_logged(report.runs, values, at, options.at);
  report.metrics = metric_columns(report.runs, values, options.metrics, options.at);
  for (std::size_t i = 0; i < report.runs.size(); ++i) {
    ReportRow row;
    row.run = i;
    row.source = values[i].source;
    row.epoch = values[i].epoch;
    for (const std::string& m : report.metrics) {
      const auto it = values[i].values.find(m);
      row.values.push_back(it == values[i].values.end() ? kNoValue : it->second);
    }
    report.rows.push_back(std::move(row));
  }
  if (options.group_by.empty()) {
    sort_rows(report, options.sort);
    return report;
  }
  report.group_by = options.group_by;
  report.groups = make_groups(report);
  sort_groups(report, options.sort);
  return report;
}

}  // namespace colearn::host::report
