# A learner parameter out of its range at one sweep point only: the whole sweep is refused before any point runs.
# refused with: learner.params.learning_rate: expected a number in (0, inf)
name: sweep_point
seed: 1
dataset:
  plugin: idx
  params: {preset: mnist, limit_train: 60, limit_test: 20}
learner:
  plugin: sgd
  params: {hidden: [4], learning_rate: 0.1}
schedule:
  phases:
    - {phase: train, epochs: 1}
output: {plots: false}
sweep:
  grid:
    learner.params.learning_rate: [0.1, -0.5]
