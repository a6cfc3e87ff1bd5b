// Experiment files: Hydra-style composition, command-line overrides, strict validation of
// the host's keys, and validation of plugin params against their ParamSpecs.
// The user-facing reference for every key is docs/experiments.md.
#include "host/config/experiment.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "host/config/host_sections.hpp"
#include "host/config/limits.hpp"
#include "host/config/resolve.hpp"
#include "host/config/suggest.hpp"
#include "host/paths.hpp"
#include "host/plugin/registry.hpp"

namespace colearn::host::config {

namespace fs = std::filesystem;

namespace {

const char* const kCommandLine = "<command line>";

// Re-throws a located error with the dotted key in front: "schedule.limit_train: expected ...".
template <class Read>
auto at_key(const std::string& path, Read&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const LocatedError& e) {
    throw LocatedError(e.where(), path.empty() ? e.message() : path + ": " + e.message());
  }
}

std::string join_key(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

std::vector<std::string> split_dotted(const std::string& dotted) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = dotted.find('.', start);
    parts.push_back(dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

// A dotted key of at most limits::kMaxKeyParts parts: deeper keys would make a tree
// deeper than any file may be (and its copies recurse that deep).
void check_key_parts(const std::string& dotted, const SourceLocation& where, const std::string& what) {
  const std::size_t parts = static_cast<std::size_t>(std::count(dotted.begin(), dotted.end(), '.')) + 1;
  if (parts > limits::kMaxKeyParts)
    throw LocatedError(where, fmt::format("{} '{}' has {} dotted parts; at most {} are accepted (docs/limits.md)",
                                          what, limits::excerpt(dotted), parts, limits::kMaxKeyParts));
}

// A dotted key every part of which is a non-empty name without spaces or '='.
bool is_valid_dotted_key(const std::string& dotted) {
  if (dotted.empty()) return false;
  for (const auto& part : split_dotted(dotted)) {
    if (part.empty()) return false;
    for (char c : part)
      if (std::isspace(static_cast<unsigned char>(c)) || c == '=' || c == '[' || c == ']' || c == '{' || c == '}')
        return false;
  }
  return true;
}

// Whether `path` is a regular file. A path the file system refuses (a name too long, a
// loop of links, no permission) is an error located at `where`, not a filesystem_error.
bool is_file(const fs::path& path, const SourceLocation& where) {
  std::error_code ec;
  const bool regular = fs::is_regular_file(path, ec);
  // A missing file (or a part of its path that is a file) is simply not a file here.
  if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory)
    throw LocatedError(where, fmt::format("cannot use the file '{}': {}", limits::excerpt(path.string()), ec.message()));
  return regular;
}

// The path made absolute with symbolic links resolved as far as they exist; as given
// (made absolute) if the file system refuses it.
fs::path resolved_path(const fs::path& path) {
  std::error_code ec;
  fs::path absolute = fs::absolute(path, ec);
  if (ec) return path.lexically_normal();
  fs::path canonical = fs::weakly_canonical(absolute, ec);
  return ec ? absolute.lexically_normal() : canonical;
}

// Sets `dotted` in `root`, creating the maps on the way. An existing non-map on the way
// is an error: silently replacing `learner: x` by a map would hide a typo.
void set_path(Node& root, const std::string& dotted, Node value, const SourceLocation& where) {
  const std::vector<std::string> parts = split_dotted(dotted);
  Node* node = &root;
  std::string prefix;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    prefix = join_key(prefix, parts[i]);
    Node* child = node->find(parts[i]);
    if (!child) {
      Node empty;
      empty.kind = Node::Kind::Map;
      empty.where = where;
      node->set(parts[i], std::move(empty), where);
      child = node->find(parts[i]);
    } else if (child->is_null()) {
      child->kind = Node::Kind::Map;
    } else if (!child->is_map()) {
      throw LocatedError(where, fmt::format("cannot set '{}': '{}' is {} (set at {}), not a map", dotted, prefix,
                                            child->describe(), child->where.str()));
    }
    node = child;
  }
  node->set(parts.back(), std::move(value), where);
}

// ---------------------------------------------------------------------------------------
// Composition

struct GroupOverride {
  std::string option;
  SourceLocation where;
  bool used = false;
};

struct Composer {
  fs::path top_dir;                    // folder of the experiment file
  std::vector<fs::path> conf_dirs;     // where `group: option` files are searched, in order
  std::map<std::string, GroupOverride> group_overrides;
  std::vector<fs::path> chain;         // files being composed, outermost first (cycle check)
  std::vector<std::string> chain_names;
  std::size_t files_read = 0;          // for limits::kMaxComposedFiles
  std::size_t values_read = 0;         // for limits::kMaxYamlValues

  Node load_counted(const fs::path& file, const SourceLocation& included_from);

