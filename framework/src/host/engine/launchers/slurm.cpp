// Slurm job arrays: the batch script, sbatch without a shell, the queue and the run
// folders followed for --wait. Status always comes from the run folders (many clusters
// have no accounting); squeue only says whether a job is still queued or running.
#include "host/engine/launchers/slurm.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <thread>

#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include "colearn/error.hpp"
#include "host/base/folder_names.hpp"
#include "host/base/own_file_limits.hpp"
#include "host/base/own_files.hpp"
#include "host/config/limits.hpp"
#include "host/engine/launchers/command.hpp"
#include "host/engine/sweep.hpp"
#include "host/paths.hpp"
#include "host/run/console/interrupt.hpp"
#include "host/run/files/run_folder.hpp"
#include "host/run/files/run_state.hpp"
#include "host/run/state/run_checkpoint.hpp"

namespace colearn::host::run {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kSlurmDefaultMaxArraySize = 1001;
const char* const kClientHint =
    "the slurm launcher needs Slurm's commands sbatch, scontrol and squeue: install Slurm's client (Debian: "
    "slurm-client) or load its module";

/// The cluster's MaxArraySize; `note` says where it came from.
struct ClusterLimits {
  std::size_t max_array_size = kSlurmDefaultMaxArraySize;
  std::string note;
};

/// From `scontrol show config`; without Slurm (only for --dry-run) Slurm's default.
ClusterLimits cluster_limits(bool required) {
  ClusterLimits limits;
  try {
    const CommandResult r = run_command({"scontrol", "show", "config"}, kClientHint);
    if (r.exit_code != 0)
      throw Error(fmt::format("scontrol show config failed (exit {}): {}", r.exit_code, r.err.empty() ? r.out : r.err));
    if (const std::size_t n = parse_max_array_size(r.out)) {
      limits.max_array_size = n;
      limits.note = fmt::format("MaxArraySize {} (scontrol show config)", n);
      return limits;
    }
    limits.note = fmt::format("MaxArraySize {} (Slurm's default; scontrol show config does not say)", limits.max_array_size);
  } catch (const Error& e) {
    if (required) throw;
    limits.note = fmt::format("MaxArraySize {} (Slurm's default; {})", limits.max_array_size, e.what());
  }
  return limits;
}

/// The colearn program of this host, which the nodes run: the one in its bin folder. Not
/// /proc/self/exe, which is python3 when the Python module submits the sweep.
std::string this_executable() {
  const fs::path colearn = fs::path(colearn_bin_dir()) / "colearn";
  std::error_code ec;
  if (!fs::is_regular_file(colearn, ec) || ::access(colearn.c_str(), X_OK) != 0)
    throw Error(fmt::format("cannot find the colearn program for the nodes: {} is not an executable file; set "
                            "launcher.colearn",
                            colearn.string()));
  return fs::absolute(colearn).lexically_normal().string();
}

std::string colearn_for_nodes(const config::LauncherSettings& settings) {
  return settings.colearn.empty() ? this_executable() : absolute_folder(settings.colearn);
}

/// A value on an #SBATCH line: sbatch splits at blanks unless the value is in double quotes.
std::string sbatch_value(const std::string& value) {
  if (value.find('"') != std::string::npos)
    throw Error(fmt::format("cannot write '{}' on an #SBATCH line: it holds a double quote", value));
  return value.find_first_of(" \t") == std::string::npos ? value : "\"" + value + "\"";
}

fs::path slurm_folder(const std::string& sweep_folder) { return fs::path(sweep_folder) / "slurm"; }

/// The number of the next submission: one more than the last submit-N.sh in <sweep>/slurm/.
int next_submission(const std::string& sweep_folder) {
  int last = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(slurm_folder(sweep_folder), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("submit-", 0) != 0 || entry.path().extension() != ".sh") continue;
    last = std::max(last, std::atoi(name.c_str() + 7));
  }
  return last + 1;
}

std::string submission_stem(int submission) { return fmt::format("submit-{}", submission); }

std::string points_list(const SweepManifest& manifest, const std::vector<std::size_t>& todo) {
  std::string text;
  for (std::size_t i : todo) text += fmt::format("{}\t{}\n", i, manifest.points[i].name);
  return text;
}

}  // namespace

