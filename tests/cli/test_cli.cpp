// The colearn binary end to end: run folders, determinism, sweeps with -j, interruption,
// divergence, validation errors, report. Data: tiny IDX files written here (a learnable
// two-class problem: the class decides which half of the image is bright).
#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cli_process.hpp"
#include "host/run/plots/plots.hpp"
#include "run_folders.hpp"
#include "test_plugins.hpp"

extern char** environ;
namespace fs = std::filesystem;
using colearn::test::only_subfolder;
using colearn::test::summary_of;
using colearn::test::wait_until;
using colearn::test::without_timing;

namespace {

const std::string kColearn = std::string(COLEARN_TEST_BUILD_DIR) + "/bin/colearn";

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void put_u32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out += static_cast<char>((v >> shift) & 0xFF);
}

/// n images of 4x4 bytes and labels: label 0 bright top half, 1 bright bottom half, with
/// deterministic noise so the classes overlap a little.
void write_idx_pair(const colearn::test::TempDir& tmp, const std::string& stem, std::uint32_t n, std::uint32_t salt) {
  std::string images, labels;
  put_u32(images, 0x00000803);
  put_u32(images, n);
  put_u32(images, 4);
  put_u32(images, 4);
  put_u32(labels, 0x00000801);
  put_u32(labels, n);
  std::uint32_t state = 12345 + salt;
  for (std::uint32_t i = 0; i < n; ++i) {
    const int label = static_cast<int>((i * 7 + salt) % 2);
    labels += static_cast<char>(label);
    for (int p = 0; p < 16; ++p) {
      state = state * 1103515245u + 12345u;
      const int noise = static_cast<int>((state >> 16) % 120);
      const bool bright = (p < 8) == (label == 0);
      images += static_cast<char>(bright ? 135 + noise : noise);
    }
  }
  tmp.write(stem + "-images", images);
  tmp.write(stem + "-labels", labels);
}

struct Result {
  int exit_code = -1;
  std::string out, err;
  /// Last non-empty line of stdout: the run folder.
  std::string last_line() const {
    std::istringstream lines(out);
    std::string line, last;
    while (std::getline(lines, line))
      if (!line.empty()) last = line;
    return last;
  }
};

/// Starts colearn with args, stdout/stderr into files of `tmp`; returns the pid.
pid_t start(const colearn::test::TempDir& tmp, const std::vector<std::string>& args, const std::string& tag) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, tmp.file(tag + ".out").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, tmp.file(tag + ".err").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> text{kColearn};
  text.insert(text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : text) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, kColearn.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  REQUIRE(rc == 0);
  return pid;
}

Result finish(const colearn::test::TempDir& tmp, pid_t pid, const std::string& tag) {
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_file(tmp.file(tag + ".out"));
  r.err = read_file(tmp.file(tag + ".err"));
  return r;
}

Result colearn_cli(const colearn::test::TempDir& tmp, const std::vector<std::string>& args) {
  static int counter = 0;
  const std::string tag = "cmd" + std::to_string(++counter);
  return finish(tmp, start(tmp, args, tag), tag);
}

/// A folder with the tiny dataset and an experiment using it.
struct Project {
  colearn::test::TempDir tmp;
  std::string experiment;
  std::string runs;

  explicit Project(const std::string& extra = "", std::uint32_t train = 64, std::uint32_t test = 32) {
    write_idx_pair(tmp, "train", train, 0);
    write_idx_pair(tmp, "test", test, 1);
    runs = tmp.file("runs");
    experiment = write("exp.yaml", extra);
  }

  std::string write(const std::string& name, const std::string& extra) const {
    std::string yaml = R"(name: tiny
seed: 3
dataset:
  plugin: idx
  params:
    preset: custom
    dir: .
    train_images: train-images
    train_labels: train-labels
    test_images: test-images
    test_labels: test-labels
    num_classes: 2
learner:
  plugin: sgd
  params:
    hidden: [6]
    learning_rate: 0.5
schedule:
  phases:
    - {phase: train, epochs: 3}
)";
    yaml += extra;
    return tmp.write(name, yaml);
  }
};

}  // namespace

TEST_CASE("colearn run writes a complete run folder and prints it last", "[cli][run]") {
  Project p;
  const Result r = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string folder = r.last_line();
  CHECK(fs::path(folder).parent_path() == fs::path(p.runs));
  CHECK_THAT(fs::path(folder).filename().string(), Catch::Matches("[0-9]{8}-[0-9]{6}-tiny"));
  for (const char* f : {"config.yaml", "metrics.csv", "summary.json", "run.log"}) CHECK(fs::exists(folder + "/" + f));
  const std::string csv = read_file(folder + "/metrics.csv");
  CHECK(csv.rfind("phase,epoch,phase_epoch,samples,train_acc_output,test_acc_output,train_mse_output,test_mse_output,",
                  0) == 0);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 4);  // header + 3 epochs
  const auto s = summary_of(folder);
  CHECK(s["status"] == "completed");
  CHECK(s["seed"] == 3);
  CHECK(s["experiment"]["name"] == "tiny");
  CHECK(s["versions"]["plugins"]["learner"]["name"] == "sgd");
  CHECK(s["versions"]["plugins"]["dataset"]["name"] == "idx");
  CHECK(s["final"]["epochs_completed"] == 3);
  CHECK(s["final"]["test_acc_output"].get<double>() > 0.8);  // the data are easy
  CHECK(s["timings"]["phases"]["train"]["samples"] == 192);
  CHECK(read_file(folder + "/config.yaml").find("learning_rate: 0.5") != std::string::npos);
  CHECK(read_file(folder + "/run.log").find("finished: completed") != std::string::npos);
  if (colearn::host::run::gnuplot_available()) {
    CHECK(fs::file_size(folder + "/plots/accuracy.png") > 1000);
    CHECK(fs::exists(folder + "/plots/errors.png"));
  }
  // Never overwrite: the same run again gets a new folder.
  const Result again = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet"});
  REQUIRE(again.exit_code == 0);
  CHECK(again.last_line() != folder);
}

TEST_CASE("same seed gives identical metrics, another seed different ones", "[cli][determinism]") {
  Project p;
  auto metrics = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> args{"run", p.experiment, "--out", p.runs, "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    const Result r = colearn_cli(p.tmp, args);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return without_timing(read_file(r.last_line() + "/metrics.csv"));
  };
  const std::string a = metrics({}), b = metrics({}), c = metrics({"seed=4"});
  CHECK(a == b);
  CHECK(a != c);
}

