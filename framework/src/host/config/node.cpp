// The located config tree: built from yaml-cpp's parse, typed reads with messages that
// say what was expected, deep merge, and rendering back to YAML.
#include "host/config/node.hpp"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

namespace colearn::host::config {

std::string SourceLocation::str() const {
  if (file.empty()) return "";
  if (line <= 0) return file;
  if (column <= 0) return fmt::format("{}:{}", file, line);
  return fmt::format("{}:{}:{}", file, line, column);
}

namespace {
std::string located_text(const SourceLocation& where, const std::string& message) {
  const std::string at = where.str();
  return at.empty() ? message : at + ": " + message;
}
}  // namespace

LocatedError::LocatedError(SourceLocation where, const std::string& message)
    : Error(located_text(where, message)), where_(std::move(where)), message_(message) {}

// ---------------------------------------------------------------------------------------
// Lookup

const Node* Node::find(const std::string& key) const {
  if (kind != Kind::Map) return nullptr;
  for (const auto& [k, v] : entries)
    if (k == key) return &v;
  return nullptr;
}

Node* Node::find(const std::string& key) {
  return const_cast<Node*>(static_cast<const Node&>(*this).find(key));
}

const Node* Node::find_path(const std::string& dotted) const {
  const Node* node = this;
  std::size_t start = 0;
  while (node) {
    const std::size_t dot = dotted.find('.', start);
    node = node->find(dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) return node;
    start = dot + 1;
  }
  return nullptr;
}

const SourceLocation* Node::key_location(const std::string& key) const {
  if (kind != Kind::Map) return nullptr;
  for (std::size_t i = 0; i < entries.size(); ++i)
    if (entries[i].first == key) return i < key_where.size() ? &key_where[i] : &where;
  return nullptr;
}

void Node::set(const std::string& key, Node value, SourceLocation key_location) {
  if (kind != Kind::Map) {
    *this = Node{};
    kind = Kind::Map;
    where = key_location;
  }
  key_where.resize(entries.size(), where);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (entries[i].first == key) {
      entries[i].second = std::move(value);
      key_where[i] = std::move(key_location);
      return;
    }
  }
  entries.emplace_back(key, std::move(value));
  key_where.push_back(std::move(key_location));
}

bool Node::erase(const std::string& key) {
  if (kind != Kind::Map) return false;
  key_where.resize(entries.size(), where);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (entries[i].first == key) {
      entries.erase(entries.begin() + static_cast<std::ptrdiff_t>(i));
      key_where.erase(key_where.begin() + static_cast<std::ptrdiff_t>(i));
      return true;
    }
  }
  return false;
}

void Node::relocate(const SourceLocation& location) {
  where = location;
  for (auto& k : key_where) k = location;
  for (auto& item : items) item.relocate(location);
  for (auto& entry : entries) entry.second.relocate(location);
}

std::string Node::describe() const {
  switch (kind) {
    case Kind::Null: return "nothing (null)";
    case Kind::Sequence: return "a list";
    case Kind::Map: return "a map";
    case Kind::Scalar: return quoted ? fmt::format("the string \"{}\"", scalar) : fmt::format("'{}'", scalar);
  }
  return "?";
}

// ---------------------------------------------------------------------------------------
// Typed reads (YAML 1.2 core schema)

namespace {

[[noreturn]] void expected(const Node& node, const std::string& what) {
  throw LocatedError(node.where, fmt::format("expected {}, got {}", what, node.describe()));
}

bool is_digits(const std::string& s, std::size_t from, std::size_t to, int base) {
  if (from >= to) return false;
  for (std::size_t i = from; i < to; ++i) {
    const char c = s[i];
    const bool ok = base == 16 ? std::isxdigit(static_cast<unsigned char>(c)) != 0
                    : base == 8 ? (c >= '0' && c <= '7')
                                : (c >= '0' && c <= '9');
    if (!ok) return false;
  }
  return true;
}

// YAML 1.2 core float: [-+]? ( \. [0-9]+ | [0-9]+ ( \. [0-9]* )? ) ( [eE] [-+]? [0-9]+ )?
bool is_core_float(const std::string& s) {
  std::size_t i = 0, n = s.size();
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t mantissa_digits = 0;
  while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++mantissa_digits;
  if (i < n && s[i] == '.') {
    ++i;
    while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++mantissa_digits;
  }
  if (mantissa_digits == 0) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    if (!is_digits(s, i, n, 10)) return false;
    return true;
  }
  return i == n;
}

