# A schedule phase the learner does not have.
# refused with: schedule phase 'pretrain' is not a phase of this learner
name: schedule_phase
seed: 1
dataset:
  plugin: idx
  params: {preset: mnist, limit_train: 60, limit_test: 20}
learner:
  plugin: sgd
  params: {hidden: [4]}
schedule:
  phases:
    - {phase: pretrain, epochs: 1}
output: {plots: false}