TEST_CASE("a sweep runs grid x seeds, -j 2 gives the numbers of -j 1", "[cli][sweep]") {
  Project p(R"(sweep:
  grid:
    learner.params.learning_rate: [0.5, 0.05]
  seeds: [1, 2]
)");
  auto sweep = [&](const std::string& jobs) {
    const Result r = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "-j", jobs});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return r;
  };
  const Result one = sweep("1"), two = sweep("2");
  const std::string folder = two.last_line();
  // Both sweeps may start in the same second: the second folder then gets a "-2" suffix.
  CHECK_THAT(fs::path(folder).filename().string(), Catch::Matches(".*-tiny-sweep(-[0-9]+)?"));
  for (const char* point : {"001-learner.params.learning_rate=0.5-seed=1", "002-learner.params.learning_rate=0.5-seed=2",
                            "003-learner.params.learning_rate=0.05-seed=1",
                            "004-learner.params.learning_rate=0.05-seed=2"}) {
    INFO(point);
    REQUIRE(fs::exists(folder + "/" + point + "/summary.json"));
    CHECK(summary_of(folder + "/" + point)["status"] == "completed");
    CHECK(without_timing(read_file(folder + "/" + point + "/metrics.csv")) ==
          without_timing(read_file(one.last_line() + "/" + point + "/metrics.csv")));
  }
  CHECK(summary_of(folder + "/002-learner.params.learning_rate=0.5-seed=2")["seed"] == 2);
  // The point's config has its values and no sweep section.
  const std::string point_config = read_file(folder + "/003-learner.params.learning_rate=0.05-seed=1/config.yaml");
  CHECK(point_config.find("learning_rate: 0.05") != std::string::npos);
  CHECK(point_config.find("sweep") == std::string::npos);
  const std::string csv = read_file(folder + "/sweep.csv");
  CHECK(csv == read_file(one.last_line() + "/sweep.csv"));
  CHECK(csv.rfind("cell,learner.params.learning_rate,runs,completed,diverged,failed,interrupted,", 0) == 0);
  CHECK(csv.find("test_acc_output_mean,test_acc_output_std,test_acc_output_n") != std::string::npos);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 3);  // header + 2 grid cells
  CHECK(read_file(folder + "/sweep.md").find("| 1 | 0.5 | 2 | 2 completed |") != std::string::npos);
  // One console line per finished point.
  CHECK(std::count(two.err.begin(), two.err.end(), '\n') == 5);

  // The report shows what differs between the points and their headline metric.
  const Result report = colearn_cli(p.tmp, {"report", folder, "--format", "csv"});
  INFO(report.err);
  REQUIRE(report.exit_code == 0);
  CHECK(report.out.rfind("run,status,at,epoch,certificate,warnings,learner.params.learning_rate,seed,test_acc_output,"
                         "message\n",
                         0) == 0);
  CHECK(std::count(report.out.begin(), report.out.end(), '\n') == 5);
  // A sweep's points are named by their sweep.
  const std::string sweep_name = fs::path(folder).filename().string();
  CHECK_THAT(report.out, Catch::Contains("\n" + sweep_name +
                                         "/001-learner.params.learning_rate=0.5-seed=1,completed,final,3,none,0,0.5,1,"));
}

TEST_CASE("a sweep whose points fail or diverge says so even with --quiet", "[cli][sweep]") {
  // Point 2 reads a labels file as its images: validation opens every grid cell's dataset,
  // so the whole sweep is refused before any point runs, and nothing is written.
  Project p(R"(sweep:
  grid:
    dataset.params.train_images: [train-images, train-labels]
    learner.params.learning_rate: [0.5, 1e30]
)");
  const Result r = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet", "learner.params.loss=squared_error",
                                       "learner.params.output_activation=identity"});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("dataset: idx:") && Catch::Contains("train-labels"));
  CHECK((!fs::exists(p.runs) || fs::is_empty(p.runs)));

  // Only diverged points: still reported; diverged runs are results, so the exit is 0.
  const Result d = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet", "learner.params.loss=squared_error",
                                       "learner.params.output_activation=identity",
                                       "sweep.grid={learner.params.learning_rate: [0.5, 1e30]}"});
  CHECK(d.exit_code == 0);
  CHECK_THAT(d.err, Catch::Contains("sweep finished: 2 point(s): 1 completed, 1 diverged"));

  // All completed and --quiet: nothing on stderr.
  const Result ok = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet",
                                        "sweep.grid={learner.params.learning_rate: [0.5, 0.4]}"});
  CHECK(ok.exit_code == 0);
  CHECK(ok.err.empty());
}

TEST_CASE("SIGINT finishes the sample, writes everything as interrupted and exits 130", "[cli][interrupt]") {
  Project p("", 2000, 50);
  const pid_t pid =
      start(p.tmp, {"run", p.experiment, "--out", p.runs, "schedule.phases=[{phase: train, epochs: 100000}]"}, "long");
  // Wait until the first epoch is in metrics.csv, then interrupt.
  bool started = false;
  for (int i = 0; i < 600 && !started; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (!fs::exists(p.runs)) continue;
    for (const auto& e : fs::directory_iterator(p.runs)) {
      const std::string csv = read_file((e.path() / "metrics.csv").string());
      started = started || std::count(csv.begin(), csv.end(), '\n') >= 2;
    }
  }
  REQUIRE(started);
  ::kill(pid, SIGINT);
  const Result r = finish(p.tmp, pid, "long");
  INFO(r.err);
  CHECK(r.exit_code == 130);
  const std::string folder = r.last_line();
  const auto s = summary_of(folder);
  CHECK(s["status"] == "interrupted");
  CHECK_THAT(s["message"].get<std::string>(), Catch::Contains("interrupted in phase 'train'"));
  const std::string csv = read_file(folder + "/metrics.csv");
  CHECK(csv.back() == '\n');
  CHECK(read_file(folder + "/run.log").find("finished: interrupted") != std::string::npos);
  for (const auto& e : fs::directory_iterator(folder)) CHECK(e.path().string().find(".tmp-") == std::string::npos);
}

TEST_CASE("a huge learning rate diverges: status diverged, non-zero exit, message says where", "[cli][diverged]") {
  Project p;
  const Result r = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet",
                                       "learner.params.learning_rate=1e30", "learner.params.loss=squared_error",
                                       "learner.params.output_activation=identity"});
  CHECK(r.exit_code == 1);
  const auto s = summary_of(r.last_line());
  CHECK(s["status"] == "diverged");
  CHECK_THAT(s["message"].get<std::string>(), Catch::Contains("phase 'train'") && Catch::Contains("epoch 1"));
  CHECK_THAT(r.err, Catch::Contains("colearn: error: diverged"));
}

