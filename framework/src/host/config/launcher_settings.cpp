// `launcher:`: read with the same Section schema as the host's other sections.
#include "host/config/launcher_settings.hpp"

#include <algorithm>
#include <cctype>
#include <regex>

#include <fmt/format.h>

#include "host/config/section.hpp"
#include "host/config/suggest.hpp"

namespace colearn::host::config {

namespace {

// Slurm's time formats (sbatch --time): minutes, minutes:seconds, hours:minutes:seconds,
// days-hours, days-hours:minutes, days-hours:minutes:seconds.
bool is_slurm_time(const std::string& text) {
  static const std::regex form(R"(\d+(:\d{1,2}){0,2}|\d+-\d{1,2}(:\d{1,2}){0,2})");
  return std::regex_match(text, form);
}

// sbatch --mem: a number with an optional unit K, M, G or T.
bool is_slurm_memory(const std::string& text) {
  static const std::regex form(R"(\d+[KMGTkmgt]?)");
  return std::regex_match(text, form);
}

// A value that goes on an #SBATCH line or into the batch script on one line.
std::string one_line(const Node& node, const std::string& path) {
  const std::string text = read_string(node, path);
  if (text.find_first_of("\n\r") != std::string::npos)
    throw LocatedError(node.where, fmt::format("{}: expected one line, got a line break", path));
  return text;
}

void read_slurm_resources(const Section& keys, LauncherSettings& s) {
  if (const Node* v = keys.get("partition")) s.partition = one_line(*v, "launcher.partition");
  if (const Node* v = keys.get("time")) {
    s.time = one_line(*v, "launcher.time");
    if (!s.time.empty() && !is_slurm_time(s.time))
      throw LocatedError(v->where, fmt::format("launcher.time: expected a Slurm time limit (minutes, HH:MM:SS or "
                                               "D-HH:MM:SS), got '{}'",
                                               s.time));
  }
  if (const Node* v = keys.get("cpus_per_point"))
    s.cpus_per_point = static_cast<int>(read_int(*v, "launcher.cpus_per_point", 1));
  if (const Node* v = keys.get("mem_per_point")) {
    s.mem_per_point = one_line(*v, "launcher.mem_per_point");
    if (!s.mem_per_point.empty() && !is_slurm_memory(s.mem_per_point))
      throw LocatedError(v->where, fmt::format("launcher.mem_per_point: expected a size such as 2G or 500M, got '{}'",
                                               s.mem_per_point));
  }
  if (const Node* v = keys.get("parallel")) s.parallel = static_cast<int>(read_int(*v, "launcher.parallel", 0));
  if (const Node* v = keys.get("points_per_task"))
    s.points_per_task = static_cast<int>(read_int(*v, "launcher.points_per_task", 1));
}

void read_slurm_script(const Section& keys, LauncherSettings& s) {
  if (const Node* v = keys.get("sbatch_flags")) {
    s.sbatch_flags = read_string_list(*v, "launcher.sbatch_flags");
    for (std::size_t i = 0; i < s.sbatch_flags.size(); ++i) {
      const std::string& flag = s.sbatch_flags[i];
      const Node& at = v->is_sequence() ? v->items[i] : *v;
      if (flag.rfind("-", 0) != 0 || flag.find_first_of("\n\r") != std::string::npos)
        throw LocatedError(at.where, fmt::format("launcher.sbatch_flags[{}]: expected an sbatch option such as "
                                                 "--account=NAME, got '{}'",
                                                 i, flag));
      if (flag.rfind("--array", 0) == 0 || flag.rfind("-a", 0) == 0)
        throw LocatedError(at.where, fmt::format("launcher.sbatch_flags[{}]: the launcher sets --array itself "
                                                 "(launcher.parallel sets its %P)",
                                                 i));
    }
  }
  if (const Node* v = keys.get("setup")) {
    s.setup = read_string_list(*v, "launcher.setup");
    for (std::size_t i = 0; i < s.setup.size(); ++i)
      if (s.setup[i].find_first_of("\n\r") != std::string::npos)
        throw LocatedError(v->where, fmt::format("launcher.setup[{}]: expected one shell line per item", i));
  }
  if (const Node* v = keys.get("job_name")) s.job_name = one_line(*v, "launcher.job_name");
  if (const Node* v = keys.get("colearn")) s.colearn = one_line(*v, "launcher.colearn");
  if (const Node* v = keys.get("poll_seconds")) {
    s.poll_seconds = at_key("launcher.poll_seconds", [&] { return v->as_double(); });
    if (!(s.poll_seconds >= 0.1 && s.poll_seconds <= 3600))
      throw LocatedError(v->where, fmt::format("launcher.poll_seconds: expected seconds in [0.1, 3600], got {}",
                                               v->scalar));
  }
}

}  // namespace

const std::vector<std::string>& launcher_names() {
  static const std::vector<std::string> names{"local", "slurm"};
  return names;
}

void check_launcher_name(const std::string& name, const std::string& where) {
  const auto& names = launcher_names();
  if (std::find(names.begin(), names.end(), name) == names.end())
    throw Error(fmt::format("{}: expected a launcher, one of {}; got '{}'{}", where, join_names(names), name,
                            did_you_mean(name, names)));
}

LauncherSettings read_launcher_settings(const Node* node, const SourceLocation& fallback) {
  LauncherSettings s;
  s.where = node && !node->is_null() ? node->where : fallback;
  const Section keys(node, "launcher",
                     {"name", "partition", "time", "cpus_per_point", "mem_per_point", "parallel", "points_per_task",
                      "sbatch_flags", "setup", "job_name", "colearn", "poll_seconds"});
  if (const Node* v = keys.get("name")) {
    s.name = read_string(*v, "launcher.name");
    try {
      check_launcher_name(s.name, "launcher.name");
    } catch (const Error& e) {
      throw LocatedError(v->where, e.what());
    }
  }
  read_slurm_resources(keys, s);
  read_slurm_script(keys, s);
  return s;
}

}  // namespace colearn::host::config
