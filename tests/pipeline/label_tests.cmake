# The label stage on a copy of tests/data/corpus (gait shares, duty factors, mirrors, report,
# cache, `contacts`, `label --eval`); include()d from tests/pipeline/CMakeLists.txt. It also
# runs the mocapforge binary.
add_executable(label_test label_test.cc)
target_link_libraries(label_test PRIVATE mocapforge_pipeline GTest::gtest_main)
target_compile_definitions(label_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
add_dependencies(label_test mocapforge)
gtest_discover_tests(label_test)
