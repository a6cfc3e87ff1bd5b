# A task that does not exist.
# refused with: task: expected supervised or control
name: unknown_task
seed: 1
task: supervize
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
