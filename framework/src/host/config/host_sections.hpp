// The host's own sections of an experiment file, declared with the ParamSpecs the plugins
// use: one reader (config::read_section), one message style, one listing
// (`colearn plugins` shows them under "host sections"). docs/experiments.md is their
// reference.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "colearn/params.hpp"
#include "colearn/plugin.hpp"

namespace colearn::host::config {

/// A key of a section that is not a single value: a plugin section, a nested section, a
/// list of maps or a map of lists. The binder leaves it to the section's reader, which
/// reads it with the binder in turn; `colearn keys` shows its shape.
struct StructuredKey {
  std::string name;   // "phases"
  std::string shape;  // "list of {phase, epochs} (section schedule.phases[i])"
  std::string doc;    // one line
  /// What resolved_config() fills in with defaults: a plugin section of this kind (with
  /// `default_plugin` when the key may be left out), or the declared section `section`
  /// (each item of a list of them when `list`). Neither: written as it is.
  std::optional<PluginKind> plugin = std::nullopt;
  std::string default_plugin = "";
  std::string section = "";
  bool list = false;
};

struct HostSection {
  std::string name;                       // "schedule"; "" for the file's top level
  std::string summary;                    // one line
  ParamSpecs specs;                       // its keys with defaults, ranges and docs
  std::vector<StructuredKey> structured;  // its structured keys

  std::vector<std::string> structured_names() const;
};

/// The shape of a `{plugin: NAME, params: {...}}` key.
inline constexpr const char* kPluginSectionShape = "{plugin: NAME, params: {...}}";

/// Top level, schedule, schedule.phases[i], evaluation, output, sweep, launcher, figures[i]
/// and figures[i].panels[j] (tasks add theirs).
const HostSection& top_schema();
const HostSection& schedule_schema();
const HostSection& phase_schema();
const HostSection& evaluation_schema();
const HostSection& output_schema();
const HostSection& sweep_schema();
const HostSection& launcher_schema();
const HostSection& figure_schema();
const HostSection& figure_panel_schema();

/// All of the above, in file order.
std::vector<const HostSection*> host_sections();

}  // namespace colearn::host::config
