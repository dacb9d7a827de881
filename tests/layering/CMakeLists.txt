# The layering test (tests/layering/check_layering.py): includes of the product folders
# against the layer order cli -> inspect -> pipeline -> terrain -> features -> formats, the
# third-party headers in their one home, no include cycle between folders, PUBLIC/PRIVATE on
# every target_link_libraries. The self-test runs the checker on a scratch tree with one
# defect of each kind, so the checker itself cannot silently stop finding them.
add_test(NAME layering
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py ${PROJECT_SOURCE_DIR})
add_test(NAME layering_selftest
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py --self-test)
set_tests_properties(layering layering_selftest PROPERTIES LABELS layering)

# The size limits of the product code (scripts/check_sizes.py): no file over 900 lines, no
# function over 150, so a long function is split when it is written, not found by a review.
add_test(NAME code_sizes
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_sizes.py ${PROJECT_SOURCE_DIR})
set_tests_properties(code_sizes PROPERTIES LABELS layering)
