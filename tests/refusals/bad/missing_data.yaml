# A data folder that does not exist: found by validate, which opens the dataset.
# refused with: dataset: idx:
name: missing_data
seed: 1
dataset:
  plugin: idx
  params: {preset: mnist, dir: no-such-folder, limit_train: 60, limit_test: 20}
learner:
  plugin: sgd
  params: {hidden: [4]}
schedule:
  phases:
    - {phase: train, epochs: 1}
output: {plots: false}
