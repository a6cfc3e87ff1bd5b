# A learner parameter out of its range.
# refused with: learner.params.learning_rate: expected a number in (0, inf)
name: learner_param
seed: 1
dataset:
  plugin: idx
  params: {preset: mnist, limit_train: 60, limit_test: 20}
learner:
  plugin: sgd
  params: {hidden: [4], learning_rate: -1}
schedule:
  phases:
    - {phase: train, epochs: 1}
output: {plots: false}
