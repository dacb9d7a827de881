# `mocapforge stats` and `mocapforge report` tests (inspect/dataset_stats.h, inspect/html_report.h);
# include()d from tests/inspect/CMakeLists.txt. Both run the mocapforge binary too (exit codes,
# messages); html_report_test checks the page with /usr/bin/python3's html.parser.
add_executable(dataset_stats_test dataset_stats_test.cc)
target_link_libraries(dataset_stats_test PRIVATE mocapforge_inspect nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(dataset_stats_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
add_dependencies(dataset_stats_test mocapforge)
gtest_discover_tests(dataset_stats_test)

add_executable(html_report_test html_report_test.cc)
target_link_libraries(html_report_test PRIVATE mocapforge_inspect nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(html_report_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
add_dependencies(html_report_test mocapforge)
gtest_discover_tests(html_report_test)
