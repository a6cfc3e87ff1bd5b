# The paper's Table I (Li & Cheah, "MNIST Dataset Case Studies"), in the form
# `colearn report --reference` reads (docs/experiments.md). Accuracies in %.
#
# Reading of the printed table: its rows are in depth order, but the labels of rows 2 and
# 3 are swapped ("sub-system III" is printed above "sub-system II"). The text says the
# SGD figure that "dropped to 89.3 percent" is the "four hidden layer" net of the LAST
# row of the first block, i.e. 784-150-100-50-10 (four weight layers), which is
# sub-system III. So: II = 784-150-100-10 (SGD 99.9/98.3, sub 99.6/98.4) and
# III = 784-150-100-50-10 (SGD 99.8/89.3, sub 99.5/98.3). IV and V are the deeper nets
# 784-150-100-50-50-50-10 and 784-150-100-50-50-50-50-10; SGD diverged on both (no
# number). Collaborative: 99.8/98.7 over I-III, 99.85/98.6 with IV-V included.
# Our heads: sub1 = I, sub2 = II, sub3 = III, sub5 = IV, sub6 = V (sub4 has no row).
title: "Table I: MNIST accuracy (%), paper beside colearn"
columns: [sgd_train, sgd_test, sub1_train, sub1_test, sub2_train, sub2_test, sub3_train, sub3_test,
          sub5_train, sub5_test, sub6_train, sub6_test, collab_train, collab_test]
rows:
  "SGD I 784-150-10": {sgd_train: 99.5, sgd_test: 98.2}
  "SGD II 784-150-100-10": {sgd_train: 99.9, sgd_test: 98.3}
  "SGD III 784-150-100-50-10": {sgd_train: 99.8, sgd_test: 89.3}
  "SGD IV 784-150-100-50-50-50-10 (paper: diverged)": {}
  "SGD V 784-150-100-50-50-50-50-10 (paper: diverged)": {}
  "collaborative I-III 784-150-100-50":
    {sub1_train: 99.3, sub1_test: 98.2, sub2_train: 99.6, sub2_test: 98.4, sub3_train: 99.5, sub3_test: 98.3,
     collab_train: 99.8, collab_test: 98.7}
  "collaborative I-V 784-150-100-50-50-50-50":
    {sub1_train: 99.3, sub1_test: 98.2, sub2_train: 99.6, sub2_test: 98.4, sub3_train: 99.5, sub3_test: 98.3,
     sub5_train: 99.2, sub5_test: 98.1, sub6_train: 99.0, sub6_test: 98.0, collab_train: 99.85, collab_test: 98.6}
metrics:
  sgd_train: train_acc_output
  sgd_test: test_acc_output
  sub1_train: train_acc_sub1
  sub1_test: test_acc_sub1
  sub2_train: train_acc_sub2
  sub2_test: test_acc_sub2
  sub3_train: train_acc_sub3
  sub3_test: test_acc_sub3
  sub5_train: train_acc_sub5
  sub5_test: test_acc_sub5
  sub6_train: train_acc_sub6
  sub6_test: test_acc_sub6
  collab_train: train_acc_collab
  collab_test: test_acc_collab
experiments:
  table1_sgd_d1: "SGD I 784-150-10"
  table1_sgd_d2: "SGD II 784-150-100-10"
  table1_sgd_d3: "SGD III 784-150-100-50-10"
  table1_sgd_d5: "SGD IV 784-150-100-50-50-50-10 (paper: diverged)"
  table1_sgd_d6: "SGD V 784-150-100-50-50-50-50-10 (paper: diverged)"
  table1_collab_depth3: "collaborative I-III 784-150-100-50"
  table1_collab_depth6: "collaborative I-V 784-150-100-50-50-50-50"
scale: 100
