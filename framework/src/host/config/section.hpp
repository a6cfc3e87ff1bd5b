// The schema of a host section (output:, schedule:, launcher:, ...): a map with a fixed
// set of keys, read with typed readers whose errors name FILE:LINE:COL and the dotted key.
#pragma once

#include <string>
#include <vector>

#include "host/config/node.hpp"

namespace colearn::host::config {

/// Re-throws a located error with the dotted key in front: "schedule.limit_train: expected ...".
template <class Read>
auto at_key(const std::string& path, Read&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const LocatedError& e) {
    throw LocatedError(e.where(), path.empty() ? e.message() : path + ": " + e.message());
  }
}

/// A map section with a fixed set of keys: an unknown key is a LocatedError with a "did
/// you mean" (or the list of known keys); a section that is not a map says what it holds.
/// A null or absent node is an empty section.
class Section {
 public:
  Section(const Node* node, std::string path, std::vector<std::string> known);

  const Node* get(const std::string& key) const { return node_ ? node_->find(key) : nullptr; }
  /// "output.dir" for key "dir" of section "output".
  std::string key_path(const std::string& key) const;
  bool present() const { return node_ != nullptr; }

  [[noreturn]] void missing(const std::string& key, const std::string& why, const SourceLocation& fallback) const;

 private:
  const Node* node_;
  std::string path_;
  std::vector<std::string> known_;
};

/// A scalar's text ("expected a string, got a list" otherwise).
std::string read_string(const Node& node, const std::string& path);
/// An integer >= min.
long long read_int(const Node& node, const std::string& path, long long min);
bool read_bool(const Node& node, const std::string& path);
/// A list of scalars (a single scalar is a list of one).
std::vector<std::string> read_string_list(const Node& node, const std::string& path);

}  // namespace colearn::host::config