  Node compose_file(const fs::path& file, const SourceLocation& included_from);
  /// A `defaults:` file item resolved next to `file` (with ".yaml" added if needed).
  fs::path default_file(const Node& item, const fs::path& file, const std::string& item_key) const;
  /// A `group: option` item composed and wrapped under its group; nothing for `group: null`.
  std::optional<Node> group_default(const Node& item, const std::string& item_key);
  fs::path find_group_file(const std::string& group, const std::string& option, const SourceLocation& where) const;
};

std::vector<fs::path> conf_search_dirs(const fs::path& top_dir) {
  std::vector<fs::path> dirs;
  const fs::path repo_experiments = resolved_path(fs::path(COLEARN_SOURCE_DIR) / "experiments");
  fs::path dir = resolved_path(top_dir);
  bool reached_repo = false;
  while (true) {
    dirs.push_back(dir / "conf");
    if (dir == repo_experiments) {
      reached_repo = true;
      break;
    }
    if (!dir.has_parent_path() || dir.parent_path() == dir) break;
    dir = dir.parent_path();
  }
  // An experiment outside the source tree still finds the shared groups.
  if (!reached_repo) dirs.push_back(repo_experiments / "conf");
  return dirs;
}

fs::path Composer::find_group_file(const std::string& group, const std::string& option,
                                   const SourceLocation& where) const {
  std::string stem = option;
  if (fs::path(stem).extension() == ".yaml") stem = fs::path(stem).replace_extension().string();
  for (const auto& dir : conf_dirs) {
    const fs::path candidate = dir / group / (stem + ".yaml");
    if (is_file(candidate, where)) return candidate;
  }
  std::set<std::string> available;
  std::vector<std::string> searched;
  for (const auto& dir : conf_dirs) {
    searched.push_back((dir / group).string());
    std::error_code ec;
    if (!fs::is_directory(dir / group, ec)) continue;
    for (const auto& entry : fs::directory_iterator(dir / group, ec))
      if (entry.path().extension() == ".yaml") available.insert(entry.path().stem().string());
  }
  const std::vector<std::string> names(available.begin(), available.end());
  throw LocatedError(where, fmt::format("no option '{}' for config group '{}'{}; {} (searched {})",
                                        limits::excerpt(option), limits::excerpt(group),
                                        did_you_mean(stem, names),
                                        names.empty() ? "this group has no options"
                                                      : "available: " + join_names(names),
                                        join_names(searched)));
}

std::size_t count_values(const Node& node) {
  std::size_t n = 1;
  for (const auto& item : node.items) n += count_values(item);
  for (const auto& entry : node.entries) n += count_values(entry.second);
  return n;
}

// One file of the composition, counted against the composition's limits.
Node Composer::load_counted(const fs::path& file, const SourceLocation& included_from) {
  if (++files_read > limits::kMaxComposedFiles)
    throw LocatedError(included_from, fmt::format("this composition reads more than {} files (counting a file "
                                                  "included twice twice); at most {} are read (docs/limits.md)",
                                                  limits::kMaxComposedFiles, limits::kMaxComposedFiles));
  if (chain.size() >= limits::kMaxIncludeDepth)
    throw LocatedError(included_from, fmt::format("defaults are nested more than {} files deep here; at most {} "
                                                  "(docs/limits.md)",
                                                  limits::kMaxIncludeDepth, limits::kMaxIncludeDepth));
  Node root = load_yaml_file(file.string());
  values_read += count_values(root);
  if (values_read > limits::kMaxYamlValues)
    throw LocatedError(root.where, fmt::format("the files of this composition hold more than {} values together; "
                                               "at most {} are accepted (docs/limits.md)",
                                               limits::kMaxYamlValues, limits::kMaxYamlValues));
  return root;
}

fs::path Composer::default_file(const Node& item, const fs::path& file, const std::string& item_key) const {
  fs::path path = fs::path(item.scalar);
  if (path.is_relative()) path = file.parent_path() / path;
  if (!is_file(path, item.where) && path.extension() != ".yaml") {
    fs::path with_extension = path;
    with_extension += ".yaml";
    if (is_file(with_extension, item.where)) path = with_extension;
  }
  if (!is_file(path, item.where)) {
    const std::string looked = limits::excerpt(path.string());
    throw LocatedError(item.where, fmt::format("{}: no such file '{}' (looked for {}{})", item_key,
                                               limits::excerpt(item.scalar), looked,
                                               path.extension() == ".yaml" ? "" : " and " + looked + ".yaml"));
  }
  return path.lexically_normal();
}

std::optional<Node> Composer::group_default(const Node& item, const std::string& item_key) {
  const std::string& group = item.entries[0].first;
  const Node& option_node = item.entries[0].second;
  const SourceLocation key_at = item.key_where.empty() ? item.where : item.key_where[0];
  std::string option;
  SourceLocation option_at = option_node.where;
  auto over = group_overrides.find(group);
  if (over != group_overrides.end()) {
    over->second.used = true;
    option = over->second.option;
    option_at = over->second.where;
  } else if (option_node.is_null()) {
    return std::nullopt;  // `group: null` selects nothing (as in Hydra)
  } else {
    if (!option_node.is_scalar())
      throw LocatedError(option_node.where, fmt::format("{}: expected an option name for group '{}', got {}",
                                                        item_key, group, option_node.describe()));
    option = option_node.scalar;
  }
  Node content = compose_file(find_group_file(group, option, option_at), option_at);
  Node wrapped;
  wrapped.kind = Node::Kind::Map;
  wrapped.where = item.where;
  wrapped.set(group, std::move(content), key_at);
  return wrapped;
}

Node Composer::compose_file(const fs::path& file, const SourceLocation& included_from) {
  const fs::path canonical = resolved_path(file);
  for (std::size_t i = 0; i < chain.size(); ++i) {
    if (chain[i] == canonical) {
      std::string cycle;
      for (std::size_t j = i; j < chain_names.size(); ++j) cycle += chain_names[j] + " -> ";
      throw LocatedError(included_from, "defaults cycle: " + cycle + file.string());
    }
  }
  Node root = load_counted(file, included_from);
  if (root.is_null()) {
    root.kind = Node::Kind::Map;
  } else if (!root.is_map()) {
    throw LocatedError(root.where, "expected a map of keys at the top of the file, got " + root.describe());
  }
  const Node* defaults = root.find("defaults");
  if (!defaults) return root;

  chain.push_back(canonical);
  chain_names.push_back(file.string());
  const Node defaults_list = *defaults;
  Node self = root;
  self.erase("defaults");
  Node result;
  result.kind = Node::Kind::Map;
  result.where = root.where;
  bool self_merged = false;

  if (!defaults_list.is_sequence() && !defaults_list.is_null())
    throw LocatedError(defaults_list.where,
                       "defaults: expected a list of file paths and 'group: option' items, got " +
                           defaults_list.describe());
  for (std::size_t index = 0; index < defaults_list.items.size(); ++index) {
    const Node& item = defaults_list.items[index];
    const std::string item_key = fmt::format("defaults[{}]", index);
    if (item.is_scalar()) {
      if (item.scalar == "_self_") {
        merge_into(result, self);
        self_merged = true;
        continue;
      }
      merge_into(result, compose_file(default_file(item, file, item_key), item.where));
    } else if (item.is_map() && item.entries.size() == 1) {
      if (std::optional<Node> wrapped = group_default(item, item_key)) merge_into(result, *wrapped);
    } else {
      throw LocatedError(item.where, fmt::format("{}: expected a file path or a single 'group: option' pair, got {}",
                                                 item_key, item.describe()));
    }
  }
  if (!self_merged) merge_into(result, self);  // the file's own keys win (Hydra's _self_ last)
  chain.pop_back();
  chain_names.pop_back();
  return result;
}

}  // namespace

