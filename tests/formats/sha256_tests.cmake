# SHA-256 of strings and files (formats/sha256.h); include()d from tests/formats/CMakeLists.txt.
add_executable(sha256_test sha256_test.cc)
target_link_libraries(sha256_test PRIVATE mocapforge_formats GTest::gtest_main)
target_compile_definitions(sha256_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
gtest_discover_tests(sha256_test)
