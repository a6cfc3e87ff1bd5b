// The binder (bind.hpp): ParamSpecs-declared sections and plugin params read from the
// config tree with located errors.
#include "host/config/bind.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <optional>

#include <fmt/format.h>

#include "host/config/keys.hpp"
#include "host/config/suggest.hpp"
#include "host/registry/registry.hpp"

namespace colearn::host::config {

namespace fs = std::filesystem;

BoundSection::BoundSection(const Node* node, const HostSection& declared, std::string path)
    : node_(node && !node->is_null() ? node : nullptr),
      path_(std::move(path)),
      params_(read_section(declared.specs, node_, path_, declared.structured_names())) {}

void BoundSection::missing(const std::string& key, const std::string& why, const SourceLocation& fallback) const {
  throw LocatedError(node_ ? node_->where : fallback,
                     fmt::format("{}missing required key '{}' ({})", path_.empty() ? "" : path_ + ": ", key, why));
}

std::string BoundSection::non_empty(const std::string& key, const std::string& what) const {
  const std::string& value = params_.get_string(key);
  if (value.empty() && given(key))
    throw LocatedError(get(key)->where, fmt::format("{}: expected {}, got ''", join_key(path_, key), what));
  return value;
}

namespace {

const HostSection& plugin_choice_section() {
  static const HostSection section{"",
                                   "a plugin section",
                                   {ParamSpec::string("plugin", "", "the plugin's name")},
                                   {{"params", "map", "the plugin's parameters"}}};
  return section;
}

}  // namespace

std::string read_string(const Node& node, const std::string& path) {
  return at_key(path, [&]() -> std::string {
    if (node.is_scalar()) return node.scalar;
    throw LocatedError(node.where, "expected a string, got " + node.describe());
  });
}

// Included files can name paths next to themselves.
std::string resolve_path(const std::string& value, const SourceLocation& where) {
  if (value.rfind("colearn:", 0) == 0) return value;  // a file shipped with colearn: the plugin finds it
  fs::path path(value);
  if (path.is_relative() && !where.relative_to.empty()) {
    path = fs::path(where.relative_to) / path;
  } else if (path.is_relative()) {
    const bool from_file = !where.file.empty() && where.file.front() != '<';
    path = (from_file ? fs::path(where.file).parent_path() : fs::path()) / path;
  }
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  return (ec ? path : absolute).lexically_normal().string();
}


PluginChoice read_plugin_choice(const Node& node, const std::string& section, PluginKind kind) {
  PluginChoice choice;
  choice.section = section;
  choice.kind = kind;
  choice.where = node.where;
  choice.plugin_where = node.where;
  const BoundSection keys(&node, plugin_choice_section(), section);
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

/// A path parameter's value with every relative path made absolute by the path rule
/// (resolve_path, at the node that wrote it); "" stays "".
ParamValue resolved_paths(const ParamValue& value, const Node& node) {
  if (const auto* text = std::get_if<std::string>(&value))
    return text->empty() ? value : ParamValue(resolve_path(*text, node.where));
  if (const auto* list = std::get_if<std::vector<std::string>>(&value)) {
    std::vector<std::string> out;
    for (std::size_t i = 0; i < list->size(); ++i) {
      const SourceLocation& at = i < node.items.size() ? node.items[i].where : node.where;
      out.push_back((*list)[i].empty() ? (*list)[i] : resolve_path((*list)[i], at));
    }
    return out;
  }
  return value;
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
    if (spec.path) value = resolved_paths(value, node);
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
