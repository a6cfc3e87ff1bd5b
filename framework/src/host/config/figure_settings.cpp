// `figures:`: declared in host_sections.cpp (figure_schema, figure_panel_schema) and read
// with the binder; checked here against the sweep the figures draw from, so that a wrong
// axis or value stops the study before its first point, not after its last.
#include "host/config/figure_settings.hpp"

#include <algorithm>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "host/base/folder_names.hpp"
#include "host/config/bind.hpp"
#include "host/config/experiment.hpp"
#include "host/config/host_sections.hpp"
#include "host/config/resolve.hpp"
#include "host/config/suggest.hpp"

namespace colearn::host::config {

namespace {


/// A file name that is one plain part: what a figure or a table may be called.
bool plain_file_name(const std::string& text) {
  return !text.empty() && text.front() != '.' && std::all_of(text.begin(), text.end(), base::is_folder_name_character);
}

std::vector<std::string> axis_keys(const Sweep& sweep) {
  std::vector<std::string> keys;
  for (const auto& axis : sweep.grid) keys.push_back(axis.first);
  if (!sweep.seeds.empty()) keys.push_back("seed");
  return keys;
}

/// Reads `select:` and checks each key is an axis and each value (one, or a list) one of its values.
std::vector<std::pair<std::string, std::vector<std::string>>> read_select(const Node& node, const Sweep& sweep,
                                                                          const std::string& path) {
  if (!node.is_map())
    throw LocatedError(node.where,
                       fmt::format("{}: expected a map of grid key -> value (or list of values), got {}", path, node.describe()));
  std::vector<std::pair<std::string, std::vector<std::string>>> select;
  const std::vector<std::string> keys = axis_keys(sweep);
  for (std::size_t i = 0; i < node.entries.size(); ++i) {
    const std::string& key = node.entries[i].first;  // (a lambda cannot capture a structured binding in C++17)
    const Node& value = node.entries[i].second;
    const SourceLocation& key_at = i < node.key_where.size() ? node.key_where[i] : node.where;
    if (keys.empty())
      throw LocatedError(key_at, fmt::format("{}: this experiment has no sweep, so nothing to select from", path));
    if (std::find(keys.begin(), keys.end(), key) == keys.end())
      throw LocatedError(key_at, fmt::format("{}: '{}' is not an axis of the sweep{}; axes: {}", path, key,
                                             did_you_mean(key, keys), fmt::join(keys, ", ")));
    std::vector<std::string> known;
    if (key == "seed") {
      for (std::uint64_t seed : sweep.seeds) known.push_back(std::to_string(seed));
    } else {
      const auto axis = std::find_if(sweep.grid.begin(), sweep.grid.end(), [&](const auto& a) { return a.first == key; });
      for (std::size_t k = 0; k < axis->second.size(); ++k)
        for (std::string& name : axis_value_names(sweep, key, k, axis->second[k])) known.push_back(std::move(name));
    }
    std::vector<std::string> texts;
    const std::vector<Node> one{value};
    const std::vector<Node>& items = value.is_sequence() ? value.items : one;
    if (items.empty()) throw LocatedError(value.where, fmt::format("{}.{}: expected a value or a non-empty list", path, key));
    for (const Node& item : items) {
      const std::string text = read_string(item, path + "." + key);
      if (std::find(known.begin(), known.end(), text) == known.end())
        throw LocatedError(item.where, fmt::format("{}.{}: '{}' is not a value of this axis{}; its values: {}", path, key,
                                                   text, did_you_mean(text, known), fmt::join(known, ", ")));
      texts.push_back(text);
    }
    select.emplace_back(key, std::move(texts));
  }
  return select;
}

FigurePanel read_panel(const Node& item, const std::string& path) {
  if (!item.is_map())
    throw LocatedError(item.where, fmt::format("{}: expected a map {{table: FILE, column: NAME}}, got {}", path,
                                               item.describe()));
  const BoundSection keys(&item, figure_panel_schema(), path);
  if (!keys.given("table")) keys.missing("table", "a CSV table of the run folder, e.g. tracking_online.csv", item.where);
  if (!keys.given("column")) keys.missing("column", "a column of that table, e.g. error_norm", item.where);
  FigurePanel panel;
  panel.table = keys.non_empty("table", "a CSV table of the run folder, e.g. tracking_online.csv");
  panel.column = keys.non_empty("column", "a column of that table, e.g. error_norm");
  if (!plain_file_name(panel.table))
    throw LocatedError(item.find("table")->where,
                       fmt::format("{}.table: expected a file name of the run folder, got '{}'", path, panel.table));
  panel.title = keys.params().get_string("title");
  if (panel.title.empty()) panel.title = panel.table + ": " + panel.column;
  panel.y_label = keys.params().get_string("y_label");
  panel.scale = keys.params().get_real("scale");
  panel.log_y = keys.params().get_bool("log_y");
  return panel;
}

/// How many runs `select` leaves of the sweep (a trace draws one curve per run).
/// (A value listed twice, by its text and its label, counts twice: an upper bound.)
std::size_t runs_selected(const Sweep& sweep, const std::vector<std::pair<std::string, std::vector<std::string>>>& select) {
  const auto chosen = [&](const std::string& key, std::size_t all) {
    for (const auto& [k, texts] : select)
      if (k == key) return std::min(texts.size(), all);
    return all;
  };
  std::size_t runs = 1;
  for (const auto& [key, values] : sweep.grid) runs *= std::max<std::size_t>(chosen(key, values.size()), 1);
  runs *= std::max<std::size_t>(chosen("seed", sweep.seeds.size()), 1);
  return runs;
}

FigureSpec read_figure(const Node& item, const Sweep& sweep, const std::string& path) {
  if (!item.is_map())
    throw LocatedError(item.where, fmt::format("{}: expected a map {{name: NAME, kind: cells|trace, ...}}, got {}", path,
                                               item.describe()));
  const BoundSection keys(&item, figure_schema(), path);
  if (!keys.given("name")) keys.missing("name", "the figure's file name, e.g. chatter_share", item.where);
  FigureSpec figure;
  figure.where = item.where;
  figure.name = keys.non_empty("name", "the figure's file name, e.g. chatter_share");
  if (!plain_file_name(figure.name))
    throw LocatedError(item.find("name")->where,
                       fmt::format("{}.name: expected letters, digits, '.', '_' or '-', got '{}'", path, figure.name));
  const Params& p = keys.params();
  figure.kind = p.get_string("kind");
  figure.title = p.get_string("title").empty() ? figure.name : p.get_string("title");
  figure.x_label = p.get_string("x_label");
  figure.y_label = p.get_string("y_label");
  figure.log_y = p.get_bool("log_y");
  figure.lines = p.get_real_list("lines");
  figure.measures = p.get_string_list("measures");
  figure.scale = p.get_real("scale");
  figure.x = p.get_string("x");
  if (const Node* select = keys.get("select")) figure.select = read_select(*select, sweep, path + ".select");
  const Node* panels = keys.get("panels");
  if (figure.kind == "cells") {
    if (figure.measures.empty()) keys.missing("measures", "the final measures to draw, e.g. [online_rms_error]", item.where);
    // (config.yaml writes every default: an empty list is no panel.)
    if (panels && !(panels->is_sequence() && panels->items.empty()))
      throw LocatedError(panels->where, fmt::format("{}.panels: only a trace figure has panels", path));
    for (const auto& [key, _] : figure.select)
      if (key == "seed")
        throw LocatedError(item.find("select")->where,
                           fmt::format("{}.select: a cells figure shows the mean over the seeds; select no seed", path));
    return figure;
  }
  if (!figure.measures.empty())
    throw LocatedError(item.find("measures")->where, fmt::format("{}.measures: only a cells figure has measures", path));
  if (!panels) keys.missing("panels", "a list of {table: FILE, column: NAME}, one panel each", item.where);
  if (!panels->is_sequence() || panels->items.empty())
    throw LocatedError(panels->where, fmt::format("{}.panels: expected a non-empty list of {{table: FILE, column: NAME}}, "
                                                  "got {}",
                                                  path, panels->describe()));
  for (std::size_t j = 0; j < panels->items.size(); ++j)
    figure.panels.push_back(read_panel(panels->items[j], fmt::format("{}.panels[{}]", path, j)));
  if (figure.x_label.empty()) figure.x_label = figure.x == "t" ? "t (s)" : figure.x;
  if (const std::size_t runs = runs_selected(sweep, figure.select); !figure.per_run() && runs > kMaxTraceCurves)
    throw LocatedError(item.find("select") ? item.find("select")->where : item.where,
                       fmt::format("{}: a trace draws one curve per run and at most {}; its select leaves {} runs of "
                                   "the sweep (select a value of more axes: {})",
                                   path, kMaxTraceCurves, runs, fmt::join(axis_keys(sweep), ", ")));
  return figure;
}

}  // namespace

/// The texts that name value `index` of grid axis `key`: the value itself (scalars as
/// written, maps and lists in flow YAML) and its `sweep.labels` name.
std::vector<std::string> axis_value_names(const Sweep& sweep, const std::string& key, std::size_t index, const Node& value) {
  std::vector<std::string> names{value.is_scalar() ? value.scalar : flow_text(value)};
  if (const auto labels = sweep.labels.find(key); labels != sweep.labels.end() && index < labels->second.size())
    names.push_back(labels->second[index]);
  return names;
}

std::vector<FigureSpec> read_figures(const Node* node, const Sweep& sweep) {
  std::vector<FigureSpec> figures;
  if (!node || node->is_null()) return figures;
  if (!node->is_sequence())
    throw LocatedError(node->where, "figures: expected a list of {name: NAME, kind: cells|trace, ...}, got " +
                                        node->describe());
  std::set<std::string> names;
  for (std::size_t i = 0; i < node->items.size(); ++i) {
    FigureSpec figure = read_figure(node->items[i], sweep, fmt::format("figures[{}]", i));
    if (!names.insert(figure.name).second)
      throw LocatedError(node->items[i].where, fmt::format("figures[{}]: a second figure named '{}'", i, figure.name));
    figures.push_back(std::move(figure));
  }
  return figures;
}

}  // namespace colearn::host::config