TEST_CASE("a collaborative run certifies the convergence condition in summary.json", "[cli][convergence]") {
  Project p;
  const std::vector<std::string> collaborative = {
      "learner={plugin: collaborative, params: {hidden: [6, 4]}}",
      "schedule.phases=[{phase: pretrain, epochs: 1}, {phase: finetune, epochs: 2}]"};
  std::vector<std::string> args = {"run", p.experiment, "--out", p.runs, "--quiet"};
  args.insert(args.end(), collaborative.begin(), collaborative.end());
  const Result bounded = colearn_cli(p.tmp, args);
  INFO(bounded.err);
  REQUIRE(bounded.exit_code == 0);
  const auto s = summary_of(bounded.last_line());
  CHECK(s["convergence_held"] == true);
  CHECK(s["final"]["convergence_held"] == 1);
  for (const char* output : {"sub1", "sub2", "collab"}) {
    const auto& c = s["convergence"][std::string("margin_") + output];
    CHECK(c["held"] == true);
    CHECK(c["violating_steps"] == 0);
    CHECK(c["steps_checked"] == 3 * 64);
  }

  // With the bound switched off and a large gain the same check reports the violation.
  args.push_back("learner.params.finetune={l0: 50.0, norm: off}");
  const Result unbounded = colearn_cli(p.tmp, args);
  INFO(unbounded.err);
  const auto u = summary_of(unbounded.last_line());
  CHECK(u["convergence_held"] == false);
  CHECK(u["final"]["convergence_held"] == 0);
  CHECK(u["convergence"]["margin_sub1"]["violating_steps"].get<long>() > 0);
  // ... and says so: a warning in summary.json and on the console.
  REQUIRE(u["warnings"].is_array());
  REQUIRE_FALSE(u["warnings"].empty());
  CHECK_THAT(u["warnings"][0].get<std::string>(),
             Catch::Contains("convergence certificate margin_") && Catch::Contains("violated at"));
  CHECK_THAT(unbounded.err, Catch::Contains("colearn: warning: convergence certificate margin_"));
  CHECK(s["warnings"].empty());
}

TEST_CASE("validate: ok, unknown key, wrong type, unknown plugin", "[cli][validate]") {
  Project p;
  const Result ok = colearn_cli(p.tmp, {"validate", p.experiment});
  INFO(ok.err);
  CHECK(ok.exit_code == 0);
  CHECK(ok.out == p.experiment + ": ok\n");
  CHECK_FALSE(fs::exists(p.runs));  // nothing run, nothing written

  const std::string unknown_key = p.write("unknown.yaml", "lerner: {plugin: sgd}\n");
  const Result r1 = colearn_cli(p.tmp, {"validate", unknown_key});
  CHECK(r1.exit_code == 2);
  CHECK_THAT(r1.err, Catch::StartsWith("colearn: error: " + unknown_key + ":21:1:") && Catch::Contains("lerner"));

  const std::string wrong_type = p.write("wrong.yaml", "");
  const Result r2 = colearn_cli(p.tmp, {"validate", wrong_type, "learner.params.learning_rate=abc"});
  CHECK(r2.exit_code == 2);
  CHECK_THAT(r2.err, Catch::Contains("learning_rate") && Catch::Contains("abc"));
  std::string bad_type_yaml = read_file(p.experiment);
  bad_type_yaml.replace(bad_type_yaml.find("learning_rate: 0.5"), 18, "learning_rate: fast");
  const std::string wrong_in_file = p.tmp.write("wrong2.yaml", bad_type_yaml);
  const Result r3 = colearn_cli(p.tmp, {"validate", wrong_in_file});
  CHECK(r3.exit_code == 2);
  CHECK_THAT(r3.err, Catch::Contains(wrong_in_file + ":17:20") && Catch::Contains("learning_rate"));

  const Result r4 = colearn_cli(p.tmp, {"validate", p.experiment, "learner.plugin=nosuch"});
  CHECK(r4.exit_code == 2);
  CHECK_THAT(r4.err, Catch::Contains("nosuch") && Catch::Contains("sgd"));
  CHECK_THAT(r4.err, Catch::StartsWith("colearn: error: <command line>:"));  // where the name was set

  // run refuses the same before creating any folder.
  const Result r5 = colearn_cli(p.tmp, {"run", wrong_in_file, "--out", p.runs});
  CHECK(r5.exit_code == 2);
  CHECK_FALSE(fs::exists(p.runs));
}

TEST_CASE("messages name what is wrong: not a file, an empty list, a sweep cell, a swapped plugin, a sweep folder",
          "[cli][validate]") {
  Project p;
  // An experiment file that is a folder, a device or a FIFO: said as such, and a FIFO never waited on.
  fs::create_directories(p.tmp.file("a_folder"));
  REQUIRE(::mkfifo(p.tmp.file("a_fifo").c_str(), 0600) == 0);
  const std::vector<std::pair<std::string, std::string>> not_files{
      {p.tmp.file("a_folder"), "is a folder; expected an experiment file"},
      {"/dev/null", "is a device; expected an experiment file (YAML) as a regular file"},
      {p.tmp.file("a_fifo"), "is a FIFO; expected an experiment file (YAML) as a regular file"}};
  for (const auto& [file, said] : not_files) {
    const Result r = colearn_cli(p.tmp, {"validate", file});
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains(said));
  }
  // An empty list is called one.
  const Result empty = colearn_cli(p.tmp, {"validate", p.experiment, "learner.params.hidden=[]"});
  CHECK(empty.exit_code == 2);
  CHECK_THAT(empty.err, Catch::Contains("learner.params.hidden: expected") && Catch::Contains("got an empty list"));
  // learner.plugin=NAME alone keeps the params of the plugin it replaces: the refusal says so,
  // at the file's line, and a sweep's refusal names the cell.
  const Result swapped = colearn_cli(p.tmp, {"validate", p.experiment, "learner.plugin=collaborative"});
  CHECK(swapped.exit_code == 2);
  CHECK_THAT(swapped.err, Catch::StartsWith("colearn: error: " + p.experiment + ":") &&
                              Catch::Contains("unknown key 'learning_rate'") &&
                              Catch::Contains("the command line set learner.plugin=collaborative") &&
                              Catch::Contains("learner.params={...}"));
  const Result cell = colearn_cli(p.tmp, {"validate", p.experiment, "-m", "learner.plugin=sgd,collaborative"});
  CHECK(cell.exit_code == 2);
  CHECK_THAT(cell.err, Catch::Contains("in the sweep's cell learner.plugin=collaborative: "));
  // resume given a sweep folder points at sweep resume.
  const fs::path sweep(p.tmp.file("a-sweep"));
  fs::create_directories(sweep);
  p.tmp.write("a-sweep/manifest.json", "{}");
  const Result resume = colearn_cli(p.tmp, {"resume", sweep.string()});
  CHECK(resume.exit_code == 2);
  CHECK_THAT(resume.err, Catch::Contains("a sweep folder, not a run folder: colearn sweep resume " + sweep.string()));
}

