# The HDF5 wrapper (formats/h5_file.h); include()d from tests/formats/CMakeLists.txt.
add_executable(h5_file_test h5_file_test.cc)
target_link_libraries(h5_file_test PRIVATE mocapforge_formats GTest::gtest_main)
target_compile_definitions(h5_file_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
gtest_discover_tests(h5_file_test)