std::size_t parse_max_array_size(const std::string& text) {
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    if (line.rfind("MaxArraySize", 0) != 0) continue;
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) return 0;
    return static_cast<std::size_t>(std::strtoull(line.c_str() + eq + 1, nullptr, 10));
  }
  return 0;
}

std::vector<SlurmArray> plan_arrays(std::size_t points, std::size_t per_task, std::size_t max_array_size) {
  per_task = std::max<std::size_t>(1, per_task);
  max_array_size = std::max<std::size_t>(1, max_array_size);
  const std::size_t tasks = (points + per_task - 1) / per_task;
  std::vector<SlurmArray> arrays;
  for (std::size_t first = 0; first < tasks; first += max_array_size) {
    SlurmArray a;
    a.offset = first * per_task;
    a.tasks = std::min(max_array_size, tasks - first);
    arrays.push_back(a);
  }
  return arrays;
}

std::vector<std::string> sbatch_command(const std::string& script, const SlurmArray& array, int parallel) {
  std::string spec = fmt::format("--array=0-{}", array.tasks - 1);
  if (parallel > 0) spec += fmt::format("%{}", parallel);
  return {"sbatch", "--parsable", spec, script, std::to_string(array.offset)};
}

namespace {

/// The array task's loop over its points: each runs from the manifest, a USR1 reaches it,
/// a preempted one (exit 75) requeues the task up to launcher.max_requeues.
constexpr const char* kBatchLoop = R"SCRIPT(
# USR1 (Slurm's notice before the time limit, or of preemption; --signal=B:USR1) goes to
# the batch shell: pass it on to the running point, which checkpoints and exits 75.
child=
trap '[ -n "$child" ] && kill -USR1 "$child" 2>/dev/null' USR1

status=0
first=$(( offset + SLURM_ARRAY_TASK_ID * per_task ))
for (( pos = first; pos < first + per_task; ++pos )); do
  mapfile -t -s "$pos" -n 1 line < "$points"
  [ "${#line[@]}" -eq 1 ] || break
  index=${line[0]%%$'\t'*}
  folder=${line[0]#*$'\t'}
  "$colearn" run --manifest "$sweep" --index "$index" --quiet >>"$sweep/$folder/slurm.log" 2>&1 &
  child=$!
  while :; do
    wait "$child"
    rc=$?
    # Above 128 with the point still alive: wait returned for the trap, not for its exit.
    if [ "$rc" -gt 128 ] && kill -0 "$child" 2>/dev/null; then continue; fi
    break
  done
  if [ "$rc" -gt 128 ]; then  # it ended just after the trap: its own status, if not reaped yet
    wait "$child" 2>/dev/null
    again=$?
    [ "$again" -eq 127 ] || rc=$again
  fi
  child=
  if [ "$rc" -eq 75 ]; then
    # Preempted with a checkpoint: requeue this task; its points run again from the manifest
    # (completed ones are skipped, this one resumes from its checkpoint).
    restarts=${SLURM_RESTART_COUNT:-0}
    if [ "$restarts" -lt "$max_requeues" ]; then
      echo "colearn: point $index preempted; requeueing array task ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID} (restart $((restarts + 1)) of $max_requeues)" >>"$sweep/$folder/slurm.log"
      scontrol requeue "${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}"
      exit 0
    fi
    echo "colearn: point $index preempted after $restarts requeue(s), the limit (launcher.max_requeues): colearn sweep resume picks it up" >>"$sweep/$folder/slurm.log"
  fi
  [ "$rc" -eq 0 ] || status=$rc
done
exit "$status"
)SCRIPT";

/// The script's opening comment: what it is and how it was submitted.
std::string batch_script_comment(const SweepManifest& m, const config::LauncherSettings& s, std::size_t points,
                                 int submission) {
  const std::string stem = submission_stem(submission);
  return fmt::format(
      "# colearn sweep '{}', submission {}: {} point(s), {} per array task.\n"
      "# Written by colearn run --launcher slurm; submitted as (slurm/{}.json has the job ids)\n"
      "#   sbatch --parsable --array=0-TASKS[%P] slurm/{}.sh OFFSET\n"
      "# Array task T runs the points on lines OFFSET + T * {} + j (j < {}) of slurm/{}.points\n"
      "# (\"INDEX<tab>FOLDER\"), each from its config in manifest.json with\n"
      "#   colearn run --manifest SWEEP --index INDEX\n"
      "# its output appended to SWEEP/FOLDER/slurm.log.\n",
      m.name, submission, points, s.points_per_task, stem, stem, s.points_per_task, s.points_per_task, stem);
}

/// The #SBATCH lines from the launcher settings.
std::string sbatch_directives(const SweepManifest& m, const config::LauncherSettings& s) {
  std::string t;
  const std::string job_name = s.job_name.empty() ? "colearn-" + base::folder_name_part(m.name) : s.job_name;
  t += fmt::format("#SBATCH --job-name={}\n", sbatch_value(job_name));
  t += fmt::format("#SBATCH --output={}\n", sbatch_value((slurm_folder(m.folder) / "logs" / "%A_%a.out").string()));
  t += "#SBATCH --open-mode=append\n";
  if (!s.partition.empty()) t += fmt::format("#SBATCH --partition={}\n", sbatch_value(s.partition));
  if (!s.time.empty()) t += fmt::format("#SBATCH --time={}\n", s.time);
  t += fmt::format("#SBATCH --cpus-per-task={}\n", s.cpus_per_point);
  if (!s.mem_per_point.empty()) t += fmt::format("#SBATCH --mem={}\n", s.mem_per_point);
  if (s.signal_seconds > 0) {
    t += fmt::format("#SBATCH --signal=B:USR1@{}\n", s.signal_seconds);
    t += "#SBATCH --requeue\n";
  }
  for (const std::string& flag : s.sbatch_flags) t += fmt::format("#SBATCH {}\n", flag);
  return t;
}

}  // namespace