TEST_CASE("the default data folder need not exist: a sweep runs without it, a data_dir given is checked",
          "[cli][sweep]") {
  // A fresh clone has no data/ until scripts/fetch-data.sh; what a run records names it.
  Project p(R"(sweep:
  grid:
    learner.params.learning_rate: [0.5, 0.05]
)");
  const std::string absent = p.tmp.file("no-data-yet");
  const char* before = std::getenv("COLEARN_DATA_DIR");
  const std::string saved = before ? before : "";
  ::setenv("COLEARN_DATA_DIR", absent.c_str(), 1);
  const Result sweep = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs});
  const Result explicit_absent = colearn_cli(p.tmp, {"validate", p.experiment, "data_dir=" + p.tmp.file("elsewhere")});
  if (before)
    ::setenv("COLEARN_DATA_DIR", saved.c_str(), 1);
  else
    ::unsetenv("COLEARN_DATA_DIR");
  INFO(sweep.err);
  CHECK(sweep.exit_code == 0);
  CHECK_THAT(read_file(sweep.last_line() + "/manifest.json"), Catch::Contains(absent));
  // A data_dir the user names is still checked.
  CHECK(explicit_absent.exit_code == 2);
  CHECK_THAT(explicit_absent.err, Catch::Contains("data_dir: expected the folder datasets read their files from"));
}

TEST_CASE("help, --version, usage errors and report errors", "[cli]") {
  colearn::test::TempDir tmp;
  const Result help = colearn_cli(tmp, {"help"});
  CHECK(help.exit_code == 0);
  for (const char* c : {"run FILE", "validate FILE", "plugins", "report PATH"}) CHECK_THAT(help.out, Catch::Contains(c));
  // Every verb explains itself.
  for (const std::string verb : {"run", "validate", "plugins", "report", "kinematics", "sweep", "eval"}) {
    INFO(verb);
    const Result own = colearn_cli(tmp, {verb, "--help"});
    CHECK(own.exit_code == 0);
    CHECK_THAT(own.out, Catch::StartsWith("usage: colearn " + verb + " "));
    CHECK(colearn_cli(tmp, {"help", verb}).out == own.out);
    CHECK(colearn_cli(tmp, {verb, "-h"}).out == own.out);
  }
  CHECK_THAT(colearn_cli(tmp, {"run", "--help"}).out, Catch::Contains("-m, --multirun") && Catch::Contains("~KEY"));
  const Result version = colearn_cli(tmp, {"--version"});
  CHECK(version.exit_code == 0);
  CHECK_THAT(version.out, Catch::StartsWith("colearn 0.1.0"));
  const Result none = colearn_cli(tmp, {});
  CHECK(none.exit_code == 2);
  const Result unknown = colearn_cli(tmp, {"frobnicate"});
  CHECK(unknown.exit_code == 2);
  CHECK_THAT(unknown.err, Catch::Contains("unknown command 'frobnicate'"));
  const Result bad_jobs = colearn_cli(tmp, {"run", "x.yaml", "-j", "zero"});
  CHECK(bad_jobs.exit_code == 2);
  CHECK_THAT(bad_jobs.err, Catch::Contains("-j"));
  const Result missing = colearn_cli(tmp, {"run", tmp.file("missing.yaml")});
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.err, Catch::Contains("missing.yaml"));
  const Result report = colearn_cli(tmp, {"report", tmp.path().string()});
  CHECK(report.exit_code == 2);
  CHECK_THAT(report.err, Catch::Contains("neither a run folder"));
  const Result plugins = colearn_cli(tmp, {"plugins", "--json"});
  CHECK(plugins.exit_code == 0);
  CHECK(nlohmann::json::parse(plugins.out)["plugins"].is_array());
}

TEST_CASE("report beside reference numbers", "[cli][report]") {
  Project p;
  const Result r1 = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet"});
  const Result r2 = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet", "seed=9"});
  REQUIRE(r1.exit_code == 0);
  REQUIRE(r2.exit_code == 0);
  const std::string reference = p.tmp.write("paper.yaml", R"(title: Tiny reference
columns: [acc]
scale: 100
rows:
  "two-layer net": {acc: 98.2}
  "other": {acc: 50}
metrics: {acc: test_acc_output}
experiments: {tiny: "two-layer net"}
)");
  const Result rep = colearn_cli(p.tmp, {"report", r1.last_line(), r2.last_line(), "--reference", reference});
  INFO(rep.err);
  REQUIRE(rep.exit_code == 0);
  CHECK_THAT(rep.out, Catch::Contains("Tiny reference") && Catch::Contains("| row | runs | acc ours | acc reference |"));
  CHECK_THAT(rep.out, Catch::Contains("| two-layer net | 2 | "));
  CHECK_THAT(rep.out, Catch::Contains(" | 98.2 |"));
  CHECK_THAT(rep.out, Catch::Contains("| other | 0 |  | 50 |"));

  const std::string bad = p.tmp.write("bad.yaml", "columns: [acc]\nrows:\n  x: {acc: high}\n");
  const Result err = colearn_cli(p.tmp, {"report", r1.last_line(), "--reference", bad});
  CHECK(err.exit_code == 2);
  CHECK_THAT(err.err, Catch::Contains("bad.yaml:3:"));
  // An unknown key gets the binder's message: located, with "did you mean" and the known keys.
  const std::string typo = p.tmp.write("typo.yaml", "colums: [acc]\nrows:\n  x: {acc: 1}\n");
  const Result typo_err = colearn_cli(p.tmp, {"report", r1.last_line(), "--reference", typo});
  CHECK(typo_err.exit_code == 2);
  CHECK_THAT(typo_err.err, Catch::Contains("typo.yaml:1:1: reference: unknown key 'colums'; did you mean 'columns'?; known: "));

  // Cells fed from a named experiment's metric (a table whose columns come from different runs).
  const std::string sourced = p.tmp.write("sourced.yaml", R"(columns: [train, test]
rows:
  "row A": {test: 90}
sources:
  "row A": {train: "tiny:train_acc_output", test: "tiny:test_acc_output"}
)");
  const Result src = colearn_cli(p.tmp, {"report", r1.last_line(), "--reference", sourced, "--format", "csv"});
  INFO(src.err);
  REQUIRE(src.exit_code == 0);
  const double train = summary_of(r1.last_line())["final"]["train_acc_output"];
  const double test = summary_of(r1.last_line())["final"]["test_acc_output"];
  // csv at full precision: the shortest text of each double (a mean of one run is its value).
  CHECK_THAT(src.out, Catch::StartsWith("row,runs,train ours,train ours std,train reference,test ours,test ours std,"
                                        "test reference\n"));
  CHECK_THAT(src.out, Catch::Contains(fmt::format("row A,1,{},,,{},,90", train, test)));
  const std::string bad_source =
      p.tmp.write("bad_source.yaml", "columns: [acc]\nrows:\n  x: {acc: 1}\nsources:\n  x: {acc: tiny}\n");
  const Result bad_src = colearn_cli(p.tmp, {"report", r1.last_line(), "--reference", bad_source});
  CHECK(bad_src.exit_code == 2);
  CHECK_THAT(bad_src.err, Catch::Contains("bad_source.yaml:5:") && Catch::Contains("expected EXPERIMENT:METRIC"));

  // --figures: the reference's figures, ours (mean, std over the two seeds) beside its value,
  // drawn from the table's own numbers (figures/NAME.csv).
  const std::string drawn = p.tmp.write("drawn.yaml", R"Y(columns: [acc]
scale: 100
rows:
  "two-layer net": {acc: 98.2}
metrics: {acc: test_acc_output}
experiments: {tiny: "two-layer net"}
figures:
  - {name: accuracy, title: "ours beside the paper", y_label: "test accuracy (%)", columns: [acc]}
)Y");
  const std::string out = p.tmp.file("table");
  const Result fig = colearn_cli(p.tmp, {"report", r1.last_line(), r2.last_line(), "--reference", drawn, "--figures", out});
  INFO(fig.err);
  REQUIRE(fig.exit_code == (std::system("command -v gnuplot > /dev/null 2>&1") == 0 ? 0 : 2));
  const double a1 = summary_of(r1.last_line())["final"]["test_acc_output"];
  const double a2 = summary_of(r2.last_line())["final"]["test_acc_output"];
  const std::string numbers = colearn::test::slurp(fs::path(out) / "figures" / "accuracy.csv");
  CHECK_THAT(numbers, Catch::StartsWith("category,acc colearn,acc colearn error,acc reference,acc reference error\n"));
  CHECK_THAT(numbers, Catch::Contains(fmt::format("two-layer net,{},", 100 * (a1 + a2) / 2)) &&
                          Catch::EndsWith(",98.2,0\n"));
  const Result no_reference = colearn_cli(p.tmp, {"report", r1.last_line(), "--figures", out});
  CHECK(no_reference.exit_code != 0);
  CHECK_THAT(no_reference.err, Catch::Contains("--figures draws a reference file's figures; it goes with --reference"));
  const Result undeclared = colearn_cli(p.tmp, {"report", r1.last_line(), "--reference", reference, "--figures", out});
  CHECK(undeclared.exit_code != 0);
  CHECK_THAT(undeclared.err, Catch::Contains("paper.yaml declares no figures"));
  const std::string bad_figure = p.tmp.write("bad_figure.yaml", "columns: [acc]\nrows:\n  x: {acc: 1}\n"
                                                                 "figures: [{name: f, columns: [accuracy]}]\n");
  const Result bad_fig = colearn_cli(p.tmp, {"report", r1.last_line(), "--reference", bad_figure});
  CHECK(bad_fig.exit_code == 2);
  CHECK_THAT(bad_fig.err, Catch::Contains("bad_figure.yaml:4:") && Catch::Contains("'accuracy' is not one of the columns: acc"));
}