namespace {

/// One command-line override: `key=value` (set, creating the key if needed), `+key=value`
/// (add a key that must not exist yet), `++key=value` (add or set), `~key[=value]` (delete).
struct Override {
  enum class Op { Set, Add, Force, Delete };
  Op op = Op::Set;
  std::string key;
  std::string value;
  bool has_value = false;
  SourceLocation where;
  std::string text;  // as typed, for messages
};

Override parse_override(const std::string& text, const SourceLocation& where) {
  Override over;
  over.where = where;
  try {  // keys and values alike: what a run folder's config.yaml cannot hold is refused
    check_yaml_characters(text, kCommandLine);
  } catch (const LocatedError& e) {
    throw LocatedError(where, fmt::format("override character {}: {}", e.where().column, e.message()));
  }
  over.text = text;
  std::string rest = text;
  if (rest.rfind("++", 0) == 0) {
    over.op = Override::Op::Force;
    rest = rest.substr(2);
  } else if (rest.rfind("+", 0) == 0) {
    over.op = Override::Op::Add;
    rest = rest.substr(1);
  } else if (rest.rfind("~", 0) == 0) {
    over.op = Override::Op::Delete;
    rest = rest.substr(1);
  }
  const std::size_t eq = rest.find('=');
  over.key = rest.substr(0, eq);
  over.has_value = eq != std::string::npos;
  if (over.has_value) over.value = rest.substr(eq + 1);
  check_key_parts(over.key, where, "override key");
  if (!is_valid_dotted_key(over.key) || (!over.has_value && over.op != Override::Op::Delete))
    throw LocatedError(where, fmt::format("expected KEY=VALUE, +KEY=VALUE (add a key), ++KEY=VALUE (add or set) or "
                                          "~KEY (delete a key), for example learner.params.l0=0.01 or "
                                          "learner=other_option; got '{}'",
                                          limits::excerpt(text)));
  return over;
}

Node parse_override_value(const Override& over, const std::string& text) {
  Node value;
  try {
    value = load_yaml_string(text, kCommandLine);
  } catch (const LocatedError& e) {
    throw LocatedError(over.where, fmt::format("in override '{}': {}", limits::excerpt(over.text), e.message()));
  }
  value.relocate(over.where);
  return value;
}

/// Removes the dotted key from `root`; false if it is not there.
bool erase_path(Node& root, const std::string& dotted) {
  const std::size_t dot = dotted.rfind('.');
  Node* parent = dot == std::string::npos ? &root : const_cast<Node*>(root.find_path(dotted.substr(0, dot)));
  return parent && parent->is_map() && parent->erase(dot == std::string::npos ? dotted : dotted.substr(dot + 1));
}

std::string one_line(const Node& node) { return flow_text(node); }

void apply_key_override(Node& root, const Override& over) {
  const Node* existing = root.find_path(over.key);
  switch (over.op) {
    case Override::Op::Delete: {
      if (!existing)
        throw LocatedError(over.where, fmt::format("cannot delete '{}': it is not a key of the composed config",
                                                   over.key));
      if (over.has_value && one_line(*existing) != one_line(parse_override_value(over, over.value)))
        throw LocatedError(over.where, fmt::format("cannot delete '{}={}': its value is {} (set at {})", over.key,
                                                   over.value, one_line(*existing), existing->where.str()));
      erase_path(root, over.key);
      return;
    }
    case Override::Op::Add:
      if (existing)
        throw LocatedError(over.where,
                           fmt::format("cannot add '{}': it is already set (to {}, at {}); use {}=VALUE to change it "
                                       "or ++{}=VALUE to set it either way",
                                       over.key, one_line(*existing), existing->where.str(), over.key, over.key));
      break;
    case Override::Op::Set:
    case Override::Op::Force: break;
  }
  set_path(root, over.key, parse_override_value(over, over.value), over.where);
}

/// Composes `path` with `overrides`; `groups` receives the keys set by a group option.
Node compose_tree(const std::string& path, const std::vector<Override>& overrides, std::set<std::string>* groups) {
  Composer composer;
  composer.top_dir = fs::path(path).parent_path();
  composer.conf_dirs = conf_search_dirs(composer.top_dir.empty() ? fs::path(".") : composer.top_dir);
  // A key without dots may name a defaults group; composition decides.
  for (const Override& over : overrides)
    if (over.key.find('.') == std::string::npos && (over.op == Override::Op::Set || over.op == Override::Op::Force))
      composer.group_overrides[over.key] = GroupOverride{over.value, over.where, false};
  if (!is_file(path, SourceLocation{path, 0, 0}))
    throw Error(fmt::format("no such experiment file '{}'", limits::excerpt(path)));

  Node root = composer.compose_file(fs::path(path), SourceLocation{path, 0, 0});
  root.erase("defaults");  // consumed: config.yaml is the composed result

  for (const Override& over : overrides) {
    auto group = composer.group_overrides.find(over.key);
    if (group != composer.group_overrides.end() && group->second.used) {
      if (groups) groups->insert(over.key);
      continue;
    }
    // `+group=option` adds a group the defaults list does not name, as in Hydra.
    if (over.op == Override::Op::Add && over.key.find('.') == std::string::npos && !root.find(over.key)) {
      fs::path file;
      try {
        file = composer.find_group_file(over.key, over.value, over.where);
      } catch (const LocatedError&) {
      }
      if (!file.empty()) {
        root.set(over.key, composer.compose_file(file, over.where), over.where);
        if (groups) groups->insert(over.key);
        continue;
      }
    }
    apply_key_override(root, over);
  }
  return root;
}

Node sequence_node(const SourceLocation& where) {
  Node n;
  n.kind = Node::Kind::Sequence;
  n.where = where;
  return n;
}

Node map_node(const SourceLocation& where) {
  Node n;
  n.kind = Node::Kind::Map;
  n.where = where;
  return n;
}

Node scalar_node(const std::string& text, const SourceLocation& where) {
  Node n;
  n.kind = Node::Kind::Scalar;
  n.scalar = text;
  n.where = where;
  return n;
}

/// The `sweep:` map of `root`, created if absent.
Node& sweep_section(Node& root, const SourceLocation& where) {
  Node* sweep = root.find("sweep");
  if (!sweep || !sweep->is_map()) {
    root.set("sweep", map_node(where), where);
    sweep = root.find("sweep");
  }
  return *sweep;
}

/// The `name` map inside `sweep:` (grid, labels), created if absent.
Node& sweep_map(Node& root, const std::string& name, const SourceLocation& where) {
  Node* sweep = &sweep_section(root, where);
  Node* inner = sweep->find(name);
  if (!inner || !inner->is_map()) {
    sweep->set(name, map_node(where), where);
    inner = sweep->find(name);
  }
  return *inner;
}

/// Puts axis `key` first in the grid map (a group axis replaces a whole section, so it
/// must come before axes that change keys inside that section).
void set_grid_axis(Node& grid, const std::string& key, Node values, const SourceLocation& where, bool first) {
  grid.erase(key);
  grid.set(key, std::move(values), where);
  if (!first || grid.entries.size() < 2) return;
  std::rotate(grid.entries.begin(), grid.entries.end() - 1, grid.entries.end());
  grid.key_where.resize(grid.entries.size(), where);
  std::rotate(grid.key_where.begin(), grid.key_where.end() - 1, grid.key_where.end());
}

}  // namespace

std::optional<std::vector<std::string>> sweep_values(const std::string& value) {
  std::string text = value;
  const auto trim = [](std::string s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.erase(s.begin());
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    return s;
  };
  text = trim(text);
  if (text.rfind("range(", 0) == 0 && text.back() == ')') {
    std::vector<double> args;
    bool integers = true;
    std::string inner = text.substr(6, text.size() - 7);
    std::size_t start = 0;
    while (start <= inner.size()) {
      const std::size_t comma = inner.find(',', start);
      const std::string arg = trim(inner.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      char* end = nullptr;
      const double v = std::strtod(arg.c_str(), &end);
      if (arg.empty() || *end != '\0' || !std::isfinite(v))
        throw Error(fmt::format("range(START, STOP[, STEP]): expected numbers, got '{}' in '{}'", arg, text));
      integers = integers && arg.find_first_of(".eE") == std::string::npos;
      args.push_back(v);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (args.size() < 2 || args.size() > 3)
      throw Error(fmt::format("range(START, STOP[, STEP]): expected 2 or 3 numbers, got '{}'", text));
    const double step = args.size() == 3 ? args[2] : 1.0;
    if (step == 0.0) throw Error(fmt::format("range(START, STOP, STEP): STEP must not be 0 in '{}'", text));
    std::vector<std::string> values;
    const auto one_more = [&](std::string value) {
      if (values.size() >= limits::kMaxSweepPoints)
        throw Error(fmt::format("{} has more than {} values (docs/limits.md)", limits::excerpt(text),
                                limits::kMaxSweepPoints));
      values.push_back(std::move(value));
    };
    // START + k STEP while below STOP (above it for a negative STEP), as Python's range.
    if (integers) {
      // Counted in integers, exact: beyond 2^53 a double skips integers (and a cast of one
      // beyond 2^63 is undefined; fuzz_overrides found it).
      constexpr double kExact = 9007199254740992.0;  // 2^53
      for (const double a : args)
        if (std::abs(a) > kExact)
          throw Error(fmt::format("range(START, STOP[, STEP]): integers of at most 2^53 = 9007199254740992 in size, "
                                  "got '{}'",
                                  limits::excerpt(text)));
      const auto first = static_cast<long long>(args[0]), stop = static_cast<long long>(args[1]);
      const auto stride = static_cast<long long>(step);
      // |v| stays below 2^54: the loop ends one stride past STOP at most.
      for (long long v = first; stride > 0 ? v < stop : v > stop; v += stride) one_more(fmt::format("{}", v));
    } else {
      for (long k = 0;; ++k) {
        const double v = args[0] + static_cast<double>(k) * step;
        if (step > 0 ? v >= args[1] : v <= args[1]) break;
        one_more(fmt::format("{}", v));
      }
    }
    if (values.empty()) throw Error(fmt::format("{} has no values", text));
    return values;
  }
  // Top-level commas: outside brackets, braces and quotes.
  std::vector<std::string> parts;
  int depth = 0;
  char quote = 0;
  std::string current;
  for (char c : text) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == ',' && depth == 0) {
      parts.push_back(trim(current));
      current.clear();
      continue;
    }
    current += c;
  }
  if (parts.empty()) return std::nullopt;
  parts.push_back(trim(current));
  // "a,,b" or "[]," is not a list of values (the YAML parser then says what is wrong).
  for (const std::string& part : parts)
    if (part.empty()) return std::nullopt;
  return parts;
}

