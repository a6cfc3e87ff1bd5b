#include "host/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "colearn/error.hpp"
#include "host/config/node.hpp"

namespace colearn::host::run {

namespace fs = std::filesystem;

namespace {

struct RunRow {
  std::string folder;  // as found
  std::string experiment;
  std::string status;
  std::string seed;
  std::map<std::string, double> finals;
};

RunRow read_run(const fs::path& folder) {
  const fs::path file = folder / "summary.json";
  std::ifstream in(file);
  if (!in) throw Error(fmt::format("{}: cannot read it", file.string()));
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("{}: not valid JSON: {}", file.string(), e.what()));
  }
  RunRow row;
  row.folder = folder.filename().string();
  if (!j.is_object()) throw Error(fmt::format("{}: expected a JSON object", file.string()));
  row.experiment = j.value("/experiment/name"_json_pointer, std::string());
  row.status = j.value("status", std::string("unknown"));
  if (j.contains("seed")) row.seed = j["seed"].dump();
  if (j.contains("final") && j["final"].is_object())
    for (const auto& [name, value] : j["final"].items())
      if (value.is_number()) row.finals[name] = value.get<double>();
  return row;
}

std::vector<RunRow> collect_runs(const std::vector<std::string>& paths) {
  std::vector<RunRow> runs;
  for (const std::string& path : paths) {
    const fs::path p(path);
    std::error_code ec;
    if (!fs::is_directory(p, ec)) throw Error(fmt::format("{}: not a folder", path));
    if (fs::exists(p / "summary.json")) {
      runs.push_back(read_run(p));
      continue;
    }
    std::vector<fs::path> inside;
    for (const auto& entry : fs::directory_iterator(p, ec))
      if (entry.is_directory() && fs::exists(entry.path() / "summary.json")) inside.push_back(entry.path());
    if (inside.empty())
      throw Error(fmt::format("{}: neither a run folder (no summary.json) nor a sweep folder (no run folders inside)",
                              path));
    std::sort(inside.begin(), inside.end());
    for (const auto& f : inside) runs.push_back(read_run(f));
  }
  return runs;
}

std::string number_text(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : ""; }

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string render(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                   const std::string& format) {
  std::string out;
  if (format == "csv") {
    auto line = [&](const std::vector<std::string>& cells) {
      std::vector<std::string> quoted;
      for (const auto& c : cells) quoted.push_back(csv_field(c));
      out += fmt::format("{}\n", fmt::join(quoted, ","));
    };
    line(header);
    for (const auto& r : rows) line(r);
    return out;
  }
  out += fmt::format("| {} |\n|", fmt::join(header, " | "));
  for (std::size_t i = 0; i < header.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& r : rows) out += fmt::format("| {} |\n", fmt::join(r, " | "));
  return out;
}

/// The reference file: columns, rows of numbers, and how our runs map onto them.
struct Reference {
  std::string title;
  std::vector<std::string> columns;
  std::vector<std::pair<std::string, std::map<std::string, double>>> rows;  // file order
  std::map<std::string, std::string> metrics;      // reference column -> our final metric
  std::map<std::string, std::string> experiments;  // our experiment name -> reference row
  /// Cells fed from one experiment's metric: row -> column -> (experiment, metric). Lets a
  /// table take its columns from different runs (Table I: SGD, sub-system, collaborative).
  std::map<std::string, std::map<std::string, std::pair<std::string, std::string>>> sources;
  double scale = 1.0;  // ours are multiplied by this
};

const config::Node& require(const config::Node& map, const std::string& key) {
  const config::Node* n = map.find(key);
  if (!n) throw config::LocatedError(map.where, fmt::format("reference: missing key '{}'", key));
  return *n;
}

void require_map(const config::Node& n, const std::string& what) {
  if (!n.is_map()) throw config::LocatedError(n.where, fmt::format("reference: {}: expected a map", what));
}