TEST_CASE("run --cfg prints the resolved config, every plugin default included, and runs nothing", "[cli][cfg]") {
  Project p;
  const Result cfg = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--cfg", "+learner.params.momentum=0.5"});
  INFO(cfg.err);
  REQUIRE(cfg.exit_code == 0);
  CHECK_FALSE(fs::exists(p.runs));
  CHECK_THAT(cfg.out, Catch::Contains("learning_rate: 0.5") && Catch::Contains("momentum: 0.5") &&
                          Catch::Contains("batch_size: 1") && Catch::Contains("weight_decay: 0.0") &&
                          Catch::Contains("hidden_activation: sigmoid") && Catch::Contains("precision: float"));
  CHECK_THAT(cfg.out, Catch::Contains("limit_train: 0"));  // the dataset plugin's defaults too
}

TEST_CASE("config.yaml is fully resolved and reruns to the same numbers", "[cli][cfg]") {
  Project p;
  const Result r = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet",
                                       "learner.params.hidden_activation=leaky_relu"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string config = read_file(r.last_line() + "/config.yaml");
  CHECK_THAT(config, Catch::Contains("momentum: 0.0") && Catch::Contains("init: uniform_fan_in"));
  // An activation that takes parameters is written with them.
  CHECK_THAT(config, Catch::Contains("name: leaky_relu") && Catch::Contains("slope:"));
  // Relative data paths are relative to the experiment's folder: rerun the copy from there.
  const std::string copy = p.tmp.write("rerun.yaml", config);
  const Result again = colearn_cli(p.tmp, {"run", copy, "--out", p.runs, "--quiet"});
  INFO(again.err);
  REQUIRE(again.exit_code == 0);
  CHECK(without_timing(read_file(again.last_line() + "/metrics.csv")) ==
        without_timing(read_file(r.last_line() + "/metrics.csv")));
  CHECK(read_file(again.last_line() + "/config.yaml") == config);
}

TEST_CASE("multirun sweeps from the command line (-m): the YAML sweep's points, bit for bit", "[cli][multirun]") {
  Project p(R"(sweep:
  grid:
    learner.params.learning_rate: [0.5, 0.05]
  seeds: [1, 2]
)");
  const std::string plain = p.write("plain.yaml", "");
  const Result yaml = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet"});
  const Result multirun = colearn_cli(p.tmp, {"run", plain, "--out", p.runs, "--quiet", "-m",
                                              "learner.params.learning_rate=0.5,0.05", "seed=range(1,3)"});
  INFO(yaml.err << multirun.err);
  REQUIRE(yaml.exit_code == 0);
  REQUIRE(multirun.exit_code == 0);
  for (const char* point : {"001-learner.params.learning_rate=0.5-seed=1", "004-learner.params.learning_rate=0.05-seed=2"}) {
    INFO(point);
    CHECK(without_timing(read_file(multirun.last_line() + "/" + point + "/metrics.csv")) ==
          without_timing(read_file(yaml.last_line() + "/" + point + "/metrics.csv")));
  }
  // Without -m the same override is refused before anything is written.
  const Result refused = colearn_cli(p.tmp, {"run", plain, "--out", p.tmp.file("other"), "seed=1,2"});
  CHECK(refused.exit_code == 2);
  CHECK_THAT(refused.err, Catch::Contains("add -m (--multirun)"));
  CHECK_FALSE(fs::exists(p.tmp.file("other")));
  // A group axis: every option of conf/learner/, named by its option in folder names.
  p.tmp.write("conf/learner/small.yaml", "plugin: sgd\nparams: {hidden: [3], learning_rate: 0.5}\n");
  p.tmp.write("conf/learner/large.yaml", "plugin: sgd\nparams: {hidden: [9], learning_rate: 0.5}\n");
  const std::string grouped = p.tmp.write("grouped.yaml", "defaults:\n  - learner: small\n" + [&] {
    std::string text = read_file(plain);
    return text.substr(0, text.find("learner:"));
  }() + "schedule:\n  phases:\n    - {phase: train, epochs: 1}\n");
  const Result groups = colearn_cli(p.tmp, {"run", grouped, "--out", p.runs, "--quiet", "-m", "learner=small,large"});
  INFO(groups.err);
  REQUIRE(groups.exit_code == 0);
  CHECK(fs::exists(groups.last_line() + "/001-learner=small/summary.json"));
  CHECK(fs::exists(groups.last_line() + "/002-learner=large/summary.json"));
  CHECK_THAT(read_file(groups.last_line() + "/002-learner=large/config.yaml"), Catch::Contains("hidden: [9]"));
  CHECK_THAT(read_file(groups.last_line() + "/sweep.md"), Catch::Contains("| 2 | large | 1 | 1 completed |"));
}

