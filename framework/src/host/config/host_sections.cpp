#include "host/config/host_sections.hpp"

#include "host/config/limits.hpp"

namespace colearn::host::config {

const HostSection& top_schema() {
  static const HostSection section{
      "",
      "the experiment file's top level",
      {ParamSpec::string("name", "", "the run's name (folder names, tables); default: the file's stem"),
       ParamSpec::string("description", "", "free text"),
       ParamSpec::integer("seed", 1, "seeds the learner, the shuffle and the task's noise streams").min(0),
       ParamSpec::string("task", "supervised", "what kind of study: a task of host/tasks/"),
       ParamSpec::string("data_dir", "",
                         "where datasets find their files (an existing folder); default $COLEARN_DATA_DIR, else "
                         "<source>/data")
           .as_path(),
       ParamSpec::string_list("plugin_path", {}, "existing folders searched for plugins before the default path")
           .as_path(),
       ParamSpec::string("init_from", "",
                         "start the learner from a finished run's trained model: its run folder (its model.ckpt) "
                         "or a model.ckpt file; \"\": the seeded initialisation")
           .as_path()},
      {{"defaults", "list of files and {group: option}",
        "composition: files and config groups merged under this file's keys (config.yaml holds the result)"},
       {"dataset", kPluginSectionShape, "the dataset plugin and its parameters (colearn plugins lists them)",
        PluginKind::Dataset},
       {"learner", kPluginSectionShape, "the learner plugin and its parameters", PluginKind::Learner},
       {"schedule", "section schedule", "the training phases", std::nullopt, "", "schedule"},
       {"evaluation", "section evaluation", "when the learner is evaluated", std::nullopt, "", "evaluation"},
       {"output", "section output", "where run folders go", std::nullopt, "", "output"},
       {"sweep", "section sweep", "a grid of runs"},
       {"launcher", "section launcher", "where a sweep's points run"},
       {"figures", "list of {name, kind, ...} (section figures[i])",
        "figures drawn across the runs of the study when it ends (docs/figures.md)", std::nullopt, "", "figures[i]",
        true}}};
  return section;
}

const HostSection& schedule_schema() {
  static const HostSection section{
      "schedule",
      "the training phases and how samples are drawn",
      {ParamSpec::boolean("shuffle", true, "a seeded Fisher-Yates shuffle of the training order every epoch"),
       ParamSpec::integer("limit_train", 0, "use only the first N training samples (0: all)").min(0),
       ParamSpec::integer("limit_test", 0, "use only the first N test samples (0: all)").min(0)},
      {{"phases", "list of {phase: NAME, epochs: N} (section schedule.phases[i])",
        "the phases in order; required by tasks that train on a dataset", std::nullopt, "", "schedule.phases[i]",
        true}}};
  return section;
}

const HostSection& phase_schema() {
  static const HostSection section{
      "schedule.phases[i]",
      "one training phase",
      {ParamSpec::string("phase", "", "a phase of the learner (its phases())"),
       ParamSpec::integer("epochs", 1, "epochs of this phase (0: skip it)").min(0)},
      {}};
  return section;
}

const HostSection& evaluation_schema() {
  static const HostSection section{
      "evaluation",
      "when the learner is evaluated",
      {ParamSpec::boolean("train_metrics", true, "evaluate on the training split too"),
       ParamSpec::integer("every_epochs", 1, "epochs between evaluations (the last epoch of a phase always is)")
           .min(1)},
      {}};
  return section;
}

const HostSection& output_schema() {
  static const HostSection section{
      "output",
      "where run folders go",
      {ParamSpec::string("dir", "runs", "parent of the run folders (relative: to the working directory)"),
       ParamSpec::boolean("plots", true, "gnuplot plots of the metrics tables"),
       ParamSpec::boolean("checkpoint", true,
                          "checkpoint.ckpt in the run folder, for colearn resume (false: none; a learner without "
                          "state has none either)"),
       ParamSpec::real("checkpoint_seconds", 60.0,
                       "seconds between checkpoints inside an epoch (0: only at epoch ends and when interrupted)")
           .min(0.0)},
      {}};
  return section;
}

const HostSection& sweep_schema() {
  static const HostSection section{
      "sweep",
      "a grid of runs",
      {ParamSpec::int_list("seeds", {}, "repeat every grid point with each of these seeds").min(0)},
      {{"grid", "map of dotted config key -> list of values", "the axes: every combination is a point"},
       {"labels", "map of grid key -> list of names", "names of an axis's values in folder names and tables"}}};
  return section;
}

const HostSection& launcher_schema() {
  // Where a sweep's points run, never what they compute: not part of any point's config nor
  // of the sweep's config hash (docs/cluster.md). The Slurm formats of time and memory and
  // the sbatch flags are checked further by read_launcher_settings.
  static const HostSection section{
      "launcher",
      "where a sweep's points run: this machine's thread pool or Slurm job arrays (docs/cluster.md)",
      {ParamSpec::string("name", "local", "local (the thread pool, -j N) or slurm; --launcher NAME wins")
           .one_of({"local", "slurm"}),
       ParamSpec::string("partition", "", "slurm: --partition; default: the cluster's default partition"),
       ParamSpec::string("time", "",
                         "slurm: --time per array task (minutes, HH:MM:SS or D-HH:MM:SS); default: the partition's"),
       ParamSpec::integer("cpus_per_point", 1, "slurm: --cpus-per-task (a point runs on one thread)")
           .min(1)
           .max(100000),
       ParamSpec::string("mem_per_point", "", "slurm: --mem, e.g. 500M or 2G; default: the cluster's"),
       ParamSpec::integer("parallel", 0, "slurm: array tasks running at once (--array=0-N%P); 0: no limit")
           .min(0)
           .max(static_cast<double>(limits::kMaxSweepPoints)),
       ParamSpec::integer("points_per_task", 1, "slurm: points one array task runs one after the other")
           .min(1)
           .max(static_cast<double>(limits::kMaxSweepPoints)),
       ParamSpec::string_list("sbatch_flags", {}, "slurm: more #SBATCH options, as written (not --array)"),
       ParamSpec::string_list("setup", {}, "slurm: shell lines the batch script runs before the points"),
       ParamSpec::string("job_name", "", "slurm: --job-name; default: colearn-<experiment name>"),
       ParamSpec::string("colearn", "", "slurm: the colearn the nodes run; default: this executable"),
       ParamSpec::real("poll_seconds", 5.0, "slurm --wait: seconds between looks at the queue and the run folders")
           .min(0.1)
           .max(3600)
           .with_unit("s"),
       ParamSpec::integer("signal_seconds", 120,
                          "slurm: --signal=B:USR1@N and --requeue: N s before the time limit a point "
                          "checkpoints and its task is requeued to resume it; 0: neither")
           .min(0)
           .max(86400)
           .with_unit("s"),
       ParamSpec::integer("max_requeues", 3, "slurm: how often one array task requeues itself after a USR1 notice")
           .min(0)
           .max(1000)},
      {}};
  return section;
}

const HostSection& figure_schema() {
  static const HostSection section{
      "figures[i]",
      "one figure of the study, drawn into figures/ of the run or sweep folder (docs/figures.md)",
      {ParamSpec::string("name", "", "the file name: figures/NAME.png, .svg and .csv (the numbers drawn)"),
       ParamSpec::string("kind", "cells",
                         "cells: final measures per sweep cell, mean and std over the seeds; trace: time series "
                         "of chosen runs")
           .one_of({"cells", "trace"}),
       ParamSpec::string("title", "", "the figure's title; default: its name"),
       ParamSpec::string("x_label", "", "cells: under the categories; trace: default 't (s)'"),
       ParamSpec::string("y_label", "", "cells: the measures' axis, with its unit"),
       ParamSpec::boolean("log_y", false, "cells: a logarithmic y axis"),
       ParamSpec::real_list("lines", {}, "horizontal reference lines at these y (a target)"),
       ParamSpec::string_list("measures", {}, "cells: final measures (summary.json's final), one bar each"),
       ParamSpec::real("scale", 1.0, "cells: the measures times this (m -> mm: 1000)"),
       ParamSpec::string("x", "t", "trace: the x column of the panels' tables")},
      {{"panels", "list of {table, column, ...} (section figures[i].panels[j])",
        "trace: one panel per table column, one curve per chosen run", std::nullopt, "", "figures[i].panels[j]", true},
       {"select", "map of grid key (or seed) -> value or label",
        "which cells (cells) or runs (trace) are drawn: those with these axis values"}}};
  return section;
}

const HostSection& figure_panel_schema() {
  static const HostSection section{
      "figures[i].panels[j]",
      "one panel of a trace figure",
      {ParamSpec::string("table", "", "a CSV table of the run folder, e.g. tracking_online.csv"),
       ParamSpec::string("column", "", "its column, by name, e.g. error_norm"),
       ParamSpec::string("title", "", "the panel's title; default: TABLE: COLUMN"),
       ParamSpec::string("y_label", "", "the panel's y axis, with its unit"),
       ParamSpec::real("scale", 1.0, "the column's values times this (m -> mm: 1000)"),
       ParamSpec::boolean("log_y", false, "a logarithmic y axis")},
      {}};
  return section;
}

std::vector<std::string> HostSection::structured_names() const {
  std::vector<std::string> names;
  for (const StructuredKey& key : structured) names.push_back(key.name);
  return names;
}

std::vector<const HostSection*> host_sections() {
  return {&top_schema(), &schedule_schema(), &phase_schema(), &evaluation_schema(), &output_schema(),
          &sweep_schema(), &launcher_schema(), &figure_schema(), &figure_panel_schema()};
}

}  // namespace colearn::host::config