Reference read_reference(const std::string& file) {
  const config::Node root = config::load_yaml_file(file);
  require_map(root, "the file");
  const std::set<std::string> known{"title", "columns", "rows", "metrics", "experiments", "sources", "scale"};
  for (std::size_t i = 0; i < root.entries.size(); ++i)
    if (!known.count(root.entries[i].first))
      throw config::LocatedError(i < root.key_where.size() ? root.key_where[i] : root.where,
                                 fmt::format("reference: unknown key '{}'; expected one of: {}", root.entries[i].first,
                                             fmt::join(known, ", ")));
  Reference ref;
  if (const config::Node* t = root.find("title")) ref.title = t->as_string();
  if (const config::Node* s = root.find("scale")) ref.scale = s->as_double();
  const config::Node& columns = require(root, "columns");
  if (!columns.is_sequence() || columns.items.empty())
    throw config::LocatedError(columns.where, "reference: columns: expected a non-empty list of column names");
  for (const auto& c : columns.items) ref.columns.push_back(c.as_string());
  const config::Node& rows = require(root, "rows");
  require_map(rows, "rows");
  for (std::size_t i = 0; i < rows.entries.size(); ++i) {
    const auto& [name, values] = rows.entries[i];
    require_map(values, "rows." + name);
    std::map<std::string, double> numbers;
    for (std::size_t k = 0; k < values.entries.size(); ++k) {
      const auto& [column, v] = values.entries[k];
      if (std::find(ref.columns.begin(), ref.columns.end(), column) == ref.columns.end())
        throw config::LocatedError(k < values.key_where.size() ? values.key_where[k] : values.where,
                                   fmt::format("reference: rows.{}: '{}' is not one of the columns: {}", name, column,
                                               fmt::join(ref.columns, ", ")));
      numbers[column] = v.as_double();
    }
    ref.rows.emplace_back(name, std::move(numbers));
  }
  if (const config::Node* m = root.find("metrics")) {
    require_map(*m, "metrics");
    for (const auto& [column, metric] : m->entries) ref.metrics[column] = metric.as_string();
  }
  if (const config::Node* e = root.find("experiments")) {
    require_map(*e, "experiments");
    for (const auto& [experiment, row] : e->entries) ref.experiments[experiment] = row.as_string();
  }
  if (const config::Node* src = root.find("sources")) {
    require_map(*src, "sources");
    for (const auto& [row, cells] : src->entries) {
      // A named copy: lambdas may not capture structured bindings before C++20 (clang refuses).
      const std::string& row_name = row;
      const bool known_row =
          std::any_of(ref.rows.begin(), ref.rows.end(), [&](const auto& r) { return r.first == row_name; });
      if (!known_row) throw config::LocatedError(cells.where, fmt::format("reference: sources: '{}' is not one of the rows", row));
      require_map(cells, "sources." + row);
      for (const auto& [column, spec] : cells.entries) {
        if (std::find(ref.columns.begin(), ref.columns.end(), column) == ref.columns.end())
          throw config::LocatedError(spec.where, fmt::format("reference: sources.{}: '{}' is not one of the columns: {}",
                                                             row, column, fmt::join(ref.columns, ", ")));
        const std::string& text = spec.as_string();
        const std::size_t colon = text.find(':');
        if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
          throw config::LocatedError(spec.where, fmt::format("reference: sources.{}.{}: expected EXPERIMENT:METRIC, got '{}'",
                                                             row, column, text));
        ref.sources[row][column] = {text.substr(0, colon), text.substr(colon + 1)};
      }
    }
  }
  return ref;
}

std::string plain_report(const std::vector<RunRow>& runs, const std::string& format) {
  std::set<std::string> metrics;
  for (const auto& r : runs)
    for (const auto& [name, _] : r.finals) metrics.insert(name);
  std::vector<std::string> header{"run", "experiment", "seed", "status"};
  header.insert(header.end(), metrics.begin(), metrics.end());
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : runs) {
    std::vector<std::string> row{r.folder, r.experiment, r.seed, r.status};
    for (const auto& m : metrics) {
      const auto it = r.finals.find(m);
      row.push_back(it == r.finals.end() ? "" : number_text(it->second));
    }
    rows.push_back(std::move(row));
  }
  return render(header, rows, format);
}