TEST_CASE("report: differing keys and headline metrics, --metrics, --at, --sort, --format", "[cli][report]") {
  Project p;
  const Result fast = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet"});
  const Result slow = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet", "learner.params.learning_rate=0.05"});
  REQUIRE(fast.exit_code == 0);
  REQUIRE(slow.exit_code == 0);
  const std::string a = fast.last_line(), b = slow.last_line();
  const std::string a_name = fs::path(a).filename().string(), b_name = fs::path(b).filename().string();
  const auto sa = summary_of(a), sb = summary_of(b);
  CHECK(sa["headline"] == nlohmann::json::array({"test_acc_output"}));

  const Result md = colearn_cli(p.tmp, {"report", a, b});
  INFO(md.err);
  REQUIRE(md.exit_code == 0);
  CHECK_THAT(md.out, Catch::StartsWith("| run | status | at | certificate | warnings | learner.params.learning_rate | "
                                       "test_acc_output |\n"));
  CHECK_THAT(md.out, Catch::Contains(fmt::format("| {} | completed | epoch 3 | none | 0 | 0.05 | {:.6g} |", b_name,
                                                 sb["final"]["test_acc_output"].get<double>())));

  const Result picked = colearn_cli(p.tmp, {"report", a, b, "--metrics", "train_*,epochs_completed", "--format", "csv"});
  REQUIRE(picked.exit_code == 0);
  CHECK_THAT(picked.out, Catch::StartsWith("run,status,at,epoch,certificate,warnings,learner.params.learning_rate,"
                                           "train_acc_output,train_mse_output,epochs_completed,message\n"));

  // --at epoch=1 reads metrics.csv's first row; --at min its smallest value.
  const std::string csv = read_file(a + "/metrics.csv");
  const std::string first_row = csv.substr(csv.find('\n') + 1);
  const double epoch1_mse = std::stod(first_row.substr(0, first_row.find('\n')).substr(
      [&] {
        std::size_t at = 0;
        for (int c = 0; c < 6; ++c) at = first_row.find(',', at) + 1;  // column 7: train_mse_output
        return at;
      }()));
  const Result at = colearn_cli(p.tmp, {"report", a, "--metrics", "train_mse_output", "--at", "epoch=1", "--format", "json"});
  INFO(at.err);
  REQUIRE(at.exit_code == 0);
  const auto rows = nlohmann::json::parse(at.out);
  REQUIRE(rows.size() == 1);
  CHECK(rows[0]["metrics"]["train_mse_output"].get<double>() == epoch1_mse);
  CHECK(rows[0]["at"] == "epoch=1");
  const Result best = colearn_cli(p.tmp, {"report", a, "--metrics", "test_acc_output", "--at", "best", "--format", "json"});
  CHECK(nlohmann::json::parse(best.out)[0]["metrics"]["test_acc_output"] == sa["best"]["test_acc_output"]);

  // --sort: by a metric, '-' for descending; an unknown column or option value is an error.
  const Result sorted = colearn_cli(p.tmp, {"report", a, b, "--sort", "-learner.params.learning_rate", "--format", "csv"});
  REQUIRE(sorted.exit_code == 0);
  // Whole rows: two runs made in the same second are named NAME and NAME-2.
  const std::string a_row = "\n" + a_name + ",", b_row = "\n" + b_name + ",";
  REQUIRE(sorted.out.find(a_row) != std::string::npos);
  REQUIRE(sorted.out.find(b_row) != std::string::npos);
  CHECK(sorted.out.find(a_row) < sorted.out.find(b_row));
  const Result ascending = colearn_cli(p.tmp, {"report", a, b, "--sort=learner.params.learning_rate", "--format", "csv"});
  CHECK(ascending.out.find(b_row) < ascending.out.find(a_row));
  const Result bad_sort = colearn_cli(p.tmp, {"report", a, b, "--sort", "nosuch"});
  CHECK(bad_sort.exit_code == 2);
  CHECK_THAT(bad_sort.err, Catch::Contains("--sort: 'nosuch' is not a column"));
  CHECK_THAT(colearn_cli(p.tmp, {"report", a, "--at", "soon"}).err, Catch::Contains("--at: expected last, best"));
}

TEST_CASE("summary.json records provenance: build, compiler, CPU and the experiment's git state", "[cli][provenance]") {
  Project p;
  const Result r = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet"});
  REQUIRE(r.exit_code == 0);
  const auto s = summary_of(r.last_line());
  const auto& prov = s["provenance"];
  CHECK(prov["colearn"]["version"] == "0.1.0");
  CHECK_THAT(prov["colearn"]["build_id"].get<std::string>(), Catch::Matches("[0-9a-f]{16,}"));
  CHECK_FALSE(prov["compiler"]["id"].get<std::string>().empty());
  CHECK_THAT(prov["compiler"]["flags"].get<std::string>(), Catch::Contains("-O"));
  CHECK_FALSE(prov["eigen_simd"].get<std::string>().empty());
  CHECK(prov["cpu"]["model"].is_string());

  // The experiment's repository: none for a scratch folder outside git; with git, its state.
  const bool in_git = std::system(("git -C " + p.tmp.path().string() + " rev-parse 2>/dev/null >/dev/null").c_str()) == 0;
  if (!in_git) CHECK(prov["experiment_repository"].is_null());
  if (std::system("git --version >/dev/null 2>&1") != 0) {
    WARN("git is not installed: the repository part is not checked");
    return;
  }
  const std::string repo = p.tmp.path().string();
  const std::string git = "git -C " + repo + " -c user.name=t -c user.email=t@t ";
  REQUIRE(std::system((git + "init -q && " + git + "add exp.yaml && " + git + "commit -q -m exp").c_str()) == 0);
  const Result clean = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet"});
  const auto c = summary_of(clean.last_line())["provenance"]["experiment_repository"];
  REQUIRE(c.is_object());
  CHECK(c["commit"].get<std::string>().size() == 40);
  CHECK(c["untracked_files"].get<int>() > 0);  // the data files and runs/ are not committed
  CHECK(c["diff_hash"].is_null());
  // A local change to the experiment: dirty, and the hash of its diff.
  p.tmp.write("exp.yaml", read_file(p.experiment) + "# tuned\n");
  const Result dirty = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet"});
  const auto d = summary_of(dirty.last_line())["provenance"]["experiment_repository"];
  CHECK(d["dirty"] == true);
  CHECK(d["changed_files"] == 1);
  REQUIRE(std::system((git + "diff HEAD --binary | git hash-object --stdin > " + p.tmp.file("hash.txt")).c_str()) == 0);
  std::string expected = read_file(p.tmp.file("hash.txt"));
  expected = expected.substr(0, expected.find('\n'));
  CHECK(d["diff_hash"] == expected);
}

