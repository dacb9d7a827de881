# Slurm (issue #18): the generated job script (slurm_script_test, no Slurm needed) and the chain
# on a live single-node cluster (slurm_chain_test, run inside scripts/slurm_cluster.sh, which
# starts and stops the cluster: it needs root and Debian's slurmctld, slurmd, slurm-client and
# munge, which ./run.sh installs; without them it fails saying why).
add_executable(slurm_script_test slurm_script_test.cc)
target_link_libraries(slurm_script_test PRIVATE mocapforge_pipeline GTest::gtest_main)
target_compile_definitions(slurm_script_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
add_dependencies(slurm_script_test mocapforge)
gtest_discover_tests(slurm_script_test)

add_executable(slurm_chain_test slurm_chain_test.cc)
target_link_libraries(slurm_chain_test PRIVATE mocapforge_formats nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(slurm_chain_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
add_dependencies(slurm_chain_test mocapforge)
add_test(NAME SlurmChain.ThreePartitionsStopOnAFailedTaskThenEqualASingleBuild
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm_cluster.sh run $<TARGET_FILE:slurm_chain_test>)
set_tests_properties(SlurmChain.ThreePartitionsStopOnAFailedTaskThenEqualASingleBuild PROPERTIES
  TIMEOUT 400 PROCESSORS 2)
