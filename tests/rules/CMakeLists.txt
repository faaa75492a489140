# Rules of the tree, checked over the sources (label unit; each script says what it checks and how
# to read its failure). Each checker also runs against its own fixtures, so that it can fail.
set(rules ${CMAKE_CURRENT_SOURCE_DIR})

# No pipeline whose reader can exit before its writer (SIGPIPE under pipefail: a flaky CI).
add_test(NAME rules_pipefail COMMAND ${rules}/pipefail_check.py ${PROJECT_SOURCE_DIR})
add_test(NAME rules_pipefail_self_test COMMAND ${rules}/pipefail_check.py --self-test ${rules})
set_tests_properties(rules_pipefail rules_pipefail_self_test PROPERTIES LABELS unit)

# No function over 100 lines in lib/, host/, targets/, tools/ but today's, listed with their lengths
# in function_length_allowlist.txt (which may only shrink).
add_test(NAME rules_function_length COMMAND ${rules}/function_length_check.py ${PROJECT_SOURCE_DIR})
add_test(NAME rules_function_length_self_test COMMAND ${rules}/function_length_check.py --self-test ${rules})
set_tests_properties(rules_function_length rules_function_length_self_test PROPERTIES LABELS unit)

# The modules point one way: bus -/-> model, host/sim -/-> host/lcm, lib -/-> host and tools, no
# cycle between lib's modules (today's exceptions in include_allowlist.txt).
add_test(NAME rules_includes COMMAND ${rules}/include_rules_check.py ${PROJECT_SOURCE_DIR})
add_test(NAME rules_includes_self_test COMMAND ${rules}/include_rules_check.py --self-test ${rules})
set_tests_properties(rules_includes rules_includes_self_test PROPERTIES LABELS unit)

# The README and docs/ stay navigable: relative links and anchors resolve, every docs page is linked
# from the README, the two commands come first.
add_test(NAME rules_doc_links COMMAND ${rules}/doc_links_check.py ${PROJECT_SOURCE_DIR})
add_test(NAME rules_doc_links_self_test COMMAND ${rules}/doc_links_check.py --self-test)
set_tests_properties(rules_doc_links rules_doc_links_self_test PROPERTIES LABELS unit)

# One verb for one period: every periodic type of lib/ and host/ advances by process(now, ...), and no
# header declares step/cycle/update/advance/tick (the list of periodic types is in the script).
add_test(NAME rules_period_verb COMMAND ${rules}/period_verb_check.py ${PROJECT_SOURCE_DIR})
add_test(NAME rules_period_verb_self_test COMMAND ${rules}/period_verb_check.py --self-test ${rules})
set_tests_properties(rules_period_verb rules_period_verb_self_test PROPERTIES LABELS unit)

# One way to fail above lib/: no std::string& error out-parameters, no statuses spelt as strings, no
# check returning "" for success (today's exceptions in error_convention_allowlist.txt, which may only shrink).
add_test(NAME rules_error_convention COMMAND ${rules}/error_convention_check.py ${PROJECT_SOURCE_DIR})
add_test(NAME rules_error_convention_self_test COMMAND ${rules}/error_convention_check.py --self-test ${rules})
set_tests_properties(rules_error_convention rules_error_convention_self_test PROPERTIES LABELS unit)

# The test of any module is found by its name: every .cpp of lib/src and host/ has tests/**/<name>_test.*
# or a line in test_map.txt naming the tests that reach it and why (those only through a program marked).
add_test(NAME rules_test_map COMMAND ${rules}/test_map_check.py ${PROJECT_SOURCE_DIR})
add_test(NAME rules_test_map_self_test COMMAND ${rules}/test_map_check.py --self-test ${rules})
set_tests_properties(rules_test_map rules_test_map_self_test PROPERTIES LABELS unit)
