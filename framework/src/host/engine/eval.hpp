// `colearn eval RUN_FOLDER [KEY=VALUE ...]`: a finished run's trained model (its
// model.ckpt, run/state/model_file.hpp) evaluated again on a dataset, by the same code the
// run evaluated it with (run/training/evaluation.hpp), so that on the run's own data the
// numbers are the run's finals bit for bit. The run's resolved config (as model.ckpt keeps
// it, paths absolute) with the overrides applied says the dataset, the learner, limits
// and evaluation.train_metrics; GROUP=OPTION picks another option of the experiment's
// config groups (dataset=fashion_mnist). Results go into RUN_FOLDER/eval/<stamp>/:
// config.yaml, metrics.csv (one row) and summary.json, each written atomically.
#pragma once

#include <string>
#include <vector>

namespace colearn::host::run {

/// The `colearn eval` command: prints each metric as NAME=VALUE (shortest round-trip
/// form), then the eval folder as the last line. Returns 0; throws colearn::Error (exit
/// 2) for a folder without a model, a bad override, or a dataset the model does not fit.
int eval_run(const std::string& run_folder, const std::vector<std::string>& overrides);

}  // namespace colearn::host::run
