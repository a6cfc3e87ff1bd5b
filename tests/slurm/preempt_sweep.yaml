# One control point whose offline training lasts several seconds, for the preemption test:
# Slurm's USR1 notice reaches it mid-training, it checkpoints and its array task requeues
# itself; the requeued task resumes the point to the numbers of an uninterrupted run.
defaults:
  - ../../experiments/robot/offline_vs_online
name: slurm_preempt
schedule:
  phases:
    - {phase: pretrain, epochs: 400}
    - {phase: finetune, epochs: 2}
evaluation: {train_metrics: false, every_epochs: 62}
output: {plots: false, checkpoint_seconds: 0.2}
control:
  collect: {duration: 20.0}
  track: {duration: 4.0}
sweep:
  seeds: [1]
