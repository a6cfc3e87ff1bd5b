# The launchers. test_slurm_units: what needs no Slurm (the `launcher:` schema, the array
# plan, the batch script, commands without a shell). slurm_launcher: the Slurm launcher
# against a real single-node Slurm started by the script (skipped without Slurm or root).
colearn_add_test(test_slurm_units SOURCES test_slurm_units.cpp)
add_dependencies(test_slurm_units colearn)

add_test(NAME slurm_launcher COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_slurm_test.sh ${PROJECT_BINARY_DIR}
                                     ${PROJECT_SOURCE_DIR})
# 77: Slurm (or root) is not there; the script says which.
set_tests_properties(slurm_launcher PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 RUN_SERIAL TRUE)