namespace {
/// Whether `key` names a config group: a folder of that name in one of the conf folders.
bool is_group(const Composer& composer, const std::string& key) {
  std::error_code ec;
  for (const fs::path& dir : composer.conf_dirs)
    if (fs::is_directory(dir / key, ec)) return true;
  return false;
}
}  // namespace

Node apply_overrides(Node root, const std::string& origin_file, const std::vector<std::string>& overrides,
                     int first_override_index) {
  if (overrides.size() > limits::kMaxOverrides)
    throw LocatedError(SourceLocation{kCommandLine, first_override_index, 0},
                       fmt::format("{} overrides; at most {} are accepted (docs/limits.md)", overrides.size(),
                                   limits::kMaxOverrides));
  Composer composer;
  composer.top_dir = fs::path(origin_file).parent_path();
  composer.conf_dirs = conf_search_dirs(composer.top_dir.empty() ? fs::path(".") : composer.top_dir);
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    const SourceLocation where{kCommandLine, first_override_index + static_cast<int>(i), 0};
    const Override over = parse_override(overrides[i], where);
    if (over.has_value && sweep_values(over.value))
      throw LocatedError(where, fmt::format("'{}' gives several values; one value here (quote a value that holds a "
                                            "comma)",
                                            limits::excerpt(over.text)));
    const bool group = over.key.find('.') == std::string::npos && over.op != Override::Op::Delete &&
                       is_group(composer, over.key);
    if (group && over.op == Override::Op::Add && root.find(over.key))
      throw LocatedError(where, fmt::format("cannot add group '{}': it is already set; use {}={}", over.key,
                                            over.key, limits::excerpt(over.value)));
    if (group) root.set(over.key, composer.compose_file(composer.find_group_file(over.key, over.value, where), where),
                        where);
    else apply_key_override(root, over);
  }
  return root;
}

Node compose(const std::string& path, const std::vector<std::string>& overrides) {
  return compose(path, overrides, ComposeOptions{});
}

Node compose(const std::string& path, const std::vector<std::string>& overrides, int first_override_index) {
  ComposeOptions options;
  options.first_override_index = first_override_index;
  return compose(path, overrides, options);
}

Node compose(const std::string& path, const std::vector<std::string>& overrides, const ComposeOptions& options) {
  if (overrides.size() > limits::kMaxOverrides)
    throw LocatedError(SourceLocation{kCommandLine, options.first_override_index, 0},
                       fmt::format("{} overrides; at most {} are accepted (docs/limits.md)", overrides.size(),
                                   limits::kMaxOverrides));
  std::vector<Override> parsed;
  struct Axis {
    std::size_t override_index;
    std::vector<std::string> values;
  };
  std::vector<Axis> axes;
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    const SourceLocation where{kCommandLine, options.first_override_index + static_cast<int>(i), 0};
    Override over = parse_override(overrides[i], where);
    std::optional<std::vector<std::string>> values;
    if (over.has_value) {
      try {
        values = sweep_values(over.value);
      } catch (const Error& e) {
        throw LocatedError(where, fmt::format("in override '{}': {}", limits::excerpt(over.text), e.what()));
      }
    }
    if (values && !options.multirun)
      throw LocatedError(where, fmt::format("'{}' gives several values: add -m (--multirun) to sweep over them, or "
                                            "quote a value that holds a comma, e.g. '{}=\"{}\"'",
                                            limits::excerpt(over.text), limits::excerpt(over.key),
                                            limits::excerpt(over.value)));
    if (values && over.op == Override::Op::Delete)
      throw LocatedError(where, fmt::format("'{}': a deletion cannot sweep over values", limits::excerpt(over.text)));
    if (values) {
      if (over.key == "sweep" || over.key.rfind("sweep.", 0) == 0)
        throw LocatedError(where, "a sweep cannot vary its own settings");
      if (over.key == "launcher" || over.key.rfind("launcher.", 0) == 0)
        throw LocatedError(where, "a sweep cannot vary its launcher (the launcher runs all its points)");
      over.value = values->front();
      axes.push_back({i, *values});
    }
    parsed.push_back(std::move(over));
  }
  std::set<std::string> groups;
  Node root = compose_tree(path, parsed, &groups);

  for (const Axis& axis : axes) {
    const Override& over = parsed[axis.override_index];
    if (over.key == "seed") {
      Node seeds = sequence_node(over.where);
      for (const std::string& v : axis.values) seeds.items.push_back(parse_override_value(over, v));
      sweep_section(root, over.where).set("seeds", std::move(seeds), over.where);
      continue;
    }
    Node values = sequence_node(over.where);
    const bool group = groups.count(over.key) != 0;
    if (group) {
      // Each option is its own composition: the group's file with the experiment's keys on top.
      // The other axes are left out: each point sets their values over this option, and the
      // first value of one would otherwise be baked into every option.
      Node labels = sequence_node(over.where);
      for (const std::string& option : axis.values) {
        std::vector<Override> with_option;
        for (std::size_t k = 0; k < parsed.size(); ++k) {
          const bool other_axis = std::any_of(axes.begin(), axes.end(), [&](const Axis& a) {
            return a.override_index == k && k != axis.override_index;
          });
          if (!other_axis) with_option.push_back(parsed[k]);
          if (k == axis.override_index) with_option.back().value = option;
        }
        const Node composed = compose_tree(path, with_option, nullptr);
        const Node* section = composed.find(over.key);
        values.items.push_back(section ? *section : Node());
        labels.items.push_back(scalar_node(option, over.where));
      }
      sweep_map(root, "labels", over.where).set(over.key, std::move(labels), over.where);
    } else {
      for (const std::string& v : axis.values) values.items.push_back(parse_override_value(over, v));
    }
    set_grid_axis(sweep_map(root, "grid", over.where), over.key, std::move(values), over.where, group);
  }
  return root;
}

Node with_values(const Node& root, const std::vector<std::pair<std::string, Node>>& values) {
  Node copy = root;
  for (const auto& [key, value] : values) set_path(copy, key, value, value.where);
  return copy;
}

// ---------------------------------------------------------------------------------------
// Strict validation of the host's keys

namespace {

/// A host section read against its declaration (host_sections.hpp): unknown keys, types
/// and ranges are refused by read_section, as a plugin's params are; the structured keys
/// are left to get().
class Section {
 public:
  Section(const Node* node, const HostSection& declared, std::string path)
      : node_(node && !node->is_null() ? node : nullptr),
        path_(std::move(path)),
        params_(read_section(declared.specs, node_, path_, declared.structured)) {}

  const Params& params() const { return params_; }
  bool given(const std::string& key) const { return was_given(params_, key); }
  /// The node of a key (structured or not); nullptr if absent.
  const Node* get(const std::string& key) const { return node_ ? node_->find(key) : nullptr; }
  bool present() const { return node_ != nullptr; }