namespace {

std::string status_in(const fs::path& folder) {
  std::error_code ec;
  if (!fs::exists(folder / "summary.json", ec)) return "";
  try {
    return summary_of(folder.string()).value("status", "");
  } catch (const std::exception&) {
    return "";  // caught between the temp file and the rename: not yet readable
  }
}

}  // namespace

TEST_CASE("a running run says so in summary.json, killed, report shows it as killed", "[cli][lifecycle]") {
  Project p("", 2000, 50);
  const pid_t pid =
      start(p.tmp, {"run", p.experiment, "--out", p.runs, "schedule.phases=[{phase: train, epochs: 100000}]"}, "long");
  fs::path folder;
  REQUIRE(wait_until([&] {
    folder = only_subfolder(p.runs);
    return !folder.empty() && status_in(folder) == "running";
  }));
  const auto s = summary_of(folder.string());
  CHECK(s["process"]["pid"] == pid);
  CHECK_FALSE(s["process"]["host"].get<std::string>().empty());
  CHECK(s["heartbeat_unix"].get<double>() > 0);
  CHECK(s["heartbeat_seconds"].get<double>() > 0);
  // While it runs, report shows it running.
  const Result live = colearn_cli(p.tmp, {"report", folder.string(), "--format", "csv"});
  CHECK_THAT(live.out, Catch::Contains(folder.filename().string() + ",running"));

  ::kill(pid, SIGKILL);
  const Result killed_run = finish(p.tmp, pid, "long");
  CHECK(killed_run.exit_code == 128 + SIGKILL);
  CHECK(status_in(folder) == "running");  // nothing could write the final summary
  const Result report = colearn_cli(p.tmp, {"report", folder.string()});
  INFO(report.err);
  REQUIRE(report.exit_code == 0);
  CHECK_THAT(report.out, Catch::Contains("| killed |"));
  CHECK_THAT(report.out, Catch::Contains("is gone"));
}

TEST_CASE("a killed sweep: its finished points are reported, status lists every point, resume completes it",
          "[cli][lifecycle][sweep]") {
  Project p(R"(sweep:
  grid:
    learner.params.learning_rate: [0.5, 0.2, 0.05]
)", 2000, 50);
  const std::string epochs = "schedule.phases=[{phase: train, epochs: 80}]";
  // The same sweep, uninterrupted: what the resumed one must give.
  const Result whole = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.tmp.file("whole"), "--quiet", epochs});
  INFO(whole.err);
  REQUIRE(whole.exit_code == 0);

  const pid_t pid = start(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet", epochs}, "sweep");
  fs::path sweep;
  REQUIRE(wait_until([&] {
    sweep = only_subfolder(p.runs);
    return !sweep.empty() && fs::exists(sweep / "manifest.json");
  }));
  // The manifest is there before the first point is done: every point, its config and hash.
  const auto manifest = nlohmann::json::parse(read_file((sweep / "manifest.json").string()));
  REQUIRE(manifest["points"].size() == 3);
  CHECK(manifest["points"][1]["name"] == "002-learner.params.learning_rate=0.2");
  CHECK_THAT(manifest["points"][1]["config"].get<std::string>(), Catch::Contains("learning_rate: 0.2"));
  CHECK(manifest["config_hash"].get<std::string>().size() == 16);
  REQUIRE(wait_until([&] {
    return status_in(sweep / "001-learner.params.learning_rate=0.5") == "completed" &&
           status_in(sweep / "002-learner.params.learning_rate=0.2") == "running";
  }));
  ::kill(pid, SIGKILL);
  finish(p.tmp, pid, "sweep");
  CHECK_FALSE(fs::exists(sweep / "sweep.md"));  // killed before its tables

  const Result status = colearn_cli(p.tmp, {"sweep", "status", sweep.string()});
  INFO(status.err);
  REQUIRE(status.exit_code == 0);
  CHECK_THAT(status.out, Catch::Contains("3 point(s): 1 completed, 1 killed, 1 pending"));
  CHECK_THAT(status.out, Catch::Contains("| 1 | 002-learner.params.learning_rate=0.2 | killed |"));
  CHECK_THAT(status.out, Catch::Contains("| 2 | 003-learner.params.learning_rate=0.05 | pending |"));

  const Result report = colearn_cli(p.tmp, {"report", sweep.string(), "--format", "csv"});
  INFO(report.err);
  REQUIRE(report.exit_code == 0);
  const std::string sweep_name = sweep.filename().string();
  CHECK_THAT(report.out, Catch::Contains(sweep_name + "/001-learner.params.learning_rate=0.5,completed,final,80,"));
  CHECK_THAT(report.out, Catch::Contains(sweep_name + "/002-learner.params.learning_rate=0.2,killed,"));
  // The point not started yet is listed too, from the manifest.
  CHECK_THAT(report.out, Catch::Contains(sweep_name + "/003-learner.params.learning_rate=0.05,pending,"));

  const bool had_checkpoint = fs::exists(sweep / "002-learner.params.learning_rate=0.2" / "checkpoint.ckpt");
  const Result resumed = colearn_cli(p.tmp, {"sweep", "resume", sweep.string(), "--quiet"});
  INFO(resumed.err);
  REQUIRE(resumed.exit_code == 0);
  CHECK(resumed.last_line() == sweep.string());
  CHECK_THAT(colearn_cli(p.tmp, {"sweep", "status", sweep.string()}).out, Catch::Contains("3 point(s): 3 completed"));
  // Killed after its first checkpoint (an epoch's end), the point continued from it in its
  // own folder; killed before, it ran again, its folder kept aside (tests/resume kills a
  // point inside an epoch on purpose).
  if (had_checkpoint) {
    CHECK_FALSE(fs::exists(sweep / "attempts"));
    CHECK_THAT(read_file((sweep / "002-learner.params.learning_rate=0.2" / "run.log").string()),
               Catch::Contains("resuming from"));
  } else {
    CHECK(fs::exists(sweep / "attempts" / "002-learner.params.learning_rate=0.2-1" / "config.yaml"));
  }
  for (const char* point : {"001-learner.params.learning_rate=0.5", "002-learner.params.learning_rate=0.2",
                            "003-learner.params.learning_rate=0.05"}) {
    INFO(point);
    CHECK(without_timing(read_file((sweep / point / "metrics.csv").string())) ==
          without_timing(read_file(whole.last_line() + "/" + point + "/metrics.csv")));
  }
  CHECK(read_file((sweep / "sweep.csv").string()) == read_file(whole.last_line() + "/sweep.csv"));

  // Nothing left to do: resume runs nothing. A changed experiment is refused.
  const Result again = colearn_cli(p.tmp, {"sweep", "resume", sweep.string()});
  CHECK(again.exit_code == 0);
  CHECK_THAT(again.err, Catch::Contains("0 of 3 point(s) to run"));
  p.write("exp.yaml", R"(sweep:
  grid:
    learner.params.learning_rate: [0.5, 0.2, 0.01]
)");
  const Result changed = colearn_cli(p.tmp, {"sweep", "resume", sweep.string()});
  CHECK(changed.exit_code == 2);
  CHECK_THAT(changed.err, Catch::Contains("the experiment changed since this sweep started"));
}