bool is_one_of(const std::string& s, std::initializer_list<const char*> options) {
  for (const char* o : options)
    if (s == o) return true;
  return false;
}

// Parses `node` as a YAML 1.2 core float (ints included); infinities and NaN are reported
// through the flags so callers choose whether they mean anything.
double parse_number(const Node& node, bool allow_infinite) {
  if (!node.is_scalar() || node.quoted) expected(node, allow_infinite ? "a number (or .inf)" : "a number");
  const std::string& s = node.scalar;
  if (is_one_of(s, {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF"})) {
    if (allow_infinite) return std::numeric_limits<double>::infinity();
    expected(node, "a finite number");
  }
  if (is_one_of(s, {"-.inf", "-.Inf", "-.INF"})) {
    if (allow_infinite) return -std::numeric_limits<double>::infinity();
    expected(node, "a finite number");
  }
  if (is_one_of(s, {".nan", ".NaN", ".NAN"})) expected(node, "a number (NaN is not accepted)");
  if (!is_core_float(s)) {
    // Hex and octal integers are numbers too.
    try {
      return static_cast<double>(node.as_int());
    } catch (const LocatedError&) {
      expected(node, "a number");
    }
  }
  // from_chars is locale independent; it does not take a leading '+'.
  const char* first = s.data() + (s[0] == '+' ? 1 : 0);
  double value = 0.0;
  const auto result = std::from_chars(first, s.data() + s.size(), value);
  if (result.ec == std::errc::result_out_of_range || !std::isfinite(value))
    expected(node, "a number within the range of a double");
  if (result.ec != std::errc() || result.ptr != s.data() + s.size()) expected(node, "a number");
  return value;
}

}  // namespace

bool Node::as_bool() const {
  if (kind == Kind::Scalar && !quoted) {
    if (is_one_of(scalar, {"true", "True", "TRUE"})) return true;
    if (is_one_of(scalar, {"false", "False", "FALSE"})) return false;
  }
  expected(*this, "true or false");
}

long long Node::as_int() const {
  if (kind != Kind::Scalar || quoted) expected(*this, "an integer");
  const std::string& s = scalar;
  std::size_t start = 0;
  bool negative = false;
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
    negative = s[0] == '-';
    start = 1;
  }
  int base = 10;
  // YAML 1.2 core: 0o17 (octal) and 0x1F (hex), unsigned only.
  if (start == 0 && s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'o')) {
    base = s[1] == 'x' ? 16 : 8;
    start = 2;
  }
  if (!is_digits(s, start, s.size(), base)) {
    if (is_core_float(s) || is_one_of(s, {".inf", "-.inf", "+.inf", ".nan"}))
      expected(*this, "an integer (no decimal point or exponent)");
    expected(*this, "an integer");
  }
  unsigned long long magnitude = 0;
  const auto result = std::from_chars(s.data() + start, s.data() + s.size(), magnitude, base);
  const unsigned long long limit =
      negative ? static_cast<unsigned long long>(std::numeric_limits<long long>::max()) + 1ULL
               : static_cast<unsigned long long>(std::numeric_limits<long long>::max());
  if (result.ec != std::errc() || magnitude > limit)
    expected(*this, "an integer within the 64-bit range");
  if (negative) return magnitude == limit ? std::numeric_limits<long long>::min() : -static_cast<long long>(magnitude);
  return static_cast<long long>(magnitude);
}

double Node::as_double() const { return parse_number(*this, false); }

