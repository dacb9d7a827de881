# Terrain generation and fitting kernel tests; include()d from tests/terrain/CMakeLists.txt.
foreach(name terrain_generate_test terrain_fit_test)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE mocapforge_terrain GTest::gtest_main)
  gtest_discover_tests(${name})
endforeach()
