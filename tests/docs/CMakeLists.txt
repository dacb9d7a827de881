# The docs-commands test (tests/docs/check_docs_commands.py): every `mocapforge ...` line of
# the code blocks (and inline code) of README.md and docs/*.md runs against a copy of samples/
# after one demo build; a usage error (exit 2) or a crash fails it. The self-test runs the
# checker on a scratch doc with a renamed command, an unknown option and marked lines.
add_test(NAME docs_commands
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_docs_commands.py
    $<TARGET_FILE:mocapforge> ${PROJECT_SOURCE_DIR})
add_test(NAME docs_commands_selftest
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_docs_commands.py --self-test
    $<TARGET_FILE:mocapforge> ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_commands docs_commands_selftest PROPERTIES LABELS docs TIMEOUT 900)
