// Test helpers for what a run leaves in its folder: waiting for a file to appear, reading
// summary.json, comparing metrics tables without their wall-time columns, finding the one
// run folder under an output folder. Shared by the CLI, resume and control tests.
#pragma once

#include <chrono>
#include <filesystem>
#include <sstream>
#include <string>
#include <system_error>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli_process.hpp"

namespace colearn::test {

/// Polls `ready()` until it holds (true) or `milliseconds` have passed (false).
template <class F>
bool wait_until(F ready, int milliseconds = 120000) {
  for (int waited = 0; waited < milliseconds; waited += 5) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

inline nlohmann::json summary_of(const std::filesystem::path& folder) {
  return nlohmann::json::parse(slurp(folder / "summary.json"));
}

/// A metrics CSV without its last two columns (epoch_seconds, samples_per_s: wall time,
/// never equal between two runs).
inline std::string without_timing(const std::string& csv) {
  std::istringstream lines(csv);
  std::string line, out;
  while (std::getline(lines, line)) {
    for (int k = 0; k < 2; ++k) line = line.substr(0, line.rfind(','));
    out += line + "\n";
  }
  return out;
}

/// The (last listed) subfolder of `parent`: the run folder of an output folder holding one
/// run. Empty if `parent` does not exist yet or has none.
inline std::filesystem::path only_subfolder(const std::filesystem::path& parent) {
  std::filesystem::path found;
  std::error_code ec;
  if (!std::filesystem::exists(parent, ec)) return found;
  for (const auto& e : std::filesystem::directory_iterator(parent))
    if (e.is_directory()) found = e.path();
  return found;
}

}  // namespace colearn::test