double Node::as_double_or_infinite() const { return parse_number(*this, true); }

const std::string& Node::as_string() const {
  if (kind != Kind::Scalar) expected(*this, "a string");
  return scalar;
}

bool operator==(const Node& a, const Node& b) {
  if (a.kind != b.kind) return false;
  switch (a.kind) {
    case Node::Kind::Null: return true;
    case Node::Kind::Scalar: return a.scalar == b.scalar && a.quoted == b.quoted;
    case Node::Kind::Sequence: return a.items == b.items;
    case Node::Kind::Map: return a.entries == b.entries;
  }
  return false;
}

// ---------------------------------------------------------------------------------------
// Building from yaml-cpp

namespace {

SourceLocation location_of(const YAML::Mark& mark, const std::string& origin) {
  if (mark.is_null()) return SourceLocation{origin, 0, 0};
  return SourceLocation{origin, mark.line + 1, mark.column + 1};
}

Node convert(const YAML::Node& yaml, const std::string& origin, const SourceLocation& fallback) {
  Node node;
  node.where = yaml.Mark().is_null() ? fallback : location_of(yaml.Mark(), origin);
  switch (yaml.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      node.kind = Node::Kind::Null;
      return node;
    case YAML::NodeType::Scalar: {
      node.kind = Node::Kind::Scalar;
      node.scalar = yaml.Scalar();
      const std::string& tag = yaml.Tag();
      if (tag == "!" || tag == "tag:yaml.org,2002:str") {
        node.quoted = true;  // quoted, block scalar (| or >), or !!str: always a string
      } else if (tag != "?" && !tag.empty()) {
        throw LocatedError(node.where, fmt::format("YAML tag '{}' is not supported here; expected a plain or "
                                                   "quoted value",
                                                   tag));
      }
      return node;
    }
    case YAML::NodeType::Sequence:
      node.kind = Node::Kind::Sequence;
      node.items.reserve(yaml.size());
      for (const auto& item : yaml) node.items.push_back(convert(item, origin, node.where));
      return node;
    case YAML::NodeType::Map:
      node.kind = Node::Kind::Map;
      for (auto it = yaml.begin(); it != yaml.end(); ++it) {
        const SourceLocation key_at = location_of(it->first.Mark(), origin);
        if (!it->first.IsScalar())
          throw LocatedError(key_at, "expected a plain key (a name), got a list or map as a key");
        const std::string key = it->first.Scalar();
        for (std::size_t i = 0; i < node.entries.size(); ++i)
          if (node.entries[i].first == key)
            throw LocatedError(key_at,
                               fmt::format("duplicate key '{}' (first set at {})", key, node.key_where[i].str()));
        Node value = convert(it->second, origin, key_at);
        // yaml-cpp marks an empty value (`key:` then newline) at the next token; the key
        // is the place a reader looks at.
        if (value.is_null() && (value.where.line != key_at.line || value.where.line == 0)) value.where = key_at;
        node.entries.emplace_back(key, std::move(value));
        node.key_where.push_back(key_at);
      }
      return node;
  }
  return node;
}

// yaml-cpp's messages name the construct it gave up on; add what would have been accepted.
std::string explain_syntax_error(const std::string& msg) {
  struct Hint {
    const char* message;
    const char* hint;
  };
  static const Hint hints[] = {
      {"end of sequence flow not found", "expected ']' to close a [ ... ] list"},
      {"end of map flow not found", "expected '}' to close a { ... } map"},
      {"end of sequence not found", "expected the next '- ' item at the list's indentation"},
      {"end of map not found", "expected the next key at the map's indentation (check the indentation)"},
      {"illegal map value", "expected a value without an unquoted ': ' (quote it, or put the map on its own lines)"},
      {"illegal map key", "expected a key at this indentation"},
      {"illegal block entry", "expected a '- ' list item only where a list can start"},
      {"illegal flow end", "expected no ']' or '}' without a matching opening bracket"},
      {"illegal tab when looking for indentation", "expected spaces for indentation, got a tab"},
      {"illegal EOF in scalar", "expected the closing quote before the end of the file"},
  };
  for (const auto& h : hints)
    if (msg.rfind(h.message, 0) == 0) return fmt::format("YAML syntax error: {} ({})", h.hint, msg);
  return "YAML syntax error: " + msg;
}

Node load_documents(const std::string& text, const std::string& origin) {
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text);
  } catch (const YAML::ParserException& e) {
    throw LocatedError(location_of(e.mark, origin), explain_syntax_error(e.msg));
  } catch (const YAML::Exception& e) {
    throw LocatedError(location_of(e.mark, origin), "YAML error: " + e.msg);
  }
  const SourceLocation start{origin, 1, 1};
  if (documents.empty()) {
    Node empty;
    empty.where = start;
    return empty;
  }
  if (documents.size() > 1)
    throw LocatedError(location_of(documents[1].Mark(), origin),
                       fmt::format("expected one YAML document, found {} (remove the '---' separators)",
                                   documents.size()));
  return convert(documents[0], origin, start);
}

}  // namespace

