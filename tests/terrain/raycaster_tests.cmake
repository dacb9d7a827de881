# Embree terrain ray caster and segment fitter tests; include()d from
# tests/terrain/CMakeLists.txt.
add_executable(raycaster_test raycaster_test.cc)
target_link_libraries(raycaster_test PRIVATE mocapforge_pipeline mocapforge_test_support GTest::gtest_main)
gtest_discover_tests(raycaster_test DISCOVERY_TIMEOUT 30)
# One test fits real segments of the test corpus (tests/data/corpus).
target_compile_definitions(raycaster_test PRIVATE
  MOCAPFORGE_CORPUS_DIR="${PROJECT_SOURCE_DIR}/tests/data/corpus")