TEST_CASE("run --manifest DIR --index I runs one point from the manifest's config", "[cli][sweep]") {
  Project p(R"(sweep:
  grid:
    learner.params.learning_rate: [0.5, 0.05]
)");
  const Result sweep = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet"});
  REQUIRE(sweep.exit_code == 0);
  const fs::path dir = sweep.last_line();
  const std::string point = (dir / "002-learner.params.learning_rate=0.05").string();
  const std::string before = without_timing(read_file(point + "/metrics.csv"));
  const std::string overrides_before = read_file(point + "/overrides.yaml");
  // A completed point is not run again.
  const Result done = colearn_cli(p.tmp, {"run", "--manifest", dir.string(), "--index", "1"});
  CHECK(done.exit_code == 0);
  CHECK_THAT(done.err, Catch::Contains("already completed"));
  // After a crash (here: the folder gone), the point runs again to the same numbers.
  fs::remove_all(point);
  const Result again = colearn_cli(p.tmp, {"run", "--manifest", dir.string(), "--index=1", "--quiet"});
  INFO(again.err);
  REQUIRE(again.exit_code == 0);
  CHECK(again.last_line() == point);
  CHECK(without_timing(read_file(point + "/metrics.csv")) == before);
  // Its record as the in-process point's: the overrides that made it.
  CHECK(read_file(point + "/overrides.yaml") == overrides_before);
  CHECK_THAT(overrides_before, Catch::Contains("learner.params.learning_rate=0.05"));
  CHECK(colearn_cli(p.tmp, {"run", "--manifest", dir.string(), "--index", "2"}).exit_code == 2);
  CHECK(colearn_cli(p.tmp, {"run", "--manifest", dir.string()}).exit_code == 2);
}

TEST_CASE("colearn keys lists every section, control's included, each structured key with its shape",
          "[cli][keys]") {
  const colearn::test::CliRun text = colearn::test::run_colearn({"keys"});
  REQUIRE(text.exit_code == 0);
  CHECK_THAT(text.out, !Catch::Contains("read by hand"));
  for (const char* section : {"(top level):", "schedule:", "schedule.phases[i]:", "evaluation:", "output:", "sweep:",
                              "launcher:", "control:", "control.collect:", "control.track:", "control.measures:"})
    CHECK_THAT(text.out, Catch::Contains(std::string("\n") + section) || Catch::StartsWith(section));
  CHECK_THAT(text.out, Catch::Contains("    learner: {plugin: NAME, params: {...}}; the learner plugin"));
  CHECK_THAT(text.out, Catch::Contains("    plant: {plugin: NAME, params: {...}}; the plant plugin (required)"));
  CHECK_THAT(text.out, Catch::Contains("    phases: list of {phase: NAME, epochs: N} (section schedule.phases[i])"));
  CHECK_THAT(text.out, Catch::Contains("    learning_signal: string = \"commanded\", one of commanded|measured"));
  CHECK_THAT(text.out, Catch::Contains("    duration: real = 60 [s], in (0, inf); collection time"));

  const colearn::test::CliRun json = colearn::test::run_colearn({"keys", "--json"});
  REQUIRE(json.exit_code == 0);
  const nlohmann::json listing = nlohmann::json::parse(json.out);
  bool control_track = false;
  for (const auto& section : listing) {
    for (const auto& key : section.at("structured")) CHECK(!key.at("shape").get<std::string>().empty());
    if (section.at("section") == "control.track") {
      control_track = true;
      CHECK(section.at("keys").size() == 3);
    }
  }
  CHECK(control_track);
}

TEST_CASE("a sweep draws its declared figures from its points, and still resumes when they change", "[cli][figures]") {
  const std::string sweep_text = "sweep:\n  grid: {learner.params.learning_rate: [0.1, 0.5]}\n  seeds: [1, 2]\n";
  Project p(sweep_text + "figures:\n  - {name: accuracy, measures: [test_acc_output]}\n");
  const Result run = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--quiet"});
  INFO(run.err);
  REQUIRE(run.exit_code == 0);
  const fs::path sweep = run.last_line();
  // The bars are sweep.csv's means and stds, one category per learning rate.
  const std::string numbers = colearn::test::slurp(sweep / "figures" / "accuracy.csv");
  const std::string table = colearn::test::slurp(sweep / "sweep.csv");
  CHECK_THAT(numbers, Catch::StartsWith("category,test_acc_output,test_acc_output error\n0.1,"));
  CHECK_THAT(numbers, Catch::Contains("\n0.5,"));
  std::istringstream rows(numbers);
  std::string header, first;
  std::getline(rows, header);
  std::getline(rows, first);
  const std::string mean = first.substr(4, first.find(',', 4) - 4);
  CHECK_THAT(table, Catch::Contains("," + mean + ","));  // test_acc_output_mean of cell 1
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    CHECK(fs::file_size(sweep / "figures" / "accuracy.png") > 1000);
    CHECK_THAT(colearn::test::slurp(sweep / "report.html"), Catch::Contains("figures/accuracy.png"));
  }
  // Figures never change the numbers: the sweep's config hash leaves them out, so a study
  // whose figures were edited resumes, and draws them as they are now.
  p.write("exp.yaml", sweep_text + "figures:\n  - {name: accuracy_again, measures: [test_acc_output], log_y: true}\n");
  const Result resumed = colearn_cli(p.tmp, {"sweep", "resume", sweep.string(), "--quiet"});
  INFO(resumed.err);
  CHECK(resumed.exit_code == 0);
  CHECK(fs::exists(sweep / "figures" / "accuracy_again.csv"));
  // A figure no point can draw is said in sweep.log, and the sweep is not failed by it.
  p.write("exp.yaml", sweep_text + "figures:\n  - {name: typo, measures: [test_acc_outptu]}\n");
  const Result typo = colearn_cli(p.tmp, {"sweep", "resume", sweep.string(), "--quiet"});
  CHECK(typo.exit_code == 0);
  CHECK_THAT(colearn::test::slurp(sweep / "sweep.log"),
             Catch::Contains("figure 'typo': no run of it has the measure 'test_acc_outptu'; did you mean 'test_acc_output'?"));
}

TEST_CASE("a Slurm batch script runs the colearn of this host's bin folder", "[cli][slurm]") {
  // Not /proc/self/exe: from the Python module that is python3 (the module names its bin folder).
  Project p("sweep: {seeds: [1, 2]}\n");
  const Result dry = colearn_cli(p.tmp, {"run", p.experiment, "--out", p.runs, "--launcher", "slurm", "--dry-run"});
  INFO(dry.err);
  REQUIRE(dry.exit_code == 0);
  const fs::path colearn = fs::path(colearn::test::colearn_binary());
  CHECK_THAT(dry.out, Catch::Contains("colearn=" + fs::absolute(colearn).lexically_normal().string() + "\n"));
}
