# A plugin that is not installed.
# refused with: no learner plugin 'sgdd'
name: unknown_plugin
seed: 1
dataset:
  plugin: idx
  params: {preset: mnist, limit_train: 60, limit_test: 20}
learner:
  plugin: sgdd
  params: {hidden: [4]}
schedule:
  phases:
    - {phase: train, epochs: 1}
output: {plots: false}
