# Online tracking with a learner that has no phase 'online'.
# refused with: has no phase 'online'
name: control_online_phase
task: control
seed: 3
plant:
  plugin: ur5e
  params: {hold: [0.0, -1.2, 1.5, -1.8708, -1.5708, 0.0]}
learner:
  plugin: sgd
  params:
    hidden: [4]
schedule:
  phases:
    - {phase: train, epochs: 1}
output: {plots: false}
control:
  trajectory: {plugin: circle, params: {centre_from_q: [0.0, -1.2, 1.5], radius: 0.1, period: 10.0, plane: xz}}
  collect: {duration: 2.0, perturbation: 0.1}
  track: {duration: 2.0, modes: [frozen, online]}
