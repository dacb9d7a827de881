# Shard stage and `verify` tests; include()d from tests/pipeline/CMakeLists.txt. Both read the
# shards with the HDF5 C++ API directly, as an independent reader of the format (docs/format.md).
add_executable(shards_test shards_test.cc)
target_link_libraries(shards_test PRIVATE mocapforge_inspect nlohmann_json::nlohmann_json
  HDF5::HDF5 ${HDF5_CXX_LIBRARIES} GTest::gtest_main)
target_include_directories(shards_test SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(shards_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
add_dependencies(shards_test mocapforge)
gtest_discover_tests(shards_test)

# The README's h5py snippet, run by Debian's python3 (python3-h5py, python3-numpy) on the demo
# dataset that the fixture builds from a copy of samples/ in the build tree.
set(mocapforge_python_shards_dir ${CMAKE_CURRENT_BINARY_DIR}/python_read_shards)
add_test(NAME python_read_shards_build
  COMMAND /bin/sh -c "rm -rf \"$0\" && mkdir -p \"$0\" && cp -R \"$1\" \"$0/samples\" && \"$2\" build --quiet \"$0/samples/demo.toml\""
    ${mocapforge_python_shards_dir} ${PROJECT_SOURCE_DIR}/samples $<TARGET_FILE:mocapforge>)
set_tests_properties(python_read_shards_build PROPERTIES FIXTURES_SETUP mocapforge_python_shards)
add_test(NAME python_read_shards
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_read_shards.py
    ${mocapforge_python_shards_dir}/out/demo)
set_tests_properties(python_read_shards PROPERTIES FIXTURES_REQUIRED mocapforge_python_shards)

# The shard write benchmark (bench/shard_bench.cmake): built with `make shard_bench`, not a test.
include(${PROJECT_SOURCE_DIR}/bench/shard_bench.cmake)
