# Host run machinery in-process: atomic writes, run folders, metrics table, diagnostics
# folding, the portable shuffle, evaluation and the supervised loop on in-test learners;
# the run checkpoint's records read back from hostile copies.
colearn_add_test(test_run SOURCES test_run_units.cpp test_supervised_loop.cpp test_checkpoint_records.cpp test_figures.cpp
                 test_study_figures.cpp
                 LIBRARIES ZLIB::ZLIB)
