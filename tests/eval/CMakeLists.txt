# `mocapforge eval` (inspect/eval.h, docs/eval.md): the measures on synthetic cases with exact
# answers, and the binary on the demo capture, on copies of it written by the tests (noise,
# constant rotation rates at several frame rates, a renamed joint) and on bad input.
add_executable(eval_measures_test eval_measures_test.cc)
target_link_libraries(eval_measures_test PRIVATE mocapforge_inspect GTest::gtest_main)
target_compile_definitions(eval_measures_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
gtest_discover_tests(eval_measures_test)

add_executable(eval_cli_test eval_cli_test.cc)
target_link_libraries(eval_cli_test PRIVATE mocapforge_inspect nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(eval_cli_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
add_dependencies(eval_cli_test mocapforge)
gtest_discover_tests(eval_cli_test DISCOVERY_TIMEOUT 60)
