// A study's declared figures (`figures:`, host/config/figure_settings.hpp) drawn from its
// runs: the points of a sweep when it ends, or the one run of a single experiment. Into
// figures/ of the sweep or run folder: NAME.png, NAME.svg and NAME.csv (what was drawn).
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "host/config/figure_settings.hpp"

namespace colearn::host::run {

/// One value of a sweep axis as a figure sees it: how a category or legend shows it, and
/// every text `select` may name it by (the value as written, its sweep.labels name).
struct AxisValue {
  std::string shown;
  std::vector<std::string> names;
};

/// One run of the study: where its tables are, its axis values, and its finals.
struct StudyRun {
  std::string folder;  // absolute
  std::vector<std::pair<std::string, AxisValue>> values;  // grid keys in order, then "seed"
  std::size_t cell = 0;   // the grid cell (the same for every seed of it)
  bool completed = false;
  std::map<std::string, double> finals;
};

/// Draws every figure of `figures` from `runs` into `<folder>/figures/`. A figure that
/// cannot be drawn never fails the study: the returned problems, one per figure, say why.
std::vector<std::string> draw_study_figures(const std::vector<config::FigureSpec>& figures,
                                            const std::vector<StudyRun>& runs, const std::string& folder);

}  // namespace colearn::host::run
