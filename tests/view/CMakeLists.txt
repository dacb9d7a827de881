# `mocapforge view` in a real browser (docs/view.md): demo and Bandai pages and the report
# linking them, opened by Debian's headless chromium (run.sh installs it; without it the test
# fails, it does not skip) and checked by /usr/bin/python3 (h5py, numpy).
add_test(NAME view_browser
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/view_browser_test.py
    --binary $<TARGET_FILE:mocapforge>
    --samples ${PROJECT_SOURCE_DIR}/samples
    --data ${PROJECT_SOURCE_DIR}/tests/data/view
    --scratch ${CMAKE_CURRENT_BINARY_DIR}/view_browser)
set_tests_properties(view_browser PROPERTIES
  ENVIRONMENT "OMP_NUM_THREADS=2;PYTHONDONTWRITEBYTECODE=1"
  PROCESSORS 2
  TIMEOUT 900)

# The encoders and the page's data on synthetic clips (inspect/view.h).
add_executable(view_test view_test.cc)
target_link_libraries(view_test PRIVATE mocapforge_inspect nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(view_test PRIVATE ${MOCAPFORGE_TEST_DEFS})
gtest_discover_tests(view_test)