std::string reference_report(const std::vector<RunRow>& runs, const Reference& ref, const std::string& format) {
  // Completed runs per reference row, averaged over seeds.
  std::map<std::string, std::vector<const RunRow*>> by_row;
  std::vector<std::string> unmatched;
  for (const auto& r : runs) {
    const auto mapped = ref.experiments.find(r.experiment);
    const std::string row = mapped != ref.experiments.end() ? mapped->second : r.experiment;
    const bool known = std::any_of(ref.rows.begin(), ref.rows.end(), [&](const auto& x) { return x.first == row; });
    bool sourced = false;
    for (const auto& [_, cells] : ref.sources)
      for (const auto& [__, source] : cells) sourced = sourced || source.first == r.experiment;
    if (!known && !sourced) unmatched.push_back(r.folder + " (" + r.experiment + ")");
    else if (known && r.status == "completed") by_row[row].push_back(&r);
  }
  // The runs feeding a cell: its source experiment's completed runs, else the row's runs.
  auto runs_for = [&](const std::string& row, const std::string& column, std::string& metric) {
    std::vector<const RunRow*> chosen;
    const auto cells = ref.sources.find(row);
    if (cells != ref.sources.end())
      if (const auto source = cells->second.find(column); source != cells->second.end()) {
        metric = source->second.second;
        for (const auto& r : runs)
          if (r.experiment == source->second.first && r.status == "completed") chosen.push_back(&r);
        return chosen;
      }
    const auto m = ref.metrics.find(column);
    metric = m != ref.metrics.end() ? m->second : column;
    return by_row[row];
  };
  std::vector<std::string> header{"row", "runs"};
  for (const auto& c : ref.columns) {
    header.push_back(c + " ours");
    header.push_back(c + " reference");
  }
  std::vector<std::vector<std::string>> rows;
  for (const auto& [name, numbers] : ref.rows) {
    std::set<const RunRow*> used;
    std::vector<std::string> row{name, ""};
    for (const auto& c : ref.columns) {
      std::string metric;
      const std::vector<const RunRow*> ours = runs_for(name, c, metric);
      used.insert(ours.begin(), ours.end());
      std::vector<double> xs;
      for (const RunRow* r : ours)
        if (auto it = r->finals.find(metric); it != r->finals.end()) xs.push_back(it->second * ref.scale);
      std::string cell;
      if (!xs.empty()) {
        double mean = 0;
        for (double x : xs) mean += x;
        mean /= static_cast<double>(xs.size());
        cell = number_text(mean);
        if (xs.size() > 1) {
          double sq = 0;
          for (double x : xs) sq += (x - mean) * (x - mean);
          cell += fmt::format(" ± {:.3g}", std::sqrt(sq / static_cast<double>(xs.size() - 1)));
        }
      }
      row.push_back(cell);
      const auto r = numbers.find(c);
      row.push_back(r == numbers.end() ? "" : number_text(r->second));
    }
    row[1] = std::to_string(used.size());
    rows.push_back(std::move(row));
  }
  std::string out;
  if (format == "md" && !ref.title.empty()) out += fmt::format("{}\n\n", ref.title);
  out += render(header, rows, format);
  if (format == "md") {
    out += "\nours: mean ± sample std over completed runs (seeds)";
    out += ref.scale != 1.0 ? fmt::format(", scaled by {}.\n", ref.scale) : std::string(".\n");
    if (!unmatched.empty())
      out += fmt::format("\nruns matching no reference row: {}\n", fmt::join(unmatched, ", "));
  }
  return out;
}

}  // namespace

std::string make_report(const ReportOptions& options) {
  if (options.format != "md" && options.format != "csv")
    throw Error(fmt::format("report: --format: expected md or csv, got '{}'", options.format));
  if (options.paths.empty()) throw Error("report: expected at least one run or sweep folder");
  const std::vector<RunRow> runs = collect_runs(options.paths);
  if (options.reference.empty()) return plain_report(runs, options.format);
  return reference_report(runs, read_reference(options.reference), options.format);
}

}  // namespace colearn::host::run
