// Pinned numbers of small versions of the README's studies (tests/regression/README.md):
// the repository's experiment files, run through the real CLI, must write the same numbers
// as golden/<case>.json, bit for bit. COLEARN_UPDATE_GOLDEN=1 rewrites the golden files.
#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_process.hpp"
#include "synthetic_idx.hpp"
#include "test_plugins.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kGoldenDir = fs::path(COLEARN_TEST_SOURCE_DIR) / "tests" / "regression" / "golden";

/// Timing columns are the only ones allowed to differ between two runs.
const std::set<std::string> kTimingColumns{"epoch_seconds", "samples_per_s"};

bool update_mode() {
  const char* env = std::getenv("COLEARN_UPDATE_GOLDEN");
  return env && std::string(env) == "1";
}

std::vector<std::string> split_line(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

/// Columns of a CSV (header row, then values as written), timing columns left out.
std::vector<std::pair<std::string, std::vector<std::string>>> read_columns(const fs::path& csv) {
  std::istringstream lines(colearn::test::slurp(csv));
  std::string line;
  std::vector<std::pair<std::string, std::vector<std::string>>> columns;
  if (!std::getline(lines, line)) return columns;
  for (const std::string& name : split_line(line)) columns.push_back({name, {}});
  while (std::getline(lines, line)) {
    const std::vector<std::string> cells = split_line(line);
    for (std::size_t c = 0; c < columns.size(); ++c) columns[c].second.push_back(c < cells.size() ? cells[c] : "");
  }
  std::vector<std::pair<std::string, std::vector<std::string>>> kept;
  for (auto& column : columns)
    if (!kTimingColumns.count(column.first)) kept.push_back(std::move(column));
  return kept;
}

std::string fnv1a(const std::vector<std::string>& cells) {
  std::uint64_t h = 1469598103934665603ull;
  for (const std::string& cell : cells) {
    for (unsigned char ch : cell) h = (h ^ ch) * 1099511628211ull;
    h = (h ^ '\n') * 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

/// A small table: every value. A long one (a log, a tracking record): a digest per column.
json capture_csv(const fs::path& csv, bool digest) {
  json out = json::object();
  for (const auto& [name, cells] : read_columns(csv)) {
    if (digest)
      out[name] = {{"rows", cells.size()},
                   {"fnv1a", fnv1a(cells)},
                   {"first", cells.empty() ? "" : cells.front()},
                   {"last", cells.empty() ? "" : cells.back()}};
    else
      out[name] = cells;
  }
  return out;
}

struct Case {
  std::string name;
  std::vector<std::string> tables;   // compared value by value
  std::vector<std::string> records;  // compared by per-column digest
};

json capture_run(const fs::path& run, const Case& c) {
  json out;
  for (const std::string& t : c.tables) out["files"][t] = capture_csv(run / t, false);
  for (const std::string& t : c.records) out["files"][t] = capture_csv(run / t, true);
  const json summary = json::parse(colearn::test::slurp(run / "summary.json"));
  REQUIRE(summary.at("status") == "completed");
  for (const char* section : {"final", "best", "convergence"}) out["summary"][section] = summary.at(section);
  return out;
}

/// Every value of `golden` must be in `actual`, equal; `actual` may hold more.
void compare(const json& golden, const json& actual, const std::string& path, std::vector<std::string>& differences) {
  if (golden.is_object()) {
    if (!actual.is_object()) {
      differences.push_back(fmt::format("{}: expected an object, got {}", path, actual.dump()));
      return;
    }
    for (auto it = golden.begin(); it != golden.end(); ++it) {
      const std::string where = path.empty() ? it.key() : path + "/" + it.key();
      if (!actual.contains(it.key())) differences.push_back(fmt::format("{}: missing", where));
      else compare(it.value(), actual.at(it.key()), where, differences);
    }
    return;
  }
  if (golden.is_array() && actual.is_array() && golden.size() == actual.size()) {
    for (std::size_t i = 0; i < golden.size(); ++i)
      compare(golden[i], actual[i], fmt::format("{}[{}]", path, i), differences);
    return;
  }
  if (golden != actual) differences.push_back(fmt::format("{}: pinned {}, got {}", path, golden.dump(), actual.dump()));
}

void check_against_golden(const Case& c, const json& actual) {
  const fs::path file = kGoldenDir / (c.name + ".json");
  if (update_mode()) {
    fs::create_directories(kGoldenDir);
    std::ofstream(file) << actual.dump(1) << "\n";
    WARN("rewrote " << file.string());
    return;
  }
  INFO("golden file " << file.string() << " (COLEARN_UPDATE_GOLDEN=1 rewrites it; tests/regression/README.md)");
  REQUIRE(fs::exists(file));
  const json golden = json::parse(colearn::test::slurp(file));
  std::vector<std::string> differences;
  compare(golden, actual, "", differences);
  std::string shown;
  for (std::size_t i = 0; i < differences.size() && i < 20; ++i) shown += differences[i] + "\n";
  INFO(differences.size() << " difference(s):\n" << shown);
  CHECK(differences.empty());
}

/// A copy of the repository's experiments/ and synthetic MNIST in a temporary folder.
struct Workspace {
  colearn::test::TempDir tmp;
  fs::path experiments = tmp.path() / "experiments";
  fs::path data = tmp.path() / "data";
  fs::path runs = tmp.path() / "runs";

  Workspace() {
    fs::copy(fs::path(COLEARN_TEST_SOURCE_DIR) / "experiments", experiments, fs::copy_options::recursive);
    colearn::test::write_synthetic_mnist(data / "mnist", 600, 200);
  }

  /// Runs `colearn run FILE args...` and returns the folder it printed last.
  fs::path run(const std::string& file, std::vector<std::string> args) const {
    args.insert(args.begin(), {"run", (experiments / file).string(), "--out", runs.string(), "--quiet"});
    const colearn::test::CliRun r =
        colearn::test::run_colearn(args, {tmp.path(), {{"COLEARN_DATA_DIR", data.string()}}});
    INFO("colearn " << fmt::format("{}", fmt::join(args, " ")) << "\nstderr:\n" << r.err);
    REQUIRE(r.exit_code == 0);
    return r.last_line();
  }
};

}  // namespace

TEST_CASE("the default run's numbers are pinned", "[regression]") {
  Workspace w;
  const fs::path run = w.run("default.yaml", {"schedule.phases=[{phase: pretrain, epochs: 2}, {phase: finetune, epochs: 2}]"});
  const Case c{"default", {"metrics.csv"}, {}};
  check_against_golden(c, capture_run(run, c));
}

TEST_CASE("mnist_sgd's numbers are pinned", "[regression]") {
  Workspace w;
  const fs::path run = w.run("mnist_sgd.yaml", {"schedule.phases=[{phase: train, epochs: 2}]"});
  const Case c{"mnist_sgd", {"metrics.csv"}, {}};
  check_against_golden(c, capture_run(run, c));
}

TEST_CASE("offline_vs_online's numbers are pinned", "[regression]") {
  Workspace w;
  const fs::path run =
      w.run("robot/offline_vs_online.yaml", {"control.collect.duration=5", "control.track.duration=4",
                                             "schedule.phases=[{phase: pretrain, epochs: 3}, {phase: finetune, epochs: 3}]"});
  const Case c{"offline_vs_online", {"offline_metrics.csv"}, {"robot_log.csv", "tracking_frozen.csv", "tracking_online.csv"}};
  check_against_golden(c, capture_run(run, c));
}

TEST_CASE("a chattering point's numbers are pinned", "[regression]") {
  Workspace w;
  // One point of the study's grid, through the sweep machinery, at reduced size.
  std::ofstream(w.experiments / "robot" / "pinned_point.yaml") << R"(defaults:
  - chattering
name: pinned_chattering_point
schedule:
  phases:
    - {phase: pretrain, epochs: 3}
    - {phase: finetune, epochs: 2}
control:
  collect: {duration: 4.0}
  track: {duration: 4.0}
sweep:
  grid:
    learner.params.hidden_activation: [leaky_relu]
    plant.params:
      - {hold: [0.0, -1.2, 1.5, -1.8708, -1.5708, 0.0], latency_steps: 1}
    control.track.learning_signal: [commanded]
    learner.params.online.delay_aware: [false]
  seeds: [2]
  labels: {plant.params: [latency1], learner.params.online.delay_aware: [paper_rule]}
figures: []  # the study's select values its other cells
)";
  const fs::path sweep = w.run("robot/pinned_point.yaml", {});
  std::vector<fs::path> points;
  for (const auto& entry : fs::directory_iterator(sweep))
    if (entry.is_directory() && fs::exists(entry.path() / "summary.json")) points.push_back(entry.path());
  REQUIRE(points.size() == 1);
  const Case c{"chattering_point", {"offline_metrics.csv"}, {"robot_log.csv", "tracking_frozen.csv", "tracking_online.csv"}};
  check_against_golden(c, capture_run(points.front(), c));
}
