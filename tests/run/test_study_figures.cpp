// A study's declared figures (issue 22 item 2, docs/figures.md): which runs and rows each
// figure draws, the numbers it plots (its CSV beside the images), and what it says when it
// cannot be drawn.
#include <catch2/catch.hpp>

#include <filesystem>
#include <regex>

#include <fmt/format.h>

#include "host/base/csv_table.hpp"
#include "host/run/plots/plots.hpp"
#include "host/run/plots/study_figures.hpp"
#include "cli_process.hpp"
#include "test_plugins.hpp"

namespace fs = std::filesystem;
using Catch::Contains;
using colearn::host::config::FigurePanel;
using colearn::host::config::FigureSpec;
using colearn::host::run::AxisValue;
using colearn::host::run::StudyRun;

namespace {

/// A run of cell `cell` (activation x condition) with seed `seed` and one final.
StudyRun study_run(const std::string& folder, std::size_t cell, const std::string& activation,
                   const std::string& condition, int seed, double share, bool completed = true) {
  StudyRun run;
  run.folder = folder;
  run.cell = cell;
  run.completed = completed;
  run.values = {{"learner.params.hidden_activation", AxisValue{activation, {activation}}},
                {"plant.params", AxisValue{condition, {"{latency_steps: 1}", condition}}},
                {"seed", AxisValue{std::to_string(seed), {std::to_string(seed)}}}};
  run.finals = {{"online_chatter_hf", share}, {"online_rms_error", 0.001 * seed}};
  return run;
}

/// The rows of a CSV file, header first.
std::vector<std::vector<std::string>> csv_rows(const std::string& path) {
  colearn::host::base::CsvReader reader(path, {1u << 20, 1u << 16}, "figure data");
  std::vector<std::vector<std::string>> rows;
  for (std::vector<std::string> row; reader.next(row);) rows.push_back(row);
  return rows;
}

std::string tracking_table(double scale) {
  std::string text = "t,error_norm,q_dot_cmd0\n";
  for (int i = 0; i < 5; ++i) text += fmt::format("{},{},{}\n", 0.01 * i, scale * i, -scale * i);
  return text;
}

}  // namespace

TEST_CASE("study figures: a cells figure draws each selected cell's mean and sample std over its completed seeds",
          "[figures][study]") {
  colearn::test::TempDir tmp;
  std::vector<StudyRun> runs;
  // Cell 0 sigmoid/ideal, 1 sigmoid/latency1, 2 leaky_relu/ideal, 3 leaky_relu/latency1; 3 seeds each.
  const double share[4][3] = {{1e-6, 2e-6, 3e-6}, {1e-5, 3e-5, 5e-5}, {0.2, 0.4, 0.6}, {0.5, 0.7, 0.9}};
  for (std::size_t cell = 0; cell < 4; ++cell)
    for (int seed = 1; seed <= 3; ++seed)
      runs.push_back(study_run(tmp.file(fmt::format("p{}-{}", cell, seed)), cell, cell < 2 ? "sigmoid" : "leaky_relu",
                               cell % 2 ? "latency1" : "ideal", seed, share[cell][seed - 1],
                               /*completed=*/!(cell == 3 && seed == 3)));  // one failed point: not averaged
  FigureSpec figure;
  figure.name = "share";
  figure.kind = "cells";
  figure.measures = {"online_chatter_hf"};
  figure.log_y = true;
  figure.lines = {1e-3};
  figure.select = {{"plant.params", {"latency1"}}};
  const std::vector<std::string> problems = colearn::host::run::draw_study_figures({figure}, runs, tmp.path().string());
  if (!colearn::host::run::gnuplot_available()) {
    CHECK(problems.size() == 1);  // the numbers are written all the same
  } else {
    CHECK(problems.empty());
    CHECK(fs::file_size(tmp.file("figures/share.png")) > 1000);
    CHECK(fs::file_size(tmp.file("figures/share.svg")) > 1000);
  }
  const auto rows = csv_rows(tmp.file("figures/share.csv"));
  REQUIRE(rows.size() == 3);  // the header, then the two latency1 cells in sweep order
  CHECK(rows[0] == std::vector<std::string>{"category", "online_chatter_hf", "online_chatter_hf error"});
  // The categories name what differs among the chosen cells (the activation), not the
  // selected condition nor the seed.
  CHECK(rows[1][0] == "sigmoid");
  CHECK(std::stod(rows[1][1]) == Approx(3e-5));
  CHECK(std::stod(rows[1][2]) == Approx(2e-5));  // sample std of 1e-5, 3e-5, 5e-5
  CHECK(rows[2][0] == "leaky_relu");
  CHECK(std::stod(rows[2][1]) == Approx(0.6));   // the failed seed's 0.9 is left out
  CHECK(std::stod(rows[2][2]) == Approx(0.1414213562));
}

