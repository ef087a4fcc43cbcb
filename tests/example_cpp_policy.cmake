# The installed package: install laxray into a scratch prefix; check that exactly the listed
# headers are installed (cmake/laxray_install.cmake's list, build/installed_headers.txt), that
# each compiles alone against the prefix under strict warnings (so every header it includes is
# installed too) and reaches no third-party header (nlohmann, CLI11, Embree, OpenCV); configure
# and build the outside project examples/cpp_policy against it with find_package(laxray) under
# strict warnings; run its Table I (2 scenes per count) with its policy beside DAR and check the
# result file; run its engine-only loop and its perceptions (the installed FCN); import the
# installed Python package. Run by CTest:
#   cmake -DBUILD=<build> -DSOURCE=<source> -DWORK=<scratch> -DCXX=<compiler> [-DPYTHON=<python3>
#         -DPYTHON_DIR=<the package's install dir under the prefix>] -P this file
foreach(v BUILD SOURCE WORK CXX)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "example_cpp_policy: -D${v}= is missing")
  endif()
endforeach()

file(REMOVE_RECURSE ${WORK})

function(step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "example_cpp_policy: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_out "${out}" PARENT_SCOPE)
endfunction()

step("install" ${CMAKE_COMMAND} --install ${BUILD} --prefix ${WORK}/prefix)

# the installed headers are the list, no more, no fewer (an internal header left in the tree
# by a broad install rule shows up here)
file(GLOB_RECURSE headers RELATIVE ${WORK}/prefix/include/laxray ${WORK}/prefix/include/laxray/*)
list(SORT headers)
file(STRINGS ${BUILD}/installed_headers.txt expected)
list(SORT expected)
if(NOT headers STREQUAL expected)
  set(extra ${headers})
  list(REMOVE_ITEM extra ${expected})
  set(missing ${expected})
  list(REMOVE_ITEM missing ${headers})
  message(FATAL_ERROR "example_cpp_policy: installed headers differ from the list: "
                      "not listed: ${extra}; not installed: ${missing}")
endif()

# every installed header, alone, in a one-line file compiled with only the installed include
# folder and the example's strict warnings: it must compile (whatever it includes is installed,
# and it includes what it uses), and its dependencies must not include a third-party header
# (-MD lists the system ones too)
set(strict -Wall -Wextra -Wpedantic -Wshadow -Werror)
foreach(h ${headers})
  string(MAKE_C_IDENTIFIER "${h}" id)
  file(WRITE ${WORK}/alone/${id}.cpp "#include <laxray/${h}>\n")
  step("header ${h} alone" ${CXX} -std=c++17 ${strict} -fsyntax-only -MD -MF
       ${WORK}/alone/${id}.d -I${WORK}/prefix/include ${WORK}/alone/${id}.cpp)
  file(READ ${WORK}/alone/${id}.d deps)
  if(deps MATCHES "(nlohmann|/CLI/|embree|opencv)[^ ]*")
    message(FATAL_ERROR "example_cpp_policy: installed ${h} includes ${CMAKE_MATCH_0}")
  endif()
endforeach()
step("configure" ${CMAKE_COMMAND} -S ${SOURCE}/examples/cpp_policy -B ${WORK}/build
     -DCMAKE_PREFIX_PATH=${WORK}/prefix -DCMAKE_CXX_COMPILER=${CXX})
step("build" ${CMAKE_COMMAND} --build ${WORK}/build)
step("env_loop" ${WORK}/build/env_loop 11)
if(NOT step_out MATCHES "after [0-9]+ pushes")
  message(FATAL_ERROR "example_cpp_policy: env_loop printed:\n${step_out}")
endif()
# the three perceptions on one observation, the FCN from the installed model and card
step("perceive" ${WORK}/build/perceive 11)
message("${step_out}")
foreach(who oracle fcn oracle\\+blur)
  if(NOT step_out MATCHES "(^|\n)${who}: entropy [0-9.]+, mass [0-9.]+, [0-9]+ columns")
    message(FATAL_ERROR "example_cpp_policy: perceive printed:\n${step_out}")
  endif()
endforeach()
step("run" ${WORK}/build/table1_nearest_first 2 ${WORK}/result.json)
message("${step_out}")

# 2 policies x 4 occluder counts x 2 scenes, both policies on the same scene seeds
file(READ ${WORK}/result.json result)
string(JSON n LENGTH "${result}" rollouts)
if(NOT n EQUAL 16)
  message(FATAL_ERROR "example_cpp_policy: ${n} rollouts, expected 16")
endif()
foreach(i RANGE 0 7)
  math(EXPR j "${i} + 8")
  string(JSON pa GET "${result}" rollouts ${i} policy)
  string(JSON pb GET "${result}" rollouts ${j} policy)
  string(JSON sa GET "${result}" rollouts ${i} scene_seed)
  string(JSON sb GET "${result}" rollouts ${j} scene_seed)
  if(NOT pa STREQUAL "dar" OR NOT pb STREQUAL "nearest_first" OR NOT sa STREQUAL sb)
    message(FATAL_ERROR "example_cpp_policy: rollouts ${i}/${j}: ${pa} ${sa} vs ${pb} ${sb}")
  endif()
endforeach()
string(FIND "${step_out}" "| nearest_first" at)
if(at LESS 0)
  message(FATAL_ERROR "example_cpp_policy: the Markdown table has no nearest_first row")
endif()

# the installed Python package, from another folder, without the build tree
if(DEFINED PYTHON)
  set(ENV{PYTHONPATH} ${WORK}/prefix/${PYTHON_DIR})
  file(WRITE ${WORK}/installed.py [=[
import sys
import laxray
prefix = sys.argv[1]
assert laxray.__file__.startswith(prefix), laxray.__file__
env = laxray.ShelfEnv(occluders=2)
obs, info = env.reset(seed=1)
print(laxray.__version__, laxray.FcnPerception().name, obs["depth"].shape == (256, 256))
]=])
  step("python" ${PYTHON} ${WORK}/installed.py ${WORK}/prefix)
  if(NOT step_out MATCHES "fcn True")
    message(FATAL_ERROR "example_cpp_policy: the installed package printed: ${step_out}")
  endif()
endif()
file(REMOVE_RECURSE ${WORK})
