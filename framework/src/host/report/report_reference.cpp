// `colearn report --reference FILE`: our runs' means beside reference numbers (e.g. the
// paper's Table I), one row per reference row.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "colearn/error.hpp"
#include "host/base/csv_table.hpp"
#include "host/base/statistics.hpp"
#include "host/config/node.hpp"
#include "host/config/suggest.hpp"
#include "host/config/yaml_text.hpp"
#include "host/report/report_parts.hpp"
#include "host/run/plots/chart_plots.hpp"

namespace colearn::host::report::detail {

namespace {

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
  /// `figures:` each a bar chart over the rows: ours (mean, std) beside the reference, per column.
  struct Figure {
    std::string name, title, y_label;
    std::vector<std::string> columns;
  };
  std::vector<Figure> figures;
  bool has_column(const std::string& c) const { return std::find(columns.begin(), columns.end(), c) != columns.end(); }
  bool has_row(const std::string& r) const {
    return std::any_of(rows.begin(), rows.end(), [&](const auto& x) { return x.first == r; });
  }
};

const config::Node& require(const config::Node& map, const std::string& key) {
  const config::Node* n = map.find(key);
  if (!n) throw config::LocatedError(map.where, fmt::format("reference: missing key '{}'", key));
  return *n;
}

void require_map(const config::Node& n, const std::string& what) {
  if (!n.is_map()) throw config::LocatedError(n.where, fmt::format("reference: {}: expected a map", what));
}

const config::SourceLocation& key_at(const config::Node& map, std::size_t i) {
  return i < map.key_where.size() ? map.key_where[i] : map.where;
}

void read_rows(const config::Node& rows, Reference& ref) {
  require_map(rows, "rows");
  for (const auto& [name, values] : rows.entries) {
    require_map(values, "rows." + name);
    std::map<std::string, double> numbers;
    for (std::size_t k = 0; k < values.entries.size(); ++k) {
      const auto& [column, v] = values.entries[k];
      if (!ref.has_column(column))
        throw config::LocatedError(key_at(values, k), fmt::format("reference: rows.{}: '{}' is not one of the columns: {}",
                                                                  name, column, fmt::join(ref.columns, ", ")));
      numbers[column] = v.as_double();
    }
    ref.rows.emplace_back(name, std::move(numbers));
  }
}

void read_sources(const config::Node& sources, Reference& ref) {
  require_map(sources, "sources");
  for (const auto& [row, cells] : sources.entries) {
    if (!ref.has_row(row))
      throw config::LocatedError(cells.where, fmt::format("reference: sources: '{}' is not one of the rows", row));
    require_map(cells, "sources." + row);
    for (const auto& [column, spec] : cells.entries) {
      if (!ref.has_column(column))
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

void read_figures(const config::Node& figures, Reference& ref) {
  if (!figures.is_sequence())
    throw config::LocatedError(figures.where, "reference: figures: expected a list of {name, columns, title, y_label}");
  const std::vector<std::string> known{"name", "title", "y_label", "columns"};
  for (std::size_t i = 0; i < figures.items.size(); ++i) {
    const config::Node& item = figures.items[i];
    const std::string path = fmt::format("reference: figures[{}]", i);
    require_map(item, fmt::format("figures[{}]", i));
    for (std::size_t k = 0; k < item.entries.size(); ++k)
      if (std::find(known.begin(), known.end(), item.entries[k].first) == known.end())
        throw config::LocatedError(key_at(item, k), fmt::format("{}: unknown key '{}'{}; known: {}", path,
                                                                item.entries[k].first,
                                                                config::did_you_mean(item.entries[k].first, known),
                                                                fmt::join(known, ", ")));
    Reference::Figure figure;
    figure.name = require(item, "name").as_string();
    if (figure.name.empty() || figure.name.find_first_of("/\\") != std::string::npos || figure.name.front() == '.')
      throw config::LocatedError(item.find("name")->where, fmt::format("{}.name: expected a file name, got '{}'", path,
                                                                       figure.name));
    figure.title = item.find("title") ? item.find("title")->as_string() : ref.title;
    if (const config::Node* y = item.find("y_label")) figure.y_label = y->as_string();
    const config::Node& columns = require(item, "columns");
    if (!columns.is_sequence() || columns.items.empty())
      throw config::LocatedError(columns.where, path + ".columns: expected a non-empty list of the reference's columns");
    for (const config::Node& c : columns.items) {
      if (!ref.has_column(c.as_string()))
        throw config::LocatedError(c.where, fmt::format("{}.columns: '{}' is not one of the columns: {}", path,
                                                        c.as_string(), fmt::join(ref.columns, ", ")));
      figure.columns.push_back(c.as_string());
    }
    ref.figures.push_back(std::move(figure));
  }
}

Reference read_reference(const std::string& file) {
  const config::Node root = config::load_yaml_file(file);
  require_map(root, "the file");
  const std::set<std::string> known{"title", "columns", "rows", "metrics", "experiments", "sources", "scale", "figures"};
  for (std::size_t i = 0; i < root.entries.size(); ++i)
    if (!known.count(root.entries[i].first))
      throw config::LocatedError(key_at(root, i),
                                 fmt::format("reference: unknown key '{}'{}; known: {}", root.entries[i].first,
                                             config::did_you_mean(root.entries[i].first, {known.begin(), known.end()}),
                                             fmt::join(known, ", ")));
  Reference ref;
  if (const config::Node* t = root.find("title")) ref.title = t->as_string();
  if (const config::Node* s = root.find("scale")) ref.scale = s->as_double();
  const config::Node& columns = require(root, "columns");
  if (!columns.is_sequence() || columns.items.empty())
    throw config::LocatedError(columns.where, "reference: columns: expected a non-empty list of column names");
  for (const auto& c : columns.items) ref.columns.push_back(c.as_string());
  read_rows(require(root, "rows"), ref);
  if (const config::Node* m = root.find("metrics")) {
    require_map(*m, "metrics");
    for (const auto& [column, metric] : m->entries) ref.metrics[column] = metric.as_string();
  }
  if (const config::Node* e = root.find("experiments")) {
    require_map(*e, "experiments");
    for (const auto& [experiment, row] : e->entries) ref.experiments[experiment] = row.as_string();
  }
  if (const config::Node* src = root.find("sources")) read_sources(*src, ref);
  if (const config::Node* figures = root.find("figures")) read_figures(*figures, ref);
  return ref;
}

/// One cell of ours: the mean and sample std over the runs feeding it.
struct OurCell {
  GroupStat stat;
  double reference = kNoValue;
};

struct ReferenceTable {
  std::vector<std::string> row_names;
  std::vector<std::size_t> runs;            // per row: runs used
  std::vector<std::vector<OurCell>> cells;  // per row, per column
  std::vector<std::string> unmatched;       // runs mapped to no row
};

ReferenceTable reference_table(const std::vector<ReportRun>& runs, const Reference& ref) {
  ReferenceTable table;
  // Completed runs per reference row, averaged over seeds.
  std::map<std::string, std::vector<const ReportRun*>> by_row;
  std::set<std::string> sourced;
  for (const auto& [_, cells] : ref.sources)
    for (const auto& [__, source] : cells) sourced.insert(source.first);
  for (const ReportRun& r : runs) {
    const auto mapped = ref.experiments.find(r.experiment);
    const std::string row = mapped != ref.experiments.end() ? mapped->second : r.experiment;
    const bool known = ref.has_row(row);
    if (!known && !sourced.count(r.experiment)) table.unmatched.push_back(r.name + " (" + r.experiment + ")");
    else if (known && r.status == "completed") by_row[row].push_back(&r);
  }
  for (const auto& [name, numbers] : ref.rows) {
    std::set<const ReportRun*> used;
    std::vector<OurCell> cells;
    for (const std::string& c : ref.columns) {
      // The runs feeding a cell: its source experiment's completed runs, else the row's runs.
      std::vector<const ReportRun*> ours = by_row[name];
      const auto m = ref.metrics.find(c);
      std::string metric = m != ref.metrics.end() ? m->second : c;
      if (const auto cell = ref.sources.find(name); cell != ref.sources.end())
        if (const auto source = cell->second.find(c); source != cell->second.end()) {
          metric = source->second.second;
          ours.clear();
          for (const ReportRun& r : runs)
            if (r.experiment == source->second.first && r.status == "completed") ours.push_back(&r);
        }
      used.insert(ours.begin(), ours.end());
      std::vector<double> xs;
      for (const ReportRun* r : ours)
        if (const auto it = r->finals.find(metric); it != r->finals.end()) xs.push_back(it->second * ref.scale);
      OurCell cell;
      const base::MeanStd stat = base::mean_std(xs);
      cell.stat.mean = stat.mean;
      cell.stat.std = stat.std;
      cell.stat.n = stat.n;
      if (const auto r = numbers.find(c); r != numbers.end()) cell.reference = r->second;
      cells.push_back(cell);
    }
    table.row_names.push_back(name);
    table.runs.push_back(used.size());
    table.cells.push_back(std::move(cells));
  }
  return table;
}

std::string md_number(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string(); }

std::string reference_markdown(const Reference& ref, const ReferenceTable& table) {
  std::string out = ref.title.empty() ? "" : ref.title + "\n\n";
  out += "| row | runs |";
  for (const std::string& c : ref.columns) out += fmt::format(" {} ours | {} reference |", c, c);
  out += "\n|---|---|";
  for (std::size_t i = 0; i < ref.columns.size(); ++i) out += "---|---|";
  out += "\n";
  for (std::size_t r = 0; r < table.row_names.size(); ++r) {
    out += fmt::format("| {} | {} |", table.row_names[r], table.runs[r]);
    for (const OurCell& cell : table.cells[r]) {
      std::string ours = md_number(cell.stat.mean);
      if (cell.stat.n > 1) ours += fmt::format(" ± {:.3g}", cell.stat.std);
      out += fmt::format(" {} | {} |", ours, md_number(cell.reference));
    }
    out += "\n";
  }
  out += "\nours: mean ± sample std over completed runs (seeds)";
  out += ref.scale != 1.0 ? fmt::format(", scaled by {}.\n", ref.scale) : std::string(".\n");
  if (!table.unmatched.empty()) out += fmt::format("\nruns matching no reference row: {}\n", fmt::join(table.unmatched, ", "));
  return out;
}

std::string reference_csv(const Reference& ref, const ReferenceTable& table) {
  base::CsvWriter out;
  out.text("row").text("runs");
  for (const std::string& c : ref.columns) out.text(c + " ours").text(c + " ours std").text(c + " reference");
  out.end_row();
  const auto number_or_blank = [&](double v) {
    if (std::isnan(v)) out.text("");
    else out.number(v);
  };
  for (std::size_t r = 0; r < table.row_names.size(); ++r) {
    out.text(table.row_names[r]).number(static_cast<double>(table.runs[r]));
    for (const OurCell& cell : table.cells[r]) {
      number_or_blank(cell.stat.mean);
      number_or_blank(cell.stat.std);
      number_or_blank(cell.reference);
    }
    out.end_row();
  }
  return out.str();
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string reference_json(const Reference& ref, const ReferenceTable& table) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t r = 0; r < table.row_names.size(); ++r) {
    nlohmann::json columns = nlohmann::json::object();
    for (std::size_t c = 0; c < ref.columns.size(); ++c) {
      const OurCell& cell = table.cells[r][c];
      columns[ref.columns[c]] = {{"ours", {{"mean", number_or_null(cell.stat.mean)},
                                           {"std", number_or_null(cell.stat.std)},
                                           {"n", cell.stat.n}}},
                                 {"reference", number_or_null(cell.reference)}};
    }
    out.push_back({{"row", table.row_names[r]}, {"runs", table.runs[r]}, {"columns", columns}});
  }
  return out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

/// Each figure of the reference file: per row, ours (mean, sample std) and the reference's
/// value of each of its columns, side by side.
void draw_reference_figures(const Reference& ref, const ReferenceTable& table, const std::string& folder) {
  for (const Reference::Figure& figure : ref.figures) {
    run::BarChart chart;
    chart.title = figure.title;
    chart.y_label = figure.y_label;
    chart.categories = table.row_names;
    for (const std::string& column : figure.columns) {
      const std::size_t c = static_cast<std::size_t>(std::find(ref.columns.begin(), ref.columns.end(), column) - ref.columns.begin());
      run::BarSeries ours{column + " colearn", {}, {}}, reference{column + " reference", {}, {}, true};
      for (const std::vector<OurCell>& row : table.cells) {
        ours.values.push_back(row[c].stat.mean);
        ours.errors.push_back(row[c].stat.std);
        reference.values.push_back(row[c].reference);
      }
      chart.series.push_back(std::move(ours));
      chart.series.push_back(std::move(reference));
    }
    const std::string png = (std::filesystem::path(folder) / "figures" / (figure.name + ".png")).string();
    if (const std::string problem = run::plot_bars(chart, png); !problem.empty())
      throw Error(fmt::format("report --figures: figure '{}': {}", figure.name, problem));
  }
}

}  // namespace

std::string reference_report(const std::vector<ReportRun>& runs, const std::string& file, const std::string& format,
                             const std::string& figures_folder) {
  const Reference ref = read_reference(file);
  const ReferenceTable table = reference_table(runs, ref);
  if (!figures_folder.empty()) {
    if (ref.figures.empty())
      throw Error(fmt::format("report --figures: {} declares no figures (a `figures:` list of {{name, columns}})", file));
    draw_reference_figures(ref, table, figures_folder);
  }
  if (format == "csv") return reference_csv(ref, table);
  if (format == "json") return reference_json(ref, table);
  return reference_markdown(ref, table);
}

}  // namespace colearn::host::report::detail
