// Host sections with a fixed set of keys and their typed readers.
#include "host/config/section.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "host/config/suggest.hpp"

namespace colearn::host::config {

Section::Section(const Node* node, std::string path, std::vector<std::string> known)
    : node_(node), path_(std::move(path)), known_(std::move(known)) {
  if (node_ && node_->is_null()) node_ = nullptr;
  if (node_ && !node_->is_map())
    throw LocatedError(node_->where, fmt::format("{}: expected a map with keys {}, got {}", path_, join_names(known_),
                                                 node_->describe()));
  if (!node_) return;
  for (std::size_t i = 0; i < node_->entries.size(); ++i) {
    const std::string& key = node_->entries[i].first;
    if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
    const SourceLocation& at = i < node_->key_where.size() ? node_->key_where[i] : node_->where;
    const std::string suggestion = did_you_mean(key, known_);
    throw LocatedError(at, fmt::format("{}unknown key '{}'{}", path_.empty() ? "" : path_ + ": ", key,
                                       suggestion.empty() ? "; expected one of: " + join_names(known_) : suggestion));
  }
}

std::string Section::key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void Section::missing(const std::string& key, const std::string& why, const SourceLocation& fallback) const {
  throw LocatedError(node_ ? node_->where : fallback,
                     fmt::format("{}missing required key '{}' ({})", path_.empty() ? "" : path_ + ": ", key, why));
}

std::string read_string(const Node& node, const std::string& path) {
  return at_key(path, [&]() -> std::string {
    if (node.is_scalar()) return node.scalar;
    throw LocatedError(node.where, "expected a string, got " + node.describe());
  });
}

long long read_int(const Node& node, const std::string& path, long long min) {
  const long long value = at_key(path, [&] { return node.as_int(); });
  if (value < min)
    throw LocatedError(node.where, fmt::format("{}: expected an integer >= {}, got {}", path, min, node.scalar));
  return value;
}

bool read_bool(const Node& node, const std::string& path) {
  return at_key(path, [&] { return node.as_bool(); });
}

std::vector<std::string> read_string_list(const Node& node, const std::string& path) {
  if (node.is_null()) return {};
  if (node.is_scalar()) return {node.scalar};
  if (!node.is_sequence())
    throw LocatedError(node.where, fmt::format("{}: expected a list of strings, got {}", path, node.describe()));
  std::vector<std::string> out;
  for (std::size_t i = 0; i < node.items.size(); ++i)
    out.push_back(read_string(node.items[i], fmt::format("{}[{}]", path, i)));
  return out;
}

}  // namespace colearn::host::config
