# A time limit sbatch would not take: refused before anything is written or submitted.
# refused with: launcher.time: expected a Slurm time limit (minutes, HH:MM:SS or D-HH:MM:SS), got '2h'
name: launcher_time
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
  time: 2h
