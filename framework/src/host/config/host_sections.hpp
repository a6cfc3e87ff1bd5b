// The host's own sections of an experiment file, declared with the ParamSpecs the plugins
// use: one reader (config::read_section), one message style, one listing
// (`colearn plugins` shows them under "host sections"). docs/experiments.md is their
// reference.
#pragma once

#include <string>
#include <vector>

#include "colearn/params.hpp"

namespace colearn::host::config {

struct HostSection {
  std::string name;                     // "schedule"; "" for the file's top level
  std::string summary;                  // one line
  ParamSpecs specs;                     // its keys with defaults, ranges and docs
  std::vector<std::string> structured;  // keys read by hand (lists of maps, plugin sections)
};

/// Top level, schedule, schedule.phases[i], evaluation, output, sweep, launcher (tasks add theirs).
const HostSection& top_schema();
const HostSection& schedule_schema();
const HostSection& phase_schema();
const HostSection& evaluation_schema();
const HostSection& output_schema();
const HostSection& sweep_schema();
const HostSection& launcher_schema();

/// All of the above, in file order.
std::vector<const HostSection*> host_sections();

}  // namespace colearn::host::config