Node load_yaml_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("cannot read config file '{}': {}", path, std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(fmt::format("cannot read config file '{}': read error", path));
  return load_documents(text.str(), path);
}

Node load_yaml_string(const std::string& text, const std::string& origin) { return load_documents(text, origin); }

// ---------------------------------------------------------------------------------------
// Merge and render

void merge_into(Node& base, const Node& over) {
  if (!base.is_map() || !over.is_map()) {
    base = over;
    return;
  }
  base.key_where.resize(base.entries.size(), base.where);
  for (std::size_t i = 0; i < over.entries.size(); ++i) {
    const auto& [key, value] = over.entries[i];
    const SourceLocation& key_at = i < over.key_where.size() ? over.key_where[i] : over.where;
    if (Node* existing = base.find(key)) {
      merge_into(*existing, value);
      for (std::size_t j = 0; j < base.entries.size(); ++j)
        if (base.entries[j].first == key) base.key_where[j] = key_at;  // the last writer is the one to blame
    } else {
      base.entries.emplace_back(key, value);
      base.key_where.push_back(key_at);
    }
  }
}

namespace {
bool is_flow_safe(const Node& scalar) {
  if (scalar.quoted) return true;
  if (scalar.scalar.empty()) return false;
  for (char c : scalar.scalar)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' || c == '_')) return false;
  return true;
}

void emit(YAML::Emitter& out, const Node& node) {
  switch (node.kind) {
    case Node::Kind::Null: out << YAML::Null; break;
    case Node::Kind::Scalar:
      if (node.quoted) out << YAML::DoubleQuoted << node.scalar;
      else out << node.scalar;
      break;
    case Node::Kind::Sequence: {
      // Short lists of scalars read best inline: hidden: [150, 100, 50].
      // Only scalars that stay plain in flow context, so reloading gives the same tree.
      bool flat = node.items.size() <= 16;
      for (const auto& item : node.items) flat = flat && (item.is_null() || (item.is_scalar() && is_flow_safe(item)));
      if (flat) out << YAML::Flow;
      out << YAML::BeginSeq;
      for (const auto& item : node.items) emit(out, item);
      out << YAML::EndSeq;
      break;
    }
    case Node::Kind::Map:
      out << YAML::BeginMap;
      for (const auto& [key, value] : node.entries) {
        out << YAML::Key << key << YAML::Value;
        emit(out, value);
      }
      out << YAML::EndMap;
      break;
  }
}
}  // namespace

std::string to_yaml(const Node& node) {
  YAML::Emitter out;
  out.SetIndent(2);
  emit(out, node);
  if (!out.good()) throw Error("cannot render the configuration as YAML: " + out.GetLastError());
  std::string text = out.c_str();
  if (text.empty() || text.back() != '\n') text += '\n';
  return text;
}

}  // namespace colearn::host::config
