# `mocapforge render`: helpers, SVG parsed by /usr/bin/python3 xml.etree, and the binary on the
# demo work directory (flat and fitted terrain); include()d from tests/inspect/CMakeLists.txt.
add_executable(render_test render_test.cc)
target_link_libraries(render_test PRIVATE mocapforge_inspect nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(render_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
add_dependencies(render_test mocapforge)
gtest_discover_tests(render_test DISCOVERY_TIMEOUT 60)