TEST_CASE("study figures: a trace draws the selected runs' tables, one curve each, and names them", "[figures][study]") {
  colearn::test::TempDir tmp;
  std::vector<StudyRun> runs;
  for (std::size_t cell = 0; cell < 2; ++cell)
    for (int seed = 1; seed <= 2; ++seed) {
      const std::string folder = tmp.file(fmt::format("p{}-{}", cell, seed));
      tmp.write(fmt::format("p{}-{}/tracking_online.csv", cell, seed), tracking_table(cell + seed));
      runs.push_back(study_run(folder, cell, cell ? "leaky_relu" : "sigmoid", "ideal", seed, 0.1));
    }
  FigureSpec figure;
  figure.name = "paper";
  figure.kind = "trace";
  figure.x = "t";
  figure.select = {{"seed", {"2"}}};
  figure.panels = {FigurePanel{"tracking_online.csv", "q_dot_cmd0", "q_dot_cmd", "rad/s", 1.0, false},
                   FigurePanel{"tracking_online.csv", "error_norm", "error", "mm", 1000.0, false}};
  const std::vector<std::string> problems = colearn::host::run::draw_study_figures({figure}, runs, tmp.path().string());
  if (colearn::host::run::gnuplot_available()) {
    CHECK(problems.empty());
    const std::string svg = colearn::test::slurp(tmp.file("figures/paper.svg"));
    CHECK_THAT(svg, Contains("sigmoid") && Contains("leaky_relu") && Contains("q_dot_cmd") && Contains("error"));
  }
  const auto rows = csv_rows(tmp.file("figures/paper.csv"));
  REQUIRE(rows.size() == 5);  // header, 2 panels x 2 runs (seed 2 of each cell)
  CHECK(rows[0] == std::vector<std::string>{"panel", "curve", "file", "x", "column", "scale"});
  CHECK(rows[1] == std::vector<std::string>{"q_dot_cmd", "sigmoid", "../p0-2/tracking_online.csv", "t", "q_dot_cmd0", "1"});
  CHECK(rows[2] == std::vector<std::string>{"q_dot_cmd", "leaky_relu", "../p1-2/tracking_online.csv", "t", "q_dot_cmd0", "1"});
  CHECK(rows[4] == std::vector<std::string>{"error", "leaky_relu", "../p1-2/tracking_online.csv", "t", "error_norm", "1000"});
}

TEST_CASE("study figures: what cannot be drawn is said, figure by figure, and the others are drawn", "[figures][study]") {
  colearn::test::TempDir tmp;
  std::vector<StudyRun> runs{study_run(tmp.file("p0"), 0, "sigmoid", "ideal", 1, 0.1)};
  FigureSpec typo;
  typo.name = "typo";
  typo.kind = "cells";
  typo.measures = {"online_chatter_fh"};
  FigureSpec no_table;
  no_table.name = "no_table";
  no_table.kind = "trace";
  no_table.panels = {FigurePanel{"tracking_online.csv", "error_norm", "error", "mm", 1.0, false}};
  FigureSpec none;
  none.name = "none";
  none.kind = "cells";
  none.measures = {"online_chatter_hf"};
  none.select = {{"learner.params.hidden_activation", {"tanh"}}};
  FigureSpec fine = typo;
  fine.name = "fine";
  fine.measures = {"online_rms_error"};
  const std::vector<std::string> problems =
      colearn::host::run::draw_study_figures({typo, no_table, none, fine}, runs, tmp.path().string());
  REQUIRE(problems.size() >= 3);
  CHECK_THAT(problems[0], Contains("figure 'typo': no run of it has the measure 'online_chatter_fh'; did you mean "
                                   "'online_chatter_hf'?"));
  CHECK_THAT(problems[1], Contains("figure 'no_table': none of the 1 run(s) it selects wrote tracking_online.csv"));
  CHECK_THAT(problems[2], Contains("figure 'none': no run has the values it selects"));
  CHECK(fs::exists(tmp.file("figures/fine.csv")));
}
