// colearn SDK: errors thrown by plugins and the host.
//
// Plugins report bad parameters by throwing ConfigError naming the parameter; the host
// maps the parameter back to FILE:LINE:COL of the YAML that set it. Other failures
// (a corrupt data file, an impossible shape) are colearn::Error with a full sentence.
#pragma once

#include <stdexcept>
#include <string>

#include "colearn/export.hpp"

namespace colearn {

/// Any failure colearn reports to the user. The message is a complete sentence.
class COLEARN_EXPORT Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// A parameter value a plugin cannot accept. `param` is the dotted parameter name as
/// declared in the plugin's ParamSpec list ("pretrain.l0"), `expected` says what would
/// have been accepted ("a positive number", "one activation per hidden layer").
class COLEARN_EXPORT ConfigError : public Error {
 public:
  ConfigError(std::string param, const std::string& expected)
      : Error(param + ": expected " + expected), param_(std::move(param)), expected_(expected) {}
  const std::string& param() const { return param_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string param_;
  std::string expected_;
};

}  // namespace colearn