std::string slurm_batch_script(const SweepManifest& m, const config::LauncherSettings& s, std::size_t points,
                               int submission, const std::string& colearn) {
  const std::string stem = submission_stem(submission);
  std::string t = "#!/bin/bash\n";
  t += batch_script_comment(m, s, points, submission);
  t += sbatch_directives(m, s);
  t += "\nset -u\n";
  t += fmt::format("sweep={}\n", shell_quote(m.folder));
  t += fmt::format("colearn={}\n", shell_quote(colearn));
  t += fmt::format("points=\"$sweep/slurm/{}.points\"\n", stem);
  t += fmt::format("per_task={}\n", s.points_per_task);
  t += fmt::format("max_requeues={}\n", s.max_requeues);
  t += fmt::format("offset=${{1:?the offset of this array in slurm/{}.points, see slurm/{}.json}}\n", stem, stem);
  if (!s.setup.empty()) {
    t += "\n# launcher.setup\n";
    for (const std::string& line : s.setup) t += line + "\n";
  }
  return t + kBatchLoop;
}

nlohmann::json slurm_job_record() {
  const char* job = std::getenv("SLURM_JOB_ID");
  if (!job) return nullptr;
  nlohmann::json j;
  j["job_id"] = job;
  const std::pair<const char*, const char*> fields[] = {{"array_job_id", "SLURM_ARRAY_JOB_ID"},
                                                        {"array_task_id", "SLURM_ARRAY_TASK_ID"},
                                                        {"restart_count", "SLURM_RESTART_COUNT"},
                                                        {"node", "SLURMD_NODENAME"}};
  for (const auto& [key, variable] : fields)
    if (const char* value = std::getenv(variable)) j[key] = value;
  return j;
}

