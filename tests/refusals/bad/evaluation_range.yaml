# evaluation.every_epochs below its range.
# refused with: evaluation.every_epochs
name: evaluation_range
seed: 1
dataset:
  plugin: idx
  params: {preset: mnist, limit_train: 60, limit_test: 20}
learner:
  plugin: sgd
  params: {hidden: [4]}
schedule:
  phases:
    - {phase: train, epochs: 1}
output: {plots: false}
evaluation: {every_epochs: 0}
