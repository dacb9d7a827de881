# The stage options and their cache keys (pipeline/stage_options.h): every member of every
# stage's options changes its key, and a real build on the sample excerpt redoes exactly the
# stages a config change reaches; include()d from tests/pipeline/CMakeLists.txt.
add_executable(stage_options_test stage_options_test.cc)
target_link_libraries(stage_options_test PRIVATE mocapforge_pipeline GTest::gtest_main)
target_compile_definitions(stage_options_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
target_include_directories(stage_options_test PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(stage_options_test)
