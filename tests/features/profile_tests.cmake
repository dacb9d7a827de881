# Skeleton profile tests; include()d from tests/features/CMakeLists.txt.
add_executable(profile_test profile_test.cc)
target_link_libraries(profile_test PRIVATE mocapforge_features GTest::gtest_main)
target_compile_definitions(profile_test PRIVATE
  MOCAPFORGE_CORPUS_DIR="${PROJECT_SOURCE_DIR}/tests/data/corpus"
  MOCAPFORGE_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples")
gtest_discover_tests(profile_test)
