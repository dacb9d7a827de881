# `mocapforge verify` tests; include()d from tests/inspect/CMakeLists.txt. They read the shards
# with the HDF5 C++ API directly, as an independent reader of the format (docs/format.md).
# verify_test also runs the mocapforge binary (exit codes, messages, a build killed with SIGKILL).
add_executable(verify_test verify_test.cc)
target_link_libraries(verify_test PRIVATE mocapforge_inspect nlohmann_json::nlohmann_json
  HDF5::HDF5 ${HDF5_CXX_LIBRARIES} GTest::gtest_main)
target_include_directories(verify_test SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(verify_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
add_dependencies(verify_test mocapforge)
gtest_discover_tests(verify_test)

