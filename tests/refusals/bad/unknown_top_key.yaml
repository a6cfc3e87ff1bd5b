# An unknown key at the top, with a suggestion.
# refused with: unknown key 'lerner'
name: unknown_top_key
seed: 1
dataset:
  plugin: idx
  params: {preset: mnist, limit_train: 60, limit_test: 20}
lerner: {plugin: sgd}
learner:
  plugin: sgd
  params: {hidden: [4]}
schedule:
  phases:
    - {phase: train, epochs: 1}
output: {plots: false}