  [[noreturn]] void missing(const std::string& key, const std::string& why, const SourceLocation& fallback) const {
    throw LocatedError(node_ ? node_->where : fallback,
                       fmt::format("{}missing required key '{}' ({})", path_.empty() ? "" : path_ + ": ", key, why));
  }
  /// A non-empty string key ("name", "output.dir").
  std::string non_empty(const std::string& key, const std::string& what) const {
    const std::string& value = params_.get_string(key);
    if (value.empty() && given(key))
      throw LocatedError(get(key)->where, fmt::format("{}: expected {}, got ''", join_key(path_, key), what));
    return value;
  }

 private:
  const Node* node_;
  std::string path_;
  Params params_;
};

const HostSection& plugin_choice_section() {
  static const HostSection section{"", "a plugin section", {ParamSpec::string("plugin", "", "the plugin's name")},
                                   {"params"}};
  return section;
}

std::string read_string(const Node& node, const std::string& path) {
  return at_key(path, [&]() -> std::string {
    if (node.is_scalar()) return node.scalar;
    throw LocatedError(node.where, "expected a string, got " + node.describe());
  });
}

// A relative path is taken relative to the file that wrote it (command-line values: the
// working directory), so that included files can name paths next to themselves.
std::string resolve_path(const std::string& value, const SourceLocation& where) {
  fs::path path(value);
  if (path.is_relative()) {
    const bool from_file = !where.file.empty() && where.file.front() != '<';
    path = (from_file ? fs::path(where.file).parent_path() : fs::path()) / path;
  }
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  return (ec ? path : absolute).lexically_normal().string();
}

// The deepest existing map along `dotted` and its keys, for a "did you mean" on sweep keys.
std::vector<std::string> sibling_keys(const Node& root, const std::string& dotted, std::string* prefix) {
  const std::vector<std::string> parts = split_dotted(dotted);
  const Node* node = &root;
  std::string walked;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    const Node* child = node->find(parts[i]);
    if (!child || !child->is_map()) break;
    node = child;
    walked = join_key(walked, parts[i]);
  }
  std::vector<std::string> keys;
  for (const auto& entry : node->entries) keys.push_back(join_key(walked, entry.first));
  *prefix = walked;
  return keys;
}

// Refuses a sweep of more than limits::kMaxSweepPoints points before anything is built
// for its points (the product is checked as it grows, so it cannot overflow).
void check_sweep_size(const Sweep& sweep) {
  std::size_t points = std::max<std::size_t>(1, sweep.seeds.size());
  bool too_many = points > limits::kMaxSweepPoints;
  std::vector<std::string> shape;
  for (const auto& axis : sweep.grid) {
    shape.push_back(fmt::format("{} ({})", axis.second.size(), limits::excerpt(axis.first)));
    too_many = too_many || axis.second.size() > limits::kMaxSweepPoints / points;
    if (!too_many) points *= axis.second.size();
  }
  if (!sweep.seeds.empty()) shape.push_back(fmt::format("{} seeds", sweep.seeds.size()));
  if (too_many) {
    std::string product;
    for (const auto& part : shape) product += (product.empty() ? "" : " x ") + part;
    throw LocatedError(sweep.where, fmt::format("sweep: {} makes more than {} points, the most one sweep may have "
                                                "(docs/limits.md)",
                                                product, limits::kMaxSweepPoints));
  }
}

Sweep read_sweep(const Node& node, const Node& root) {
  Sweep sweep;
  sweep.where = node.where;
  const Section keys(&node, sweep_schema(), "sweep");
  if (const Node* grid = keys.get("grid"); grid && !grid->is_map() && !grid->is_null())
    throw LocatedError(grid->where, "sweep.grid: expected a map of dotted config keys to lists of values, got " +
                                        grid->describe());
  if (const Node* grid = keys.get("grid"); grid && grid->is_map()) {
    if (grid->entries.size() > limits::kMaxSweepAxes)
      throw LocatedError(grid->where, fmt::format("sweep.grid: {} keys; at most {} are accepted (docs/limits.md)",
                                                  grid->entries.size(), limits::kMaxSweepAxes));
    for (std::size_t i = 0; i < grid->entries.size(); ++i) {
      const auto& [key, values] = grid->entries[i];
      const SourceLocation& key_at = i < grid->key_where.size() ? grid->key_where[i] : grid->where;
      check_key_parts(key, key_at, "sweep.grid key");
      if (!is_valid_dotted_key(key))
        throw LocatedError(key_at, fmt::format("sweep.grid: expected a dotted config key, got '{}'",
                                               limits::excerpt(key)));
      if (key == "sweep" || key.rfind("sweep.", 0) == 0)
        throw LocatedError(key_at, "sweep.grid: a sweep cannot vary its own settings");
      if (key == "launcher" || key.rfind("launcher.", 0) == 0)
        throw LocatedError(key_at, "sweep.grid: a sweep cannot vary its launcher (the launcher runs all its points)");
      if (!root.find_path(key)) {
        std::string prefix;
        std::vector<std::string> nearby = sibling_keys(root, key, &prefix);
        nearby.erase(std::remove(nearby.begin(), nearby.end(), "sweep"), nearby.end());
        const std::string hint =
            key == "seed" ? "; use sweep.seeds to repeat over seeds" : did_you_mean(key, nearby);
        throw LocatedError(key_at,
                           fmt::format("sweep.grid: '{}' is not a key of the composed config{} (only keys written "
                                       "in the config can be swept: write it with its default value first)",
                                       limits::excerpt(key), hint));
      }
      if (!values.is_sequence() || values.items.empty())
        throw LocatedError(values.where, fmt::format("sweep.grid.{}: expected a non-empty list of values, got {}",
                                                     limits::excerpt(key), values.describe()));
      sweep.grid.emplace_back(key, values.items);
    }
  }
  if (const Node* labels = keys.get("labels"); labels && !labels->is_null()) {
    if (!labels->is_map())
      throw LocatedError(labels->where, "sweep.labels: expected a map of grid keys to lists of names, got " +
                                            labels->describe());
    for (std::size_t i = 0; i < labels->entries.size(); ++i) {
      const std::string& key = labels->entries[i].first;
      const Node& names = labels->entries[i].second;
      const SourceLocation& key_at = i < labels->key_where.size() ? labels->key_where[i] : labels->where;
      const auto axis = std::find_if(sweep.grid.begin(), sweep.grid.end(), [&](const auto& a) { return a.first == key; });
      if (axis == sweep.grid.end())
        throw LocatedError(key_at, fmt::format("sweep.labels: '{}' is not a key of sweep.grid", key));
      if (!names.is_sequence() || names.items.size() != axis->second.size())
        throw LocatedError(names.where, fmt::format("sweep.labels.{}: expected a list of {} names, one per value of "
                                                    "sweep.grid.{}, got {}",
                                                    key, axis->second.size(), key, names.describe()));
      std::vector<std::string>& out = sweep.labels[key];
      for (std::size_t k = 0; k < names.items.size(); ++k) {
        out.push_back(read_string(names.items[k], fmt::format("sweep.labels.{}[{}]", key, k)));
        if (out.back().empty())
          throw LocatedError(names.items[k].where, fmt::format("sweep.labels.{}[{}]: expected a name, got ''", key, k));
      }
    }
  }
  if (keys.given("seeds")) {
    const std::vector<std::int64_t>& seeds = keys.params().get_int_list("seeds");
    if (seeds.empty())
      throw LocatedError(keys.get("seeds")->where, "sweep.seeds: expected a non-empty list of integers in [0, inf), got []");
    for (const std::int64_t seed : seeds) sweep.seeds.push_back(static_cast<std::uint64_t>(seed));
  }
  check_sweep_size(sweep);
  return sweep;
}

