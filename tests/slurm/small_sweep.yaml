# A small chattering-like sweep for the Slurm launcher's test: 2 activations x 2 plant
# conditions x 2 seeds = 8 points of a few seconds each (the study's settings, shortened).
defaults:
  - ../../experiments/robot/offline_vs_online
name: slurm_small
schedule:
  phases:
    - {phase: pretrain, epochs: 4}
    - {phase: finetune, epochs: 2}
evaluation: {train_metrics: false, every_epochs: 6}
output: {plots: false}
plant:
  params: {latency_steps: 0}
control:
  collect: {duration: 8.0}
  track: {duration: 4.0}
sweep:
  grid:
    learner.params.hidden_activation: [sigmoid, leaky_relu]
    plant.params.latency_steps: [0, 1]
  seeds: [1, 2]