namespace {

/// A point's folder made at submission, its summary.json saying "queued" until the point
/// starts: `colearn sweep status` tells a queued point from one never submitted.
void make_queued_folder(const SweepManifest& m, std::size_t index, int submission, std::size_t position) {
  const fs::path folder = fs::path(m.folder) / m.points[index].name;
  std::error_code ec;
  // An earlier attempt that continues from its checkpoint keeps its folder; the marker
  // replaces only its summary (the checkpoint holds the summary so far).
  const bool continues = continues_from_checkpoint(m.points[index], point_state(m, m.points[index]));
  if (!continues && !fs::create_directory(folder, ec))
    throw Error(fmt::format("cannot create the point folder {}: {}", folder.string(),
                            ec ? ec.message() : "it exists already"));
  nlohmann::json j;
  j["status"] = "queued";
  j["message"] = "submitted to Slurm, not started yet";
  j["experiment"] = m.name;
  j["launcher"] = {{"name", "slurm"}, {"submission", submission}, {"position", position},
                   {"submitted", timestamp_iso8601()}};
  write_summary((folder / "summary.json").string(), j);
}

/// Removes the folders of points that were not submitted after all (sbatch failed), so
/// that they show as pending and a resume submits them.
void remove_unsubmitted(const SweepManifest& m, const std::vector<std::size_t>& todo, std::size_t from_position) {
  for (std::size_t k = from_position; k < todo.size(); ++k) {
    const fs::path folder = fs::path(m.folder) / m.points[todo[k]].name;
    std::error_code ec;
    // A folder with a checkpoint is an earlier attempt's: it stays "queued", and the next
    // resume, finding no job for it, continues it.
    if (fs::exists(folder / kCheckpointFileName, ec)) continue;
    fs::remove_all(folder, ec);
  }
}

/// The job id sbatch --parsable printed ("1234" or "1234;cluster").
std::string parsed_job_id(const CommandResult& r) {
  std::string id = r.out.substr(0, r.out.find_first_of(";\n"));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw Error(fmt::format("sbatch printed no job id (got '{}')", r.out));
  return id;
}

nlohmann::json submission_record(int submission, const config::LauncherSettings& s, std::size_t points,
                                 const std::string& script, const std::vector<SlurmArray>& arrays,
                                 const ClusterLimits& limits) {
  nlohmann::json arrays_json = nlohmann::json::array();
  for (const SlurmArray& a : arrays) {
    if (a.job_id.empty()) continue;
    arrays_json.push_back({{"job_id", a.job_id},
                           {"offset", a.offset},
                           {"tasks", a.tasks},
                           {"command", shell_line(sbatch_command(script, a, s.parallel))}});
  }
  return {{"submission", submission}, {"points", points}, {"points_per_task", s.points_per_task},
          {"submitted", timestamp_iso8601()}, {"limits", limits.note}, {"arrays", arrays_json}};
}

/// Submits every array; on a failure the points not submitted lose their folders and the
/// error says what was submitted before it.
void submit_arrays(const SweepLaunch& s, const std::vector<std::size_t>& todo, int submission,
                   const std::string& script, std::vector<SlurmArray>& arrays, const ClusterLimits& limits) {
  const std::string record = (slurm_folder(s.manifest.folder) / (submission_stem(submission) + ".json")).string();
  for (std::size_t k = 0; k < arrays.size(); ++k) {
    const std::vector<std::string> command = sbatch_command(script, arrays[k], s.settings.parallel);
    std::string problem;
    try {
      const CommandResult r = run_command(command, kClientHint);
      if (r.exit_code == 0) arrays[k].job_id = parsed_job_id(r);
      else problem = fmt::format("sbatch failed (exit {}): {}", r.exit_code, r.err.empty() ? r.out : r.err);
    } catch (const Error& e) {
      problem = e.what();
    }
    write_file_atomic(record, submission_record(submission, s.settings, todo.size(), script, arrays, limits).dump(2) + "\n");
    if (problem.empty()) continue;
    remove_unsubmitted(s.manifest, todo, arrays[k].offset);
    while (!problem.empty() && (problem.back() == '\n' || problem.back() == ' ')) problem.pop_back();
    std::string before;
    for (std::size_t j = 0; j < k; ++j) before += (before.empty() ? "" : ", ") + arrays[j].job_id;
    throw Error(fmt::format("{}\n  command: {}\n  {} (colearn sweep resume {} --launcher slurm submits them)",
                            problem, shell_line(command),
                            k == 0 ? "nothing was submitted; the points show as pending"
                                   : fmt::format("submitted before: job(s) {}; the rest shows as pending", before),
                            s.manifest.folder));
  }
}

/// Whether squeue still lists job `id` (pending, running, completing). A job Slurm has
/// forgotten is "Invalid job id"; other failures are retried by the caller.
std::optional<bool> job_in_queue(const std::string& id) {
  const CommandResult r = run_command({"squeue", "--noheader", "--format=%i", "--jobs=" + id}, kClientHint);
  if (r.exit_code == 0) return r.out.find_first_not_of(" \n") != std::string::npos;
  if (r.err.find("Invalid job id") != std::string::npos) return false;
  return std::nullopt;
}

std::string point_counts(const SweepManifest& m, const std::vector<std::size_t>& todo) {
  std::map<std::string, std::size_t> counts;
  for (std::size_t i : todo) ++counts[point_state(m, m.points[i]).status];
  std::string text;
  for (const auto& [status, n] : counts) text += fmt::format("{}{} {}", text.empty() ? "" : ", ", n, status);
  return text;
}

/// Follows the run folders until no array is in the queue any more; false if interrupted.
bool wait_for_arrays(const SweepLaunch& s, const std::vector<SlurmArray>& arrays, const std::vector<std::size_t>& todo) {
  const std::atomic<bool>& interrupted = interrupt_flag();
  std::string shown;
  int failures = 0;
  for (;;) {
    bool queued = false;
    for (const SlurmArray& a : arrays) {
      const std::optional<bool> in_queue = job_in_queue(a.job_id);
      if (!in_queue && ++failures >= 10)
        throw Error(fmt::format("squeue failed 10 times in a row; the jobs go on: colearn sweep status {}",
                                s.manifest.folder));
      if (in_queue) failures = 0;
      queued = queued || !in_queue || *in_queue;
    }
    const std::string counts = point_counts(s.manifest, todo);
    if (counts != shown) {
      s.log.info("slurm: {}", counts);
      if (!s.options.quiet) fmt::print(stderr, "colearn: slurm: {}\n", counts);
      shown = counts;
    }
    if (!queued) return true;
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(s.settings.poll_seconds);
    while (std::chrono::steady_clock::now() < until) {
      if (interrupted.load()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

}  // namespace

void SlurmLauncher::prepare() {
  const ClusterLimits limits = cluster_limits(true);
  max_array_size_ = limits.max_array_size;
  limits_note_ = limits.note;
}

bool SlurmLauncher::launch(const SweepLaunch& s, const std::vector<std::size_t>& todo, std::vector<RunResult>& results) {
  if (todo.empty()) return true;
  if (max_array_size_ == 0) prepare();
  ClusterLimits limits;
  limits.max_array_size = max_array_size_;
  limits.note = limits_note_;
  const fs::path slurm_dir = slurm_folder(s.manifest.folder);
  std::error_code ec;
  fs::create_directories(slurm_dir / "logs", ec);
  if (ec) throw Error(fmt::format("cannot create {}: {}", (slurm_dir / "logs").string(), ec.message()));
  const int submission = next_submission(s.manifest.folder);
  const std::string stem = submission_stem(submission);
  write_file_atomic((slurm_dir / (stem + ".points")).string(), points_list(s.manifest, todo));
  const std::string script = (slurm_dir / (stem + ".sh")).string();
  write_file_atomic(script, slurm_batch_script(s.manifest, s.settings, todo.size(), submission, colearn_for_nodes(s.settings)));
  ::chmod(script.c_str(), 0755);
  for (std::size_t k = 0; k < todo.size(); ++k) make_queued_folder(s.manifest, todo[k], submission, k);

  std::vector<SlurmArray> arrays =
      plan_arrays(todo.size(), static_cast<std::size_t>(s.settings.points_per_task), limits.max_array_size);
  submit_arrays(s, todo, submission, script, arrays, limits);
  std::string jobs;
  for (const SlurmArray& a : arrays)
    jobs += fmt::format("{}{} ({} array task{})", jobs.empty() ? "" : ", ", a.job_id, a.tasks, a.tasks > 1 ? "s" : "");
  s.log.info("slurm: submission {}: {} point(s) as job(s) {}; {}", submission, todo.size(), jobs, limits.note);
  fmt::print("submitted {} point(s) to Slurm: job {}\n", todo.size(), jobs);
  std::fflush(stdout);
  if (!s.options.wait) {
    if (!s.options.quiet)
      fmt::print(stderr, "colearn: follow it with: colearn sweep status {}\n", s.manifest.folder);
    return false;
  }
  if (!wait_for_arrays(s, arrays, todo)) {
    fmt::print(stderr, "colearn: stopped waiting; the jobs go on in Slurm: colearn sweep status {}\n",
               s.manifest.folder);
    return false;
  }
  for (std::size_t i : todo) results[i] = result_from_folder(point_state(s.manifest, s.manifest.points[i]));
  return true;
}

std::string SlurmLauncher::describe(const SweepLaunch& s, const std::vector<std::size_t>& todo) {
  const ClusterLimits limits = cluster_limits(false);
  const int submission = next_submission(s.manifest.folder);
  const std::string stem = submission_stem(submission);
  const std::string script = (slurm_folder(s.manifest.folder) / (stem + ".sh")).string();
  std::string text = fmt::format("# --dry-run: nothing written, nothing submitted. {} point(s) of sweep {}; {}\n",
                                 todo.size(), s.manifest.folder, limits.note);
  text += fmt::format("# {}:\n", script);
  text += slurm_batch_script(s.manifest, s.settings, todo.size(), submission, colearn_for_nodes(s.settings));
  text += fmt::format("# slurm/{}.points: {} line(s) \"INDEX<tab>FOLDER\", the first: {}", stem, todo.size(),
                      todo.empty() ? "-\n" : points_list(s.manifest, {todo.front()}));
  text += "# submitted with:\n";
  for (const SlurmArray& a :
       plan_arrays(todo.size(), static_cast<std::size_t>(s.settings.points_per_task), limits.max_array_size))
    text += shell_line(sbatch_command(script, a, s.settings.parallel)) + "\n";
  return text;
}

namespace {

/// The job ids (digits only, as sbatch printed them) of a submission record; a damaged
/// record names none.
std::vector<std::string> submitted_jobs(const nlohmann::json& record) {
  std::vector<std::string> ids;
  const auto arrays = record.find("arrays");
  if (arrays == record.end() || !arrays->is_array()) return ids;
  for (const auto& a : *arrays) {
    const auto id = a.is_object() ? a.find("job_id") : a.end();
    if (id == a.end() || !id->is_string()) continue;
    const std::string text = id->get<std::string>();
    if (!text.empty() && text.find_first_not_of("0123456789") == std::string::npos) ids.push_back(text);
  }
  return ids;
}

nlohmann::json submission_file(const fs::path& path) {
  return base::read_own_json(path, base::limits::kMaxSubmissionBytes, "Slurm submission record");
}

}  // namespace

std::vector<std::string> slurm_jobs_in_queue(const std::string& sweep_folder) {
  std::vector<std::string> alive;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(slurm_folder(sweep_folder), ec)) {
    if (entry.path().extension() != ".json") continue;
    std::vector<std::string> ids;
    try {
      ids = submitted_jobs(submission_file(entry.path()));
    } catch (const Error&) {
      continue;  // a damaged record names no job
    }
    for (const std::string& id : ids) {
      std::optional<bool> in_queue;
      try {
        in_queue = job_in_queue(id);
      } catch (const Error&) {
        return alive;  // no squeue here: no job of this machine's queue can be there
      }
      if (!in_queue || *in_queue) alive.push_back(id);  // unsure: taken as still there
    }
  }
  return alive;
}

std::string slurm_queued_note(const std::string& sweep_folder, const nlohmann::json& summary) {
  try {
    const std::string where = "summary.json";
    const auto submission = base::json_count(summary, "/launcher/submission", where, 1, 1 << 30, 0);
    const auto position = base::json_count(summary, "/launcher/position", where, 0, 1 << 30, -1);
    if (submission == 0 || position < 0) return "";
    const fs::path path = slurm_folder(sweep_folder) / (submission_stem(static_cast<int>(submission)) + ".json");
    const nlohmann::json record = submission_file(path);
    const auto per_task = base::json_count(record, "/points_per_task", path.string(), 1, 1 << 30, 1);
    for (std::size_t k = 0;; ++k) {
      const std::string at = fmt::format("/arrays/{}", k);
      if (!record.contains(nlohmann::json::json_pointer(at))) break;
      const auto offset = base::json_count(record, at + "/offset", path.string(), 0, 1 << 30, 0);
      const auto tasks = base::json_count(record, at + "/tasks", path.string(), 0, 1 << 30, 0);
      const std::string id = base::json_string(record, at + "/job_id", path.string(), "?");
      if (position >= offset && position < offset + tasks * per_task)
        return fmt::format("job {}_{} (submission {})", config::limits::excerpt(id, 20), (position - offset) / per_task,
                           submission);
    }
    return fmt::format("submission {}: not submitted", submission);
  } catch (const Error&) {
    return "";
  }
}

}  // namespace colearn::host::run