Schedule read_schedule(const Node* node, bool phases_required, const std::string& task,
                       const SourceLocation& fallback) {
  Schedule schedule;
  const Section keys(node, schedule_schema(), "schedule");
  schedule.shuffle = keys.params().get_bool("shuffle");
  schedule.limit_train = static_cast<std::size_t>(keys.params().get_int("limit_train"));
  schedule.limit_test = static_cast<std::size_t>(keys.params().get_int("limit_test"));
  const Node* phases = keys.get("phases");
  if (!phases) {
    if (!phases_required) return schedule;
    if (!keys.present())
      throw LocatedError(fallback, "missing required key 'schedule' (with 'phases': the training phases and their "
                                   "epochs, needed for task: " + task + ")");
    keys.missing("phases", "a list of {phase: NAME, epochs: N}, needed for task: " + task, fallback);
  }
  if (!phases->is_sequence() || phases->items.empty())
    throw LocatedError(phases->where, "schedule.phases: expected a non-empty list of {phase: NAME, epochs: N}, got " +
                                          phases->describe());
  for (std::size_t i = 0; i < phases->items.size(); ++i) {
    const Node& item = phases->items[i];
    const std::string path = fmt::format("schedule.phases[{}]", i);
    if (!item.is_map())
      throw LocatedError(item.where, fmt::format("{}: expected a map {{phase: NAME, epochs: N}}, got {}", path,
                                                 item.describe()));
    const Section phase_keys(&item, phase_schema(), path);
    Phase phase;
    phase.where = item.where;
    if (!phase_keys.given("phase")) phase_keys.missing("phase", "the learner's phase name, e.g. pretrain", item.where);
    phase.phase = phase_keys.params().get_string("phase");
    phase.epochs = static_cast<int>(phase_keys.params().get_int("epochs"));
    schedule.phases.push_back(std::move(phase));
  }
  return schedule;
}


const TaskSchema& find_schema(const std::vector<TaskSchema>& tasks, const std::string& name, const Node& at) {
  std::vector<std::string> names;
  for (const TaskSchema& t : tasks) {
    if (t.name == name) return t;
    names.push_back(t.name);
  }
  std::string expected;
  for (std::size_t i = 0; i < names.size(); ++i)
    expected += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  throw LocatedError(at.where, fmt::format("task: expected {}, got '{}'{}", expected, name, did_you_mean(name, names)));
}

// The owner of a task section that this experiment's task does not have, for the message.
std::string section_owner(const std::vector<TaskSchema>& tasks, const std::string& key) {
  for (const TaskSchema& t : tasks) {
    for (const auto& section : t.plugin_sections)
      if (section.first == key) return t.name;
    for (const auto& section : t.settings_sections)
      if (section == key) return t.name;
  }
  return "";
}

// The task's own sections: each plugin section required, settings sections maps.
void read_task_sections(const Section& top, const Node& root, const TaskSchema& task, const SourceLocation& file_start,
                        Experiment& exp) {
  for (const auto& [section, kind] : task.plugin_sections) {
    if (const Node* v = top.get(section)) exp.task_plugins[section] = read_plugin_choice(*v, section, kind);
    else top.missing(section, fmt::format("the {} plugin, needed for task: {}", to_string(kind), task.name), file_start);
  }
  for (const std::string& section : task.settings_sections) {
    Node settings;
    settings.where = root.where;
    if (const Node* v = top.get(section)) {
      if (!v->is_map() && !v->is_null())
        throw LocatedError(v->where, fmt::format("{}: expected a map of task: {} settings, got {}", section, task.name,
                                                 v->describe()));
      settings = *v;
    }
    exp.task_settings[section] = std::move(settings);
  }
}

}  // namespace

PluginChoice read_plugin_choice(const Node& node, const std::string& section, PluginKind kind) {
  PluginChoice choice;
  choice.section = section;
  choice.kind = kind;
  choice.where = node.where;
  choice.plugin_where = node.where;
  const Section keys(&node, plugin_choice_section(), section);
  if (!keys.given("plugin")) keys.missing("plugin", "the name of the " + section + " plugin to use", node.where);
  choice.plugin_where = keys.get("plugin")->where;
  choice.plugin = keys.non_empty("plugin", "a plugin name");
  if (const Node* params = keys.get("params")) {
    if (!params->is_map() && !params->is_null())
      throw LocatedError(params->where,
                         fmt::format("{}.params: expected a map of parameters, got {}", section, params->describe()));
    choice.params = *params;
  } else {
    choice.params.where = node.where;
  }
  return choice;
}

const PluginChoice& Experiment::plugin_section(const std::string& section) const {
  const auto it = task_plugins.find(section);
  if (it == task_plugins.end())
    throw Error(fmt::format("host bug: task '{}' declares no plugin section '{}'", task, section));
  return it->second;
}

const Node& Experiment::settings(const std::string& section) const {
  const auto it = task_settings.find(section);
  if (it == task_settings.end())
    throw Error(fmt::format("host bug: task '{}' declares no settings section '{}'", task, section));
  return it->second;
}

Experiment parse_experiment(const Node& root, const std::string& file, const std::vector<TaskSchema>& tasks) {
  if (!root.is_map())
    throw LocatedError(root.where, "expected a map of experiment keys at the top, got " + root.describe());
  Experiment exp;
  exp.file = file;
  exp.resolved = root;
  HostSection declared = top_schema();
  for (const TaskSchema& t : tasks) {
    for (const auto& section : t.plugin_sections) declared.structured.push_back(section.first);
    for (const auto& section : t.settings_sections) declared.structured.push_back(section);
  }
  const Section top(&root, declared, "");
  const Params& keys = top.params();
  const SourceLocation file_start = root.where.file.empty() ? SourceLocation{file, 1, 1} : root.where;

  exp.name = top.given("name") ? top.non_empty("name", "a non-empty name") : fs::path(file).stem().string();
  exp.description = keys.get_string("description");
  exp.seed = static_cast<std::uint64_t>(keys.get_int("seed"));
  exp.task = keys.get_string("task");
  const TaskSchema& task = find_schema(tasks, exp.task, top.given("task") ? *top.get("task") : root);

  if (top.given("data_dir")) exp.data_dir = resolve_path(keys.get_string("data_dir"), top.get("data_dir")->where);
  else exp.data_dir = default_data_dir();
  if (top.given("plugin_path")) {
    const Node& list = *top.get("plugin_path");
    const std::vector<std::string>& folders = keys.get_string_list("plugin_path");
    for (std::size_t i = 0; i < folders.size(); ++i) exp.plugin_path.push_back(resolve_path(folders[i], list.items[i].where));
  }

  if (top.given("init_from") && !keys.get_string("init_from").empty()) {
    exp.init_from_where = top.get("init_from")->where;
    exp.init_from = resolve_path(keys.get_string("init_from"), exp.init_from_where);
  }

  if (const Node* v = top.get("dataset")) exp.dataset = read_plugin_choice(*v, "dataset", PluginKind::Dataset);
  else if (task.needs_dataset) top.missing("dataset", "the dataset plugin, needed for task: " + task.name, file_start);
  else {
    exp.dataset.section = "dataset";
    exp.dataset.kind = PluginKind::Dataset;
  }

  if (const Node* v = top.get("learner")) exp.learner = read_plugin_choice(*v, "learner", PluginKind::Learner);
  else top.missing("learner", "the learner plugin", file_start);

  // A section of another task is an error here, not silently ignored.
  for (std::size_t i = 0; i < root.entries.size(); ++i) {
    const std::string& key = root.entries[i].first;
    const std::string owner = section_owner(tasks, key);
    if (owner.empty() || owner == task.name) continue;
    throw LocatedError(i < root.key_where.size() ? root.key_where[i] : root.where,
                       fmt::format("{}: only used with task: {} (this experiment is task: {})", key, owner, task.name));
  }
  read_task_sections(top, root, task, file_start, exp);

  exp.schedule = read_schedule(top.get("schedule"), task.needs_phases, task.name, file_start);

  {
    const Section evaluation(top.get("evaluation"), evaluation_schema(), "evaluation");
    exp.evaluation.train_metrics = evaluation.params().get_bool("train_metrics");
    exp.evaluation.every_epochs = static_cast<int>(evaluation.params().get_int("every_epochs"));
  }
  {
    const Section output(top.get("output"), output_schema(), "output");
    exp.output.dir = output.non_empty("dir", "a folder name");
    exp.output.plots = output.params().get_bool("plots");
    exp.output.checkpoint = output.params().get_bool("checkpoint");
    exp.output.checkpoint_seconds = output.params().get_real("checkpoint_seconds");
  }
  if (const Node* v = top.get("sweep"); v && !v->is_null()) exp.sweep = read_sweep(*v, root);
  exp.launcher = read_launcher_settings(top.get("launcher"), file_start);
  return exp;
}

