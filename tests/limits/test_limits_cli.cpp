// `colearn validate` on the inputs of issue 11, as a user types them: each must end within
// seconds, in bounded memory, with exit code 2 and an error naming FILE:LINE:COL (or the
// command-line argument). Before the fixes these hung while growing past 1.5 GB, crashed
// with a stack overflow, reserved ~96 GB, or ended as "internal error" with exit 1.
#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "synthetic_idx.hpp"
#include "test_plugins.hpp"

extern char** environ;

namespace {

const std::string kColearn = std::string(COLEARN_TEST_BUILD_DIR) + "/bin/colearn";
const std::string kDefault = std::string(COLEARN_TEST_SOURCE_DIR) + "/experiments/default.yaml";
// Generous for a sanitizer build on a shared machine; a Release build needs well under 1 s.
constexpr double kMaxSeconds = 60.0;
constexpr long kMaxRssKiB = 1024 * 1024;

struct Outcome {
  int exit_code = -1;
  bool timed_out = false;
  double seconds = 0;
  long max_rss_kib = 0;
  std::string err;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs colearn with `args`; kills it after kMaxSeconds. Reports its peak memory.
Outcome run_colearn(const colearn::test::TempDir& tmp, const std::vector<std::string>& args) {
  const std::string err_file = tmp.file("stderr.txt");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> text{kColearn};
  text.insert(text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : text) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const auto start = std::chrono::steady_clock::now();
  const int rc = posix_spawn(&pid, kColearn.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  REQUIRE(rc == 0);
  Outcome outcome;
  int status = 0;
  rusage usage{};
  while (::wait4(pid, &status, WNOHANG, &usage) == 0) {
    outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (outcome.seconds > kMaxSeconds) {
      outcome.timed_out = true;
      ::kill(pid, SIGKILL);
      ::wait4(pid, &status, 0, &usage);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  outcome.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  outcome.max_rss_kib = usage.ru_maxrss;
  outcome.err = read_file(err_file);
  return outcome;
}

/// The run ended promptly with a configuration error whose text starts with `prefix`.
void check_refused(const Outcome& outcome, const std::string& prefix) {
  INFO("stderr: " << outcome.err.substr(0, 600));
  INFO("seconds: " << outcome.seconds << ", peak memory: " << outcome.max_rss_kib << " KiB");
  CHECK_FALSE(outcome.timed_out);
  CHECK(outcome.exit_code == 2);
  CHECK(outcome.max_rss_kib < kMaxRssKiB);
  CHECK_THAT(outcome.err, Catch::StartsWith("colearn: error: " + prefix));
  CHECK_THAT(outcome.err, !Catch::Contains("internal error"));
  CHECK(outcome.err.size() < 2000);  // long input is cut in messages
}

std::string repeated(const std::string& part, std::size_t n, const std::string& separator = "") {
  std::string out;
  for (std::size_t i = 0; i < n; ++i) out += (i ? separator : "") + part;
  return out;
}

}  // namespace

TEST_CASE("validate: a file holding a comma, or an empty list and a comma, ends with a syntax error", "[limits][cli]") {
  colearn::test::TempDir tmp;
  const std::string comma = tmp.write("comma.yaml", ",");
  check_refused(run_colearn(tmp, {"validate", comma}), comma + ":1:1: YAML syntax error: expected a value, got ','");
  const std::string list = tmp.write("list.yaml", "[],");
  check_refused(run_colearn(tmp, {"validate", list}), list + ":1:3: YAML syntax error: expected the end of the document");
}

TEST_CASE("validate: override values of a comma, or an empty list and a comma, end with a syntax error", "[limits][cli]") {
  colearn::test::TempDir tmp;
  check_refused(run_colearn(tmp, {"validate", kDefault, "description=,"}),
                "<command line>:1: in override 'description=,': YAML syntax error: expected a value");
  check_refused(run_colearn(tmp, {"validate", kDefault, "name=[],"}),
                "<command line>:1: in override 'name=[],': YAML syntax error: expected the end of the document");
}

TEST_CASE("validate: an override key of 50,000 dotted parts is refused, not a stack overflow", "[limits][cli]") {
  colearn::test::TempDir tmp;
  const Outcome outcome = run_colearn(tmp, {"validate", kDefault, repeated("a", 50000, ".") + "=1"});
  check_refused(outcome, "<command line>:1: override key 'a.a.a.a");
  CHECK_THAT(outcome.err, Catch::Contains("has 50000 dotted parts; at most 64"));
}

TEST_CASE("validate: YAML nested 100,000 deep is refused at the depth limit", "[limits][cli]") {
  colearn::test::TempDir tmp;
  const std::string deep = tmp.write("deep.yaml", "name: " + std::string(100000, '[') + "\n");
  check_refused(run_colearn(tmp, {"validate", deep}), deep + ":1:");
}

TEST_CASE("validate: a 1000 x 1000 x 1000 sweep is refused before anything is allocated", "[limits][cli]") {
  colearn::test::TempDir tmp;
  const std::string values = "[" + repeated("0.1", 1000, ", ") + "]";
  const std::string file =
      tmp.write("huge.yaml", read_file(kDefault) + "sweep:\n  grid:\n    learner.params.hidden_activation: " + values +
                                 "\n    description: " + values + "\n    name: " + values + "\n");
  const Outcome outcome = run_colearn(tmp, {"validate", file});
  check_refused(outcome, file + ":");
  CHECK_THAT(outcome.err, Catch::Contains("makes more than 10000 points"));
}

TEST_CASE("validate: a sweep at the point limit validates in seconds", "[limits][cli]") {
  colearn::test::TempDir tmp;
  // 100 x 100 = 10,000 points, but only 100 distinct learners to build: a point is checked
  // by parsing it, and a learner (or dataset) is built once per distinct section.
  colearn::test::write_synthetic_mnist(tmp.path() / "data" / "mnist", 60, 20);
  std::string rates, names;
  for (int i = 1; i <= 100; ++i) {
    rates += fmt::format("{}{}", i > 1 ? ", " : "", 0.001 * i);
    names += fmt::format("{}n{}", i > 1 ? ", " : "", i);
  }
  const std::string file = tmp.write(
      "grid.yaml", "name: grid\ndescription: d\ndata_dir: data\ndataset: {plugin: idx}\nlearner: {plugin: sgd, params: {hidden: [8], learning_rate: 0.1}}\n"
                   "schedule: {phases: [{phase: train, epochs: 1}]}\n"
                   "sweep:\n  grid:\n    learner.params.learning_rate: [" + rates + "]\n    description: [" + names + "]\n");
  const Outcome outcome = run_colearn(tmp, {"validate", file});
  INFO("stderr: " << outcome.err << " seconds: " << outcome.seconds);
  CHECK(outcome.exit_code == 0);
  CHECK_FALSE(outcome.timed_out);
  CHECK(outcome.max_rss_kib < kMaxRssKiB);
}

TEST_CASE("validate: names longer than the file system allows are located errors with exit 2", "[limits][cli]") {
  colearn::test::TempDir tmp;
  const std::string long_name(300, 'n');
  const std::string defaults = tmp.write("defaults.yaml", "defaults: [" + long_name + "]\nname: x\n");
  const Outcome e1 = run_colearn(tmp, {"validate", defaults});
  check_refused(e1, defaults + ":1:12: cannot use the file");
  CHECK_THAT(e1.err, Catch::Contains("File name too long"));
  const Outcome e2 = run_colearn(tmp, {"validate", kDefault, "dataset=" + long_name});
  check_refused(e2, "<command line>:1: cannot use the file");
  CHECK_THAT(e2.err, Catch::Contains("File name too long"));
}

// The memory a configuration would need (docs/limits.md): refused by the learner's own
// estimate (colearn::MemoryEstimate) before anything is built. Before, validate accepted
// hidden: [2000000000] and run ended in std::bad_alloc. The estimates are checked against
// this machine's memory; the sizes below are far from any machine's (or, for the run case,
// from the 24 GiB of the CI machine).
/// validate builds the dataset before the learner: small MNIST-format files for it.
struct SyntheticMnist {
  explicit SyntheticMnist(const colearn::test::TempDir& tmp) {
    colearn::test::write_synthetic_mnist(tmp.path() / "data" / "mnist", 60, 20, 28);
    ::setenv("COLEARN_DATA_DIR", (tmp.path() / "data").c_str(), 1);
  }
  ~SyntheticMnist() { ::unsetenv("COLEARN_DATA_DIR"); }
};

TEST_CASE("validate: a learner larger than memory is refused by its estimate, naming the key", "[limits][cli][memory]") {
  colearn::test::TempDir tmp;
  const SyntheticMnist data(tmp);
  const Outcome collaborative = run_colearn(tmp, {"validate", kDefault, "learner.params.hidden=[2000000000]"});
  check_refused(collaborative, "<command line>:1: learner.params.hidden: the collaborative learner would need at least ");
  CHECK_THAT(collaborative.err, Catch::Contains("GiB of memory for the weights and buffers of 1 hidden layer (a lower bound") &&
                                    Catch::Contains("more than this machine has"));
  const std::string sgd = std::string(COLEARN_TEST_SOURCE_DIR) + "/experiments/mnist_sgd.yaml";
  const std::string file = tmp.write("big.yaml", "defaults: [" + sgd + "]\nlearner:\n  params:\n    hidden: [100000, 2000000000]\n");
  const Outcome from_file = run_colearn(tmp, {"validate", file});
  check_refused(from_file, file + ":4:13: learner.params.hidden: the sgd learner would need at least ");
  // The sum of layers that each fit is what counts.
  const Outcome layers = run_colearn(tmp, {"validate", sgd, "learner.params.hidden=[" + repeated("60000", 40, ",") + "]"});
  check_refused(layers, "<command line>:1: learner.params.hidden: the sgd learner would need at least ");
  // What fits is accepted.
  CHECK(run_colearn(tmp, {"validate", sgd, "learner.params.hidden=[1000, 1000]"}).exit_code == 0);
}

TEST_CASE("run: a learner too large for memory writes no run folder", "[limits][cli][memory]") {
  colearn::test::TempDir tmp;
  const SyntheticMnist data(tmp);
  const std::string out = tmp.file("runs");
  const Outcome outcome = run_colearn(tmp, {"run", kDefault, "learner.params.hidden=[2000000000]", "--out", out});
  check_refused(outcome, "<command line>:1: learner.params.hidden: ");
  CHECK_FALSE(std::filesystem::exists(out));
}

TEST_CASE("run: the estimate with the data's sizes is checked before setup allocates", "[limits][cli][memory]") {
  colearn::test::TempDir tmp;
  const SyntheticMnist data(tmp);
  // 100 million hidden units: about 2.6 GiB before the data's sizes are known, so validate
  // passes on any machine with more; with the 784 inputs of the 28 x 28 data about
  // 298 GiB, refused before setup() on any machine with less.
  const Outcome outcome = run_colearn(tmp, {"run", std::string(COLEARN_TEST_SOURCE_DIR) + "/experiments/mnist_sgd.yaml",
                                            "learner.params.hidden=[100000000]", "--out", tmp.file("runs"), "--quiet"});
  INFO("stderr: " << outcome.err);
  CHECK(outcome.exit_code == 2);
  CHECK(outcome.max_rss_kib < kMaxRssKiB);
  CHECK_THAT(outcome.err, Catch::Contains("learner.params.hidden: the sgd learner would need ") &&
                              Catch::Contains("with input 784 and output 10") && !Catch::Contains("at least") &&
                              !Catch::Contains("internal error"));
}
