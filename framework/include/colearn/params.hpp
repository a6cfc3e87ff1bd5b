// colearn SDK: plugin parameters, declared Ceres-style (name, type, default, range, doc)
// and delivered to the plugin's factory already validated by the host.
//
// A plugin declares its parameters as a list of ParamSpec. Dotted names nest in YAML:
// the spec "pretrain.l0" is set by
//
//     params:
//       pretrain: {l0: 0.01}
//
// The host rejects unknown keys, wrong types and out-of-range values with FILE:LINE:COL
// before the plugin sees anything, fills defaults, and hands over a Params. Rules that
// involve several parameters are checked by the plugin, which throws ConfigError(name, ...).
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "colearn/activation.hpp"
#include "colearn/error.hpp"
#include "colearn/export.hpp"

namespace colearn {

enum class ParamType {
  Bool,
  Int,
  Real,
  String,
  IntList,
  RealList,
  StringList,
  /// An activation plugin: YAML `sigmoid` or `{name: leaky_relu, slope: 0.1}`.
  Activation,
  /// One activation per layer: a list of the above, or a single one meaning "every layer"
  /// (the host then delivers a list of length 1).
  ActivationList,
};

const char* to_string(ParamType type);

using ActivationPtr = std::shared_ptr<const Activation>;

using ParamValue = std::variant<bool, std::int64_t, double, std::string, std::vector<std::int64_t>,
                                std::vector<double>, std::vector<std::string>, ActivationPtr,
                                std::vector<ActivationPtr>>;

/// One declared parameter. Build with the static helpers and chain the refinements:
///     ParamSpec::real("l0", 0.01, "gain a step starts from").min(0.0, /*exclusive=*/true)
struct COLEARN_EXPORT ParamSpec {
  std::string name;
  ParamType type = ParamType::Real;
  /// Default value; for Activation / ActivationList the default is `default_activation`.
  ParamValue default_value;
  std::string default_activation;  // plugin name, e.g. "sigmoid"
  std::string doc;                 // one line
  std::string unit;                // "s", "rad", "" when dimensionless
  std::optional<double> min_value, max_value;  // numeric and numeric-list elements
  bool min_exclusive = false, max_exclusive = false;
  std::vector<std::string> choices;  // String / StringList: allowed values (empty: any)
  bool non_empty = false;            // lists: at least one element
  /// String / StringList: a file or folder path. The host resolves a relative one against
  /// the folder of the file that names it (a command-line value: the working directory)
  /// and hands the plugin an absolute path ("" stays ""); config.yaml records it so. A value
  /// `colearn:NAME` (a file shipped with colearn, found by the plugin) is left as written.
  bool path = false;

  static ParamSpec boolean(std::string name, bool def, std::string doc);
  static ParamSpec integer(std::string name, std::int64_t def, std::string doc);
  static ParamSpec real(std::string name, double def, std::string doc);
  static ParamSpec string(std::string name, std::string def, std::string doc);
  static ParamSpec int_list(std::string name, std::vector<std::int64_t> def, std::string doc);
  static ParamSpec real_list(std::string name, std::vector<double> def, std::string doc);
  static ParamSpec string_list(std::string name, std::vector<std::string> def, std::string doc);
  static ParamSpec activation(std::string name, std::string def_plugin, std::string doc);
  static ParamSpec activation_list(std::string name, std::string def_plugin, std::string doc);

  ParamSpec& min(double v, bool exclusive = false);
  ParamSpec& max(double v, bool exclusive = false);
  ParamSpec& one_of(std::vector<std::string> allowed);
  ParamSpec& with_unit(std::string u);
  ParamSpec& required_non_empty();
  ParamSpec& as_path();

  /// "" if `v` satisfies type and range, else what was expected ("a number in (0, 1]").
  std::string check(const ParamValue& v) const;
  /// The default rendered for listings: "0.01", "[150, 100, 50]", "sigmoid".
  std::string default_text() const;
};

using ParamSpecs = std::vector<ParamSpec>;

/// Validated parameter values, every declared parameter present (defaults filled).
/// Accessors throw colearn::Error if the name was not declared or the type differs:
/// that is a bug in the plugin, not a user error.
class COLEARN_EXPORT Params {
 public:
  Params() = default;

  bool get_bool(const std::string& name) const;
  std::int64_t get_int(const std::string& name) const;
  double get_real(const std::string& name) const;
  const std::string& get_string(const std::string& name) const;
  const std::vector<std::int64_t>& get_int_list(const std::string& name) const;
  const std::vector<double>& get_real_list(const std::string& name) const;
  const std::vector<std::string>& get_string_list(const std::string& name) const;
  const ActivationPtr& get_activation(const std::string& name) const;
  const std::vector<ActivationPtr>& get_activation_list(const std::string& name) const;

  bool has(const std::string& name) const;
  const ParamValue& get(const std::string& name) const;
  void set(const std::string& name, ParamValue value);
  /// Where the value came from ("exp.yaml:12:7", "default", "<command line>"), for messages.
  std::string source(const std::string& name) const;
  void set_source(const std::string& name, std::string where);

  const std::map<std::string, ParamValue>& values() const { return values_; }

 private:
  template <class T>
  const T& get_as(const std::string& name, const char* type_name) const;
  std::map<std::string, ParamValue> values_;
  std::map<std::string, std::string> sources_;
};

/// Fills defaults for every spec not in `given` and checks each value: a convenience for
/// tests and programs that build plugins without YAML. Throws ConfigError on the first
/// bad value. Activation defaults cannot be built here (no loader); such specs must be given.
COLEARN_EXPORT Params make_params(const ParamSpecs& specs, const std::map<std::string, ParamValue>& given);

}  // namespace colearn
