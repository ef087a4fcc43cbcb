find_package(Catch2 2 REQUIRED)
include(Catch)

# the Catch2 main is compiled once, in its own translation unit
add_library(laxray_catch_main STATIC catch_main.cpp)
target_link_libraries(laxray_catch_main PUBLIC Catch2::Catch2)

file(GLOB LAXRAY_TEST_SOURCES CONFIGURE_DEPENDS test_*.cpp)
add_executable(laxray_tests ${LAXRAY_TEST_SOURCES})
target_link_libraries(laxray_tests PRIVATE laxray_tools laxray_catch_main)
target_include_directories(laxray_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(laxray_tests PRIVATE LAXRAY_CLI="$<TARGET_FILE:laxray>"
                                                LAXRAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(laxray_tests laxray)
# the sanitizer build runs a subset of the CI protocol (tests/ci_protocol.hpp)
if(LAXRAY_SANITIZE)
  target_compile_definitions(laxray_tests PRIVATE LAXRAY_TEST_SANITIZED=1)
endif()
# --warn NoTests: a CTest entry whose name matches no test case fails instead of passing empty
# (CTest splits a name at ';', so such a test never ran and still "passed")
catch_discover_tests(laxray_tests EXTRA_ARGS --warn NoTests)

# CGAL stays in its own test binary: its headers cost ~30 s and >1 GB to compile
find_package(CGAL QUIET)
file(GLOB LAXRAY_CGAL_TESTS CONFIGURE_DEPENDS cgal_*.cpp)
# (not in the sanitizer build: CGAL's arrangement iterators trip UBSan's vptr check inside CGAL's
# own headers)
if(CGAL_FOUND AND LAXRAY_CGAL_TESTS AND NOT LAXRAY_SANITIZE)
  add_executable(laxray_cgal_tests ${LAXRAY_CGAL_TESTS})
  target_link_libraries(laxray_cgal_tests PRIVATE laxray_tools laxray_catch_main CGAL::CGAL)
  target_include_directories(laxray_cgal_tests PRIVATE ${PROJECT_SOURCE_DIR})
  catch_discover_tests(laxray_cgal_tests EXTRA_ARGS --warn NoTests)
endif()

# the rollout browser in a real headless browser (Debian's chromium; the test exits 77 = skipped
# when it is not installed); stdlib Python only, Debian's interpreter
if(EXISTS /usr/bin/python3)
  add_test(NAME report_browser
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.py
                   $<TARGET_FILE:laxray>)
  set_tests_properties(report_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                                                 LABELS browser)
endif()
# SIGTERM (Slurm's pre-emption) mid-run: a checkpoint, a non-zero exit, a --resume that keeps it
if(EXISTS /usr/bin/python3)
  add_test(NAME bench_sigterm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_sigterm.sh
                                      $<TARGET_FILE:laxray> /usr/bin/python3)
  set_tests_properties(bench_sigterm PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION
                                                "bench_sigterm ok")
endif()

# The checks that read the source tree, compile include probes or force the libraries' CPU
# dispatch test nothing the sanitizers instrument: they run in the normal build only
# (LAXRAY_SOURCE_CHECKS), which keeps the sanitizer stage of CI short (docs/performance.md).
if(LAXRAY_SANITIZE)
  set(LAXRAY_SOURCE_CHECKS OFF)
else()
  set(LAXRAY_SOURCE_CHECKS ON)
endif()

# a stand-in for other machines: every library's CPU dispatch forced to other instruction sets,
# and valgrind's virtual CPU, give the CI baseline's trace hashes (Embree, OpenCV and glibc's
# dispatch are not instrumented: not in the sanitizer build)
if(EXISTS /usr/bin/python3 AND LAXRAY_SOURCE_CHECKS)
  add_test(NAME cross_machine_determinism
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cross_machine.sh $<TARGET_FILE:laxray>
                   /usr/bin/python3 ${PROJECT_SOURCE_DIR})
  set_tests_properties(cross_machine_determinism
                       PROPERTIES TIMEOUT 600 PASS_REGULAR_EXPRESSION "cross_machine ok")
endif()

# docs/regression.md's CI recipe: its commands and workflow steps run as written, a planted
# regression fails the gate
if(EXISTS /usr/bin/python3 AND LAXRAY_SOURCE_CHECKS)
  add_test(NAME regression_recipe
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regression_recipe_test.py
                   $<TARGET_FILE:laxray> ${PROJECT_SOURCE_DIR})
  set_tests_properties(regression_recipe PROPERTIES TIMEOUT 600 PASS_REGULAR_EXPRESSION
                                                    "regression_recipe ok")
endif()

# docs/options.md and docs/policies.md are `laxray options` / `laxray policies` (the tables)
add_test(NAME generated_docs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/generated_docs.sh
                                     $<TARGET_FILE:laxray> ${PROJECT_SOURCE_DIR})
set_tests_properties(generated_docs PROPERTIES PASS_REGULAR_EXPRESSION "generated_docs ok")

# every relative link of README.md and docs/*.md resolves (files and heading anchors)
if(EXISTS /usr/bin/python3 AND LAXRAY_SOURCE_CHECKS)
  add_test(NAME doc_links COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/doc_links_test.py
                                  ${PROJECT_SOURCE_DIR})
endif()
# every figure README.md quotes from results/ (Table I's cells, the prose's headline numbers)
if(EXISTS /usr/bin/python3 AND LAXRAY_SOURCE_CHECKS)
  add_test(NAME readme_figures
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme_figures_test.py
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(readme_figures PROPERTIES PASS_REGULAR_EXPRESSION "readme_figures ok")
endif()
# every ```python snippet of README.md and docs/*.md runs as written (the built package; not in
# the sanitizer build, whose module needs the ASan runtime preloaded)
if(LAXRAY_PYTHON AND NOT LAXRAY_SANITIZE)
  add_test(NAME doc_snippets COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/doc_snippets_test.py
                                     ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/python)
  set_tests_properties(doc_snippets PROPERTIES TIMEOUT 600 PASS_REGULAR_EXPRESSION "doc_snippets ok")
endif()
# scripts/optimality's test of the same scenes: legacy values of keys older results lack
if(EXISTS /usr/bin/python3 AND LAXRAY_SOURCE_CHECKS)
  add_test(NAME optimality_script COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/optimality_test.py
                                          ${PROJECT_SOURCE_DIR})
  set_tests_properties(optimality_script PROPERTIES PASS_REGULAR_EXPRESSION "optimality_test: all checks passed")
endif()
# scripts/protocol_fit's statistics and design, and its committed result's arithmetic
if(EXISTS /usr/bin/python3 AND LAXRAY_SOURCE_CHECKS)
  add_test(NAME protocol_fit COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/protocol_fit_test.py
                                     ${PROJECT_SOURCE_DIR})
  set_tests_properties(protocol_fit PROPERTIES PASS_REGULAR_EXPRESSION "protocol_fit_test: all checks passed")
endif()
if(EXISTS /usr/bin/python3 AND LAXRAY_SOURCE_CHECKS)
  add_test(NAME figures COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/figures_test.py
                                ${PROJECT_SOURCE_DIR})
  set_tests_properties(figures PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# the outside C++ project (examples/cpp_policy) against the installed library (not in the
# sanitizer or fuzzing builds: the example is built without their instrumentation)
if(NOT LAXRAY_SANITIZE AND NOT LAXRAY_FUZZ)
  set(python_args)
  if(LAXRAY_PYTHON)
    set(python_args -DPYTHON=${Python3_EXECUTABLE} -DPYTHON_DIR=${LAXRAY_PYTHON_INSTALL_DIR})
  endif()
  add_test(NAME example_cpp_policy
           COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
                   -DWORK=${PROJECT_BINARY_DIR}/example_cpp_policy -DCXX=${CMAKE_CXX_COMPILER}
                   ${python_args} -P ${CMAKE_CURRENT_SOURCE_DIR}/example_cpp_policy.cmake)
  set_tests_properties(example_cpp_policy PROPERTIES TIMEOUT 300 RESOURCE_LOCK build_tree)
  # an internal header (perception/net_input.hpp, ...) included from the install is not found
  add_test(NAME install_internal_headers
           COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
                   -DWORK=${PROJECT_BINARY_DIR}/install_probe -DCXX=${CMAKE_CXX_COMPILER}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/install_probe.cmake)
  set_tests_properties(install_internal_headers PROPERTIES TIMEOUT 120 RESOURCE_LOCK build_tree
                                                           PASS_REGULAR_EXPRESSION "install_probe ok")
endif()

if(LAXRAY_SOURCE_CHECKS)
  include(${CMAKE_CURRENT_SOURCE_DIR}/layering.cmake)
  # JSON only in io/ and above: no layer below includes nlohmann
  add_test(NAME layering_json_only_in_io_and_above
           COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -P
                   ${CMAKE_CURRENT_SOURCE_DIR}/json_rule.cmake)
  set_tests_properties(layering_json_only_in_io_and_above PROPERTIES PASS_REGULAR_EXPRESSION
                                                                     "json_rule ok")
endif()
