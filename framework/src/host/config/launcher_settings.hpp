// The `launcher:` section: where a sweep's points run (the local thread pool, or Slurm job
// arrays) and the settings of that launcher. Nothing here changes a point's numbers: the
// section is left out of every point's config and of the sweep's config hash
// (docs/cluster.md).
#pragma once

#include <string>
#include <vector>

#include "host/config/node.hpp"

namespace colearn::host::config {

struct LauncherSettings {
  std::string name = "local";  // local | slurm (the command line's --launcher wins)
  SourceLocation where;        // of the section (or of the file when absent)

  // slurm: one array task per `points_per_task` points, each point from the manifest.
  std::string partition;       // "" = the cluster's default partition
  std::string time;            // time limit per array task, Slurm's format ("90", "1:30:00", "2-00:00:00"); "" = the partition's
  int cpus_per_point = 1;      // --cpus-per-task
  std::string mem_per_point;   // --mem, e.g. "2G", "500M"; "" = the cluster's default
  int parallel = 0;            // array tasks running at once (--array=...%P); 0 = no limit
  int points_per_task = 1;     // points one array task runs one after the other
  std::vector<std::string> sbatch_flags;  // more #SBATCH options, each "--name=value"
  std::vector<std::string> setup;         // shell lines run before the points (module load ...)
  std::string job_name;        // "" = colearn-<experiment name>
  std::string colearn;         // the colearn the nodes run; "" = this executable (absolute)
  double poll_seconds = 5.0;   // --wait: seconds between looks at the queue and the run folders
  // Preemption and time limits: Slurm sends USR1 to the batch shell signal_seconds before
  // the limit (or on preemption); the point checkpoints and exits 75, and the task requeues
  // itself (up to max_requeues times) so that the point resumes. 0: no --signal, no --requeue.
  int signal_seconds = 120;
  int max_requeues = 3;
};

/// The names a launcher may have.
const std::vector<std::string>& launcher_names();

/// Reads `launcher:` (null or absent: the defaults) strictly: unknown keys with a "did you
/// mean", types, ranges and Slurm's formats of time and memory as LocatedErrors.
LauncherSettings read_launcher_settings(const Node* node, const SourceLocation& fallback);

/// Checks a launcher name (from --launcher or launcher.name); throws colearn::Error.
void check_launcher_name(const std::string& name, const std::string& where);

}  // namespace colearn::host::config
