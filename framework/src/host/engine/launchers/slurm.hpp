// The Slurm launcher: a sweep's points as job arrays. `colearn run FILE --launcher slurm`
// makes the sweep folder, its manifest and every point's folder (summary.json status
// "queued"), writes the batch script into <sweep>/slurm/, submits it with
// `sbatch --array=0-N%P` (several arrays with an index offset when the sweep has more
// array tasks than the cluster's MaxArraySize) and returns; with --wait it follows the
// run folders until the jobs have left the queue. Each array task runs its points with
// `colearn run --manifest <sweep> --index I`. What is written where: docs/cluster.md.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/engine/launchers/launcher.hpp"

namespace colearn::host::run {

class SlurmLauncher final : public Launcher {
 public:
  /// Reads MaxArraySize with `scontrol show config` (so a missing Slurm or a controller
  /// that does not answer is an error before anything is written).
  void prepare() override;
  bool launch(const SweepLaunch& sweep, const std::vector<std::size_t>& todo, std::vector<RunResult>& results) override;
  std::string describe(const SweepLaunch& sweep, const std::vector<std::size_t>& todo) override;

 private:
  std::size_t max_array_size_ = 0;  // from prepare()
  std::string limits_note_;
};

/// One job array of a submission: array tasks 0..tasks-1 run the points at positions
/// offset + task * points_per_task + j of the submission's point list.
struct SlurmArray {
  std::size_t offset = 0;
  std::size_t tasks = 0;
  std::string job_id;  // "" until submitted
};

/// The arrays for `points` points, `per_task` per array task, at most `max_array_size`
/// array tasks per array (Slurm's MaxArraySize: task ids 0..MaxArraySize-1).
std::vector<SlurmArray> plan_arrays(std::size_t points, std::size_t per_task, std::size_t max_array_size);

/// The batch script of submission `submission` of the sweep (docs/cluster.md shows one).
std::string slurm_batch_script(const SweepManifest& manifest, const config::LauncherSettings& settings,
                               std::size_t points, int submission, const std::string& colearn);

/// The sbatch command of one array (the script's path and the array's offset as arguments).
std::vector<std::string> sbatch_command(const std::string& script, const SlurmArray& array, int parallel);

/// MaxArraySize from `scontrol show config`'s text; 0 if the text has none.
std::size_t parse_max_array_size(const std::string& scontrol_config);

/// summary.json's "slurm" record of this process: job_id, array_job_id, array_task_id,
/// restart_count, node (from SLURM_JOB_ID, SLURM_ARRAY_JOB_ID, SLURM_ARRAY_TASK_ID,
/// SLURM_RESTART_COUNT, SLURMD_NODENAME); null when not run by Slurm.
nlohmann::json slurm_job_record();

/// The Slurm job ids of the sweep's submissions (<sweep>/slurm/submit-N.json) that
/// `squeue` still knows as pending or running; empty if none (or no submission).
std::vector<std::string> slurm_jobs_in_queue(const std::string& sweep_folder);

/// "job 1234_5 (submission 1)" for a point whose summary.json says queued, else "".
std::string slurm_queued_note(const std::string& sweep_folder, const nlohmann::json& summary);

}  // namespace colearn::host::run
