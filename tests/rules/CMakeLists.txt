# Rules of the tree, checked over the sources (label unit; each script says what it checks and how
# to read its failure). Each checker also runs against its own fixtures, so that it can fail.
set(rules ${CMAKE_CURRENT_SOURCE_DIR})

# No pipeline whose reader can exit before its writer (SIGPIPE under pipefail: a flaky CI).
add_test(NAME rules_pipefail COMMAND ${rules}/pipefail_check.py ${PROJECT_SOURCE_DIR})
add_test(NAME rules_pipefail_self_test COMMAND ${rules}/pipefail_check.py --self-test ${rules})
set_tests_properties(rules_pipefail rules_pipefail_self_test PROPERTIES LABELS unit)
