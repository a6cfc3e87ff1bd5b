# A misspelt key of the launcher: section, in a sweep with the Slurm launcher.
# refused with: launcher: unknown key 'partiton'; did you mean 'partition'?
name: launcher_unknown_key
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
sweep: {seeds: [1, 2]}
launcher:
  name: slurm
  partiton: short
