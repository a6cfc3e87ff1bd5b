// colearn SDK: string <-> enum for parameters that choose among named options, refusing
// any other text instead of falling back to a default.
//
//     enum class Loss { CrossEntropy, SquaredError };
//     const colearn::EnumNames<Loss> kLossNames{{"cross_entropy", Loss::CrossEntropy},
//                                               {"squared_error", Loss::SquaredError}};
//     ParamSpec::string("loss", "cross_entropy", "...").one_of(kLossNames.names())
//     const Loss loss = kLossNames.get(params, "loss");   // ConfigError if not one of them
//     kLossNames.name(loss)                               // "cross_entropy"
#pragma once

#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "colearn/error.hpp"
#include "colearn/params.hpp"

namespace colearn {

template <class E>
class EnumNames {
 public:
  EnumNames(std::initializer_list<std::pair<const char*, E>> names) : names_(names) {}

  /// The names in declaration order (ParamSpec::one_of takes them).
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& entry : names_) out.emplace_back(entry.first);
    return out;
  }

  /// The value named `text`; ConfigError(param, "one of a, b") for any other text.
  E parse(const std::string& param, const std::string& text) const {
    for (const auto& entry : names_)
      if (text == entry.first) return entry.second;
    std::string expected = "one of ";
    for (std::size_t i = 0; i < names_.size(); ++i) expected += (i ? ", " : "") + std::string(names_[i].first);
    throw ConfigError(param, expected + " (got '" + text + "')");
  }

  /// parse() of the string parameter `param`.
  E get(const Params& params, const std::string& param) const { return parse(param, params.get_string(param)); }

  /// The name of `value`; Error if the table does not list it (a bug in the caller).
  const char* name(E value) const {
    for (const auto& entry : names_)
      if (entry.second == value) return entry.first;
    throw Error("EnumNames: a value without a name");
  }

 private:
  std::vector<std::pair<const char*, E>> names_;
};

}  // namespace colearn
