# The chattering study (SPEC.md 6, paper Fig. "Reference input and tracking error"): does
# a Leaky ReLU net make the reference input q_dot_cmd chatter where sigmoid does not, and
# under which plant conditions, and does a gain rule that knows the loop's delay stop it?
# One sweep: hidden activation x plant condition x learning signal x gain rule (the
# paper's, delay-aware) x 5 seeds (240 runs), each: collect 40 s around C1, 25 pretraining
# + 15 fine-tuning epochs, 30 s of frozen then online tracking. Measures: docs/robot.md.
#   build/bin/colearn run experiments/robot/chattering.yaml -j 2 --quiet
# Its figures (below; docs/figures.md) go to the sweep folder's figures/.
defaults:
  - offline_vs_online
name: robot_chattering
description: chattering of q_dot_cmd and tracking error per activation, plant condition and learning signal
schedule:
  phases:
    - {phase: pretrain, epochs: 25}
    - {phase: finetune, epochs: 15}
evaluation: {train_metrics: false, every_epochs: 40}
output: {plots: false}
control:
  collect: {duration: 40.0}
  track: {duration: 30.0}
sweep:
  grid:
    learner.params.hidden_activation: [sigmoid, tanh, leaky_relu]
    plant.params:
      # ideal
      - {hold: [0.0, -1.2, 1.5, -1.8708, -1.5708, 0.0]}
      # commands take effect one period late
      - {hold: [0.0, -1.2, 1.5, -1.8708, -1.5708, 0.0], latency_steps: 1}
      # two periods late
      - {hold: [0.0, -1.2, 1.5, -1.8708, -1.5708, 0.0], latency_steps: 2}
      # encoder noise and a noisy task-space velocity (8 % of the circle's 0.063 m/s)
      - {hold: [0.0, -1.2, 1.5, -1.8708, -1.5708, 0.0], noise_q: 0.0001, noise_x_dot: 0.005}
    control.track.learning_signal: [commanded, measured]
    # the paper's gain rule, or one that knows the loop's delay (docs/delay-aware-gain.md)
    learner.params.online.delay_aware: [false, true]
  seeds: [1, 2, 3, 4, 5]
  labels:
    plant.params: [ideal, latency1, latency2, noise]
    learner.params.online.delay_aware: [paper_rule, delay_aware]
figures:
  # The paper's figure (reference input and tracking error), one seed of one plant condition:
  # Leaky ReLU against sigmoid, each under the paper's gain rule and the delay-aware one.
  - name: paper_figure
    kind: trace
    title: "online tracking of C1, commands one period late, seed 1"
    select:
      plant.params: latency1
      control.track.learning_signal: commanded
      learner.params.hidden_activation: [leaky_relu, sigmoid]
      seed: 1
    panels:
      - {table: tracking_online.csv, column: q_dot_cmd0, title: "q_dot_cmd, joint 0", y_label: "rad/s"}
      - {table: tracking_online.csv, column: q_dot_cmd1, title: "q_dot_cmd, joint 1", y_label: "rad/s"}
      - {table: tracking_online.csv, column: q_dot_cmd2, title: "q_dot_cmd, joint 2", y_label: "rad/s"}
      - {table: tracking_online.csv, column: error_norm, title: "tracking error ||x - x_d||", y_label: "mm (log scale)", scale: 1000, log_y: true}
  # Chattering per cell: the share of q_dot_cmd's power above 5 Hz, mean and std over the seeds.
  - name: chatter_share
    kind: cells
    title: "share of q_dot_cmd power above 5 Hz (mean, std over 5 seeds); target 1e-3"
    measures: [online_chatter_hf, frozen_chatter_hf]
    y_label: "share of power above 5 Hz (1, log scale)"
    log_y: true
    lines: [1.0e-3]
  - name: tracking_rms
    kind: cells
    title: "C1 tracking RMS error per cell (mean, std over 5 seeds)"
    measures: [online_rms_error, frozen_rms_error]
    scale: 1000
    y_label: "RMS error (mm, log scale)"
    log_y: true
