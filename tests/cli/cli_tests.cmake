# End-to-end tests of the mocapforge binary (exit codes, messages, inspect --json, fk output);
# include()d from tests/cli/CMakeLists.txt. The test reads the fk output with the HDF5 C++ API
# directly, as an independent reader of the file format (only this test includes H5Cpp.h).
add_executable(cli_test cli_test.cc)
target_link_libraries(cli_test PRIVATE mocapforge_inspect nlohmann_json::nlohmann_json
  HDF5::HDF5 ${HDF5_CXX_LIBRARIES} GTest::gtest_main)
target_include_directories(cli_test SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(cli_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
add_dependencies(cli_test mocapforge)
gtest_discover_tests(cli_test)
