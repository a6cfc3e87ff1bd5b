# Host run machinery in-process: atomic writes, run folders, metrics table, diagnostics
# folding, the portable shuffle, evaluation and the supervised loop on in-test learners.
colearn_add_test(test_run SOURCES test_run_units.cpp test_supervised_loop.cpp)
