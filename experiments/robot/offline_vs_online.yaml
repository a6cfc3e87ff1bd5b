# The paper's UR5e tracking study (section "Online Jacobian matrix approximation task on
# UR5E", SPEC.md 6): collect data around the circle C1 with the true Jacobian, train the
# collaborative net (3-12-24-24, sigmoid hidden, identity heads, 3x3 Jacobian heads) with
# 25 pretraining epochs then fine-tuning (L = 0.05 I), then track C1 with the frozen
# offline weights and with online updates (eq. 47). Results: docs/robot.md.
#   build/bin/colearn run experiments/robot/offline_vs_online.yaml
name: robot_offline_vs_online
description: UR5e C1 tracking, frozen offline weights vs online learning, sigmoid hidden layers
task: control
seed: 1
plant:
  plugin: ur5e
  params:
    active_joints: [0, 1, 2]
    hold: [0.0, -1.2, 1.5, -1.8708, -1.5708, 0.0]
    sample_period: 0.01
learner:
  plugin: collaborative
  params:
    hidden: [12, 24, 24]
    hidden_activation: sigmoid
    output_activation: identity
    collab_activation: identity
    precision: double
    pretrain: {l0: 0.05}
    finetune: {l0: 0.05}
    online: {l0: 0.05, delay_steps: auto, delay_aware: false}  # the paper's gain rule online (docs/delay-aware-gain.md)
schedule:
  shuffle: true
  phases:
    - {phase: pretrain, epochs: 25}
    - {phase: finetune, epochs: 25}
evaluation:
  train_metrics: true
  every_epochs: 5
control:
  trajectory:  # the circle C1 (plugins/trajectory/circle)
    plugin: circle
    params:
      centre_from_q: [0.0, -1.2, 1.5]
      radius: 0.1
      period: 10.0
      plane: xz
  controller:  # eq. 44 with the damped pseudo-inverse (plugins/controller/resolved_rate)
    plugin: resolved_rate
    params:
      feedback_gain: 2.0
      damping: 0.01
  collect:
    duration: 60.0
    perturbation: 0.1
    perturbation_time_constant: 0.3
    test_fraction: 0.2
  track:
    duration: 30.0
    modes: [frozen, online]
    learning_signal: commanded
  measures:
    cutoff_hz: 5.0
    skip: 0.0
# The paper's two tracking-error panels (its offline and online C1 figures), drawn into the
# run folder's figures/ (docs/figures.md); a sweep built on this file draws it per point.
figures:
  - name: tracking_error_panels
    kind: trace
    title: "C1 tracking error ||x - x_d||: offline weights (frozen) and online learning (eq. 47)"
    panels:
      - {table: tracking_frozen.csv, column: error_norm, title: "offline: frozen weights", y_label: "error (mm)", scale: 1000}
      - {table: tracking_online.csv, column: error_norm, title: "online learning", y_label: "error (mm)", scale: 1000}
