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
# Our heads: sub1 = I, sub2 = II, sub3 = III (the 784-150-100-50 run), sub5 = IV, sub6 = V
# (the 784-150-100-50-50-50-50 run; its sub4 has no row). The layout is the paper's: the
# collaborative cell of row I covers I-III, that of row IV covers I-V.
title: "Table I: MNIST accuracy (%), colearn beside the paper"
columns: [sgd_train, sgd_test, sub_train, sub_test, collab_train, collab_test]
rows:
  "I 784-150-10": {sgd_train: 99.5, sgd_test: 98.2, sub_train: 99.3, sub_test: 98.2, collab_train: 99.8, collab_test: 98.7}
  "II 784-150-100-10": {sgd_train: 99.9, sgd_test: 98.3, sub_train: 99.6, sub_test: 98.4}
  "III 784-150-100-50-10": {sgd_train: 99.8, sgd_test: 89.3, sub_train: 99.5, sub_test: 98.3}
  "IV 784-150-100-50-50-50-10 (SGD: paper diverged)": {sub_train: 99.2, sub_test: 98.1, collab_train: 99.85, collab_test: 98.6}
  "V 784-150-100-50-50-50-50-10 (SGD: paper diverged)": {sub_train: 99.0, sub_test: 98.0}
sources:  # row -> column -> EXPERIMENT:METRIC (the runs' experiment names)
  "I 784-150-10":
    {sgd_train: "table1_sgd_d1:train_acc_output", sgd_test: "table1_sgd_d1:test_acc_output",
     sub_train: "table1_collab_depth3:train_acc_sub1", sub_test: "table1_collab_depth3:test_acc_sub1",
     collab_train: "table1_collab_depth3:train_acc_collab", collab_test: "table1_collab_depth3:test_acc_collab"}
  "II 784-150-100-10":
    {sgd_train: "table1_sgd_d2:train_acc_output", sgd_test: "table1_sgd_d2:test_acc_output",
     sub_train: "table1_collab_depth3:train_acc_sub2", sub_test: "table1_collab_depth3:test_acc_sub2"}
  "III 784-150-100-50-10":
    {sgd_train: "table1_sgd_d3:train_acc_output", sgd_test: "table1_sgd_d3:test_acc_output",
     sub_train: "table1_collab_depth3:train_acc_sub3", sub_test: "table1_collab_depth3:test_acc_sub3"}
  "IV 784-150-100-50-50-50-10 (SGD: paper diverged)":
    {sgd_train: "table1_sgd_d5:train_acc_output", sgd_test: "table1_sgd_d5:test_acc_output",
     sub_train: "table1_collab_depth6:train_acc_sub5", sub_test: "table1_collab_depth6:test_acc_sub5",
     collab_train: "table1_collab_depth6:train_acc_collab", collab_test: "table1_collab_depth6:test_acc_collab"}
  "V 784-150-100-50-50-50-50-10 (SGD: paper diverged)":
    {sgd_train: "table1_sgd_d6:train_acc_output", sgd_test: "table1_sgd_d6:test_acc_output",
     sub_train: "table1_collab_depth6:train_acc_sub6", sub_test: "table1_collab_depth6:test_acc_sub6"}
scale: 100
# `colearn report ... --reference paper.yaml --figures DIR` draws these into DIR/figures/
# (experiments/table1/run.sh does): ours (mean, std over seeds) beside the paper's value.
figures:
  - name: table1_test_accuracy
    title: "Table I: MNIST test accuracy per depth, colearn beside the paper"
    y_label: "test accuracy (%)"
    columns: [sgd_test, sub_test, collab_test]
  - name: table1_train_accuracy
    title: "Table I: MNIST training accuracy per depth, colearn beside the paper"
    y_label: "training accuracy (%)"
    columns: [sgd_train, sub_train, collab_train]