// ---------------------------------------------------------------------------------------
// Plugin params

namespace {

struct GivenParam {
  const Node* value;
  SourceLocation key_at;
};

// "got -1" for scalars as written, "got a list" otherwise.
std::string shown(const Node& node) {
  if (node.is_scalar()) return node.quoted ? "\"" + node.scalar + "\"" : node.scalar;
  return node.describe();
}

bool is_spec_name(const ParamSpecs& specs, const std::string& name) {
  for (const auto& s : specs)
    if (s.name == name) return true;
  return false;
}

bool is_spec_prefix(const ParamSpecs& specs, const std::string& prefix) {
  for (const auto& s : specs)
    if (s.name.size() > prefix.size() && s.name.compare(0, prefix.size(), prefix) == 0 && s.name[prefix.size()] == '.')
      return true;
  return false;
}

std::vector<std::string> spec_names_and_prefixes(const ParamSpecs& specs) {
  std::vector<std::string> names;
  for (const auto& s : specs) {
    names.push_back(s.name);
    for (std::size_t dot = s.name.find('.'); dot != std::string::npos; dot = s.name.find('.', dot + 1))
      names.push_back(s.name.substr(0, dot));
  }
  return names;
}

std::string known_list(const ParamSpecs& specs, const std::vector<std::string>& structured = {}) {
  if (specs.empty() && structured.empty()) return "this plugin takes no parameters";
  std::vector<std::string> names;
  for (const auto& s : specs) names.push_back(s.name);
  names.insert(names.end(), structured.begin(), structured.end());
  return "known: " + join_names(names);
}

std::string unknown_key_message(const std::string& section, const std::string& key, std::vector<std::string> candidates,
                                const std::string& known) {
  return fmt::format("{}unknown key '{}'{}; {}", section.empty() ? "" : section + ": ", key,
                     did_you_mean(key, candidates), known);
}

// Flattens nested maps to dotted spec names ("pretrain: {l0: 1}" and "pretrain.l0: 1").
void collect_given(const Node& map, const std::string& prefix, const ParamSpecs& specs, const std::string& section,
                   const std::vector<std::string>& structured, std::map<std::string, GivenParam>& given) {
  for (std::size_t i = 0; i < map.entries.size(); ++i) {
    const auto& [key, value] = map.entries[i];
    const std::string full = join_key(prefix, key);
    const SourceLocation& key_at = i < map.key_where.size() ? map.key_where[i] : map.where;
    if (prefix.empty() && std::find(structured.begin(), structured.end(), full) != structured.end()) continue;
    if (is_spec_name(specs, full)) {
      auto previous = given.find(full);
      if (previous != given.end())
        throw LocatedError(key_at, fmt::format("{}.{}: set twice (also at {})", section, full,
                                               previous->second.key_at.str()));
      given.emplace(full, GivenParam{&value, key_at});
    } else if (is_spec_prefix(specs, full)) {
      if (!value.is_map()) {
        std::vector<std::string> inner;
        for (const auto& s : specs)
          if (s.name.compare(0, full.size() + 1, full + ".") == 0) inner.push_back(s.name.substr(full.size() + 1));
        throw LocatedError(value.where, fmt::format("{}.{}: expected a map with keys {}, got {}", section, full,
                                                    join_names(inner), value.describe()));
      }
      collect_given(value, full, specs, section, structured, given);
    } else {
      std::vector<std::string> candidates = spec_names_and_prefixes(specs);
      candidates.insert(candidates.end(), structured.begin(), structured.end());
      throw LocatedError(key_at, unknown_key_message(section, full, candidates, known_list(specs, structured)));
    }
  }
}

// Parses a location string written by SourceLocation::str() back ("exp.yaml:12:7").
std::optional<SourceLocation> parse_location(const std::string& text) {
  SourceLocation where;
  const std::size_t last = text.rfind(':');
  if (last == std::string::npos) return std::nullopt;
  auto number = [](const std::string& s) -> int {
    if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), ::isdigit)) return -1;
    return std::stoi(s);
  };
  const int tail = number(text.substr(last + 1));
  if (tail < 0) return std::nullopt;
  const std::size_t before = last == 0 ? std::string::npos : text.rfind(':', last - 1);
  const int middle = before == std::string::npos ? -1 : number(text.substr(before + 1, last - before - 1));
  if (middle >= 0) {
    where.file = text.substr(0, before);
    where.line = middle;
    where.column = tail;
  } else {
    where.file = text.substr(0, last);
    where.line = tail;
  }
  return where;
}

Params build_params_located(const ParamSpecs& specs, const Node& params, const std::string& section,
                            const PluginRegistry& registry, const HostContext& context,
                            std::map<std::string, SourceLocation>& locations,
                            const std::vector<std::string>& structured = {});

// YAML `sigmoid` or `{name: leaky_relu, slope: 0.1}` -> a built activation plugin.
ActivationPtr build_activation(const Node& node, const std::string& path, const PluginRegistry& registry,
                               const HostContext& context) {
  const Node* name_node = nullptr;
  Node plugin_params;
  plugin_params.where = node.where;
  if (node.is_scalar()) {
    name_node = &node;
  } else if (node.is_map()) {
    name_node = node.find("name");
    if (!name_node)
      throw LocatedError(node.where, path + ": expected an activation map with a 'name' key, e.g. "
                                            "{name: leaky_relu, slope: 0.1}");
    plugin_params = node;
    plugin_params.erase("name");
  } else {
    throw LocatedError(node.where, fmt::format("{}: expected an activation (a plugin name such as sigmoid, or "
                                               "{{name: leaky_relu, slope: 0.1}}), got {}",
                                               path, node.describe()));
  }
  const std::string name = read_string(*name_node, path + (node.is_map() ? ".name" : ""));
  const PluginRecord* record = nullptr;
  try {
    record = &registry.require(PluginKind::Activation, name);
  } catch (const LocatedError&) {
    throw;
  } catch (const Error& e) {
    throw LocatedError(name_node->where, path + ": " + e.what());
  }
  std::map<std::string, SourceLocation> locations;
  const Params built = build_params_located(record->params, plugin_params, path, registry, context, locations);
  try {
    return registry.create_shared<Activation>(*record, built, context);
  } catch (const ConfigError& e) {
    auto at = locations.find(e.param());
    throw LocatedError(at != locations.end() ? at->second : node.where,
                       fmt::format("{}.{}: expected {}", path, e.param(), e.expected()));
  } catch (const std::exception& e) {
    throw LocatedError(node.where, fmt::format("{}: activation '{}' could not be built: {}", path, name, e.what()));
  }
}

