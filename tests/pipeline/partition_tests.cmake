# Partitioned builds run as separate processes by GNU parallel (Debian package parallel, which
# run.sh installs): merge-stats equals a single build; include()d from tests/pipeline/CMakeLists.txt.
add_executable(partition_test partition_test.cc)
target_link_libraries(partition_test PRIVATE mocapforge_inspect nlohmann_json::nlohmann_json
  HDF5::HDF5 ${HDF5_CXX_LIBRARIES} GTest::gtest_main)
target_include_directories(partition_test SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(partition_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
add_dependencies(partition_test mocapforge)
gtest_discover_tests(partition_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 1200)
