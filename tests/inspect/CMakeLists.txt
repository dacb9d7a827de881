# Each *_tests.cmake beside this file declares one test executable and registers it with
# gtest_discover_tests, so test suites can be added without editing a shared list.
file(GLOB test_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_tests.cmake)
list(SORT test_parts)
foreach(part IN LISTS test_parts)
  include(${part})
endforeach()