ActivationPtr build_default_activation(const ParamSpec& spec, const std::string& path, const SourceLocation& where,
                                       const PluginRegistry& registry, const HostContext& context) {
  Node name;
  name.kind = Node::Kind::Scalar;
  name.scalar = spec.default_activation;
  name.where = where;
  try {
    return build_activation(name, path, registry, context);
  } catch (const LocatedError& e) {
    throw LocatedError(where, fmt::format("{} (the default activation of {})", e.message(), path));
  }
}

template <class T, class Read>
std::vector<T> read_list(const Node& node, const std::string& path, Read&& read) {
  if (!node.is_sequence())
    throw LocatedError(node.where, fmt::format("{}: expected a list, got {}", path, node.describe()));
  std::vector<T> values;
  values.reserve(node.items.size());
  for (std::size_t i = 0; i < node.items.size(); ++i) {
    const Node& item = node.items[i];
    values.push_back(at_key(fmt::format("{}[{}]", path, i), [&] { return read(item); }));
  }
  return values;
}

ParamValue read_param(const ParamSpec& spec, const Node& node, const std::string& path, const PluginRegistry& registry,
                      const HostContext& context) {
  auto as_string = [](const Node& n) -> std::string {
    if (!n.is_scalar()) throw LocatedError(n.where, "expected a string, got " + n.describe());
    return n.scalar;
  };
  switch (spec.type) {
    case ParamType::Bool: return at_key(path, [&] { return node.as_bool(); });
    case ParamType::Int: return static_cast<std::int64_t>(at_key(path, [&] { return node.as_int(); }));
    case ParamType::Real: return at_key(path, [&] { return node.as_double(); });
    case ParamType::String: return at_key(path, [&] { return as_string(node); });
    case ParamType::IntList:
      return read_list<std::int64_t>(node, path, [](const Node& n) { return static_cast<std::int64_t>(n.as_int()); });
    case ParamType::RealList: return read_list<double>(node, path, [](const Node& n) { return n.as_double(); });
    case ParamType::StringList: return read_list<std::string>(node, path, as_string);
    case ParamType::Activation: return build_activation(node, path, registry, context);
    case ParamType::ActivationList: {
      std::vector<ActivationPtr> list;
      if (!node.is_sequence()) {
        list.push_back(build_activation(node, path, registry, context));  // one for every layer
        return list;
      }
      for (std::size_t i = 0; i < node.items.size(); ++i)
        list.push_back(build_activation(node.items[i], fmt::format("{}[{}]", path, i), registry, context));
      return list;
    }
  }
  throw Error("unknown parameter type");
}

// Points a range error at the first list element that breaks the rule, not at the list.
const Node& offending_element(const ParamSpec& spec, const ParamValue& value, const Node& node, std::string* path) {
  auto first_bad = [&](const auto& list) -> std::ptrdiff_t {
    using Vector = std::decay_t<decltype(list)>;
    for (std::size_t i = 0; i < list.size(); ++i)
      if (!spec.check(ParamValue(Vector{list[i]})).empty()) return static_cast<std::ptrdiff_t>(i);
    return -1;
  };
  std::ptrdiff_t bad = -1;
  if (const auto* v = std::get_if<std::vector<std::int64_t>>(&value)) bad = first_bad(*v);
  if (const auto* v = std::get_if<std::vector<double>>(&value)) bad = first_bad(*v);
  if (const auto* v = std::get_if<std::vector<std::string>>(&value)) bad = first_bad(*v);
  if (bad < 0 || !node.is_sequence() || static_cast<std::size_t>(bad) >= node.items.size()) return node;
  *path = fmt::format("{}[{}]", *path, bad);
  return node.items[static_cast<std::size_t>(bad)];
}

Params build_params_located(const ParamSpecs& specs, const Node& params, const std::string& section,
                            const PluginRegistry& registry, const HostContext& context,
                            std::map<std::string, SourceLocation>& locations,
                            const std::vector<std::string>& structured) {
  if (!params.is_map() && !params.is_null())
    throw LocatedError(params.where, fmt::format("{}: expected a map of parameters ({}), got {}", section,
                                                 known_list(specs, structured), params.describe()));
  std::map<std::string, GivenParam> given;
  if (params.is_map()) collect_given(params, "", specs, section, structured, given);

  Params result;
  for (const auto& spec : specs) {
    const std::string path = join_key(section, spec.name);
    auto it = given.find(spec.name);
    if (it == given.end()) {
      ParamValue value = spec.default_value;
      if (spec.type == ParamType::Activation) {
        value = build_default_activation(spec, path, params.where, registry, context);
      } else if (spec.type == ParamType::ActivationList) {
        value = std::vector<ActivationPtr>{build_default_activation(spec, path, params.where, registry, context)};
      }
      const std::string problem = spec.check(value);
      if (!problem.empty())
        throw Error(fmt::format("plugin bug: the default of {} does not satisfy its own rule (expected {})", path,
                                problem));
      result.set(spec.name, std::move(value));
      result.set_source(spec.name, "default");
      continue;
    }
    const Node& node = *it->second.value;
    ParamValue value = read_param(spec, node, path, registry, context);
    const std::string problem = spec.check(value);
    if (!problem.empty()) {
      std::string element_path = path;
      const Node& bad = offending_element(spec, value, node, &element_path);
      const std::string hint = bad.is_scalar() && !spec.choices.empty() ? did_you_mean(bad.scalar, spec.choices) : "";
      throw LocatedError(bad.where, fmt::format("{}: expected {}, got {}{}", element_path, problem, shown(bad), hint));
    }
    result.set(spec.name, std::move(value));
    const SourceLocation where = node.where.file.empty() ? it->second.key_at : node.where;
    result.set_source(spec.name, where.str());
    locations[spec.name] = where;
  }
  return result;
}

}  // namespace

Params build_params(const ParamSpecs& specs, const Node& params, const std::string& section,
                    const PluginRegistry& registry, const HostContext& context) {
  std::map<std::string, SourceLocation> locations;
  return build_params_located(specs, params, section, registry, context, locations);
}

Params read_section(const ParamSpecs& specs, const Node* node, const std::string& section,
                    const std::vector<std::string>& structured) {
  static const PluginRegistry no_plugins;  // host sections declare no activation
  Node empty;
  if (node) empty.where = node->where;
  std::map<std::string, SourceLocation> locations;
  return build_params_located(specs, node ? *node : empty, section, no_plugins, HostContext{}, locations, structured);
}

bool was_given(const Params& params, const std::string& name) { return params.source(name) != "default"; }

LocatedError locate_config_error(const ConfigError& error, const Params& params, const std::string& section,
                                 const SourceLocation& fallback) {
  SourceLocation where = fallback;
  if (params.has(error.param()))
    if (auto parsed = parse_location(params.source(error.param()))) where = *parsed;
  return LocatedError(where, fmt::format("{}: expected {}", join_key(section, error.param()), error.expected()));
}

}  // namespace colearn::host::config
