#include "host/config/host_sections.hpp"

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
                         "where datasets find their files (relative: to this file); default $COLEARN_DATA_DIR, "
                         "else <source>/data"),
       ParamSpec::string_list("plugin_path", {}, "folders searched for plugins before the default path"),
       ParamSpec::string("init_from", "",
                         "start the learner from a finished run's trained model: its run folder (its model.ckpt) "
                         "or a model.ckpt file (relative: to this file); \"\": the seeded initialisation")},
      {"defaults", "dataset", "learner", "schedule", "evaluation", "output", "sweep"}};
  return section;
}

const HostSection& schedule_schema() {
  static const HostSection section{
      "schedule",
      "the training phases and how samples are drawn",
      {ParamSpec::boolean("shuffle", true, "a seeded Fisher-Yates shuffle of the training order every epoch"),
       ParamSpec::integer("limit_train", 0, "use only the first N training samples (0: all)").min(0),
       ParamSpec::integer("limit_test", 0, "use only the first N test samples (0: all)").min(0)},
      {"phases"}};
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
      {"grid", "labels"}};
  return section;
}

std::vector<const HostSection*> host_sections() {
  return {&top_schema(), &schedule_schema(), &phase_schema(), &evaluation_schema(), &output_schema(),
          &sweep_schema()};
}

}  // namespace colearn::host::config
