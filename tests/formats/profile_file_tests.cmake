# Profile file reader and writer (formats/profile_file.h); include()d from
# tests/formats/CMakeLists.txt.
add_executable(profile_file_test profile_file_test.cc)
target_link_libraries(profile_file_test PRIVATE mocapforge_formats GTest::gtest_main)
gtest_discover_tests(profile_file_test)
