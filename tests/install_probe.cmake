# Internal headers are not installed: install laxray into a scratch prefix, then compile one-line
# files against the prefix's include folder alone. The control (a public header) must compile,
# so the prefix, the compiler and the flags work; each probe (an internal header) must fail, and
# fail because the header is not found (the compiler's "not found" naming it), not for any
# other error. Run by CTest:
#   cmake -DBUILD=<build> -DWORK=<scratch> -DCXX=<compiler> -P this file
foreach(v BUILD WORK CXX)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "install_probe: -D${v}= is missing")
  endif()
endforeach()

file(REMOVE_RECURSE ${WORK})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${WORK}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install_probe: install failed (${rc}):\n${err}")
endif()

# compiles `#include <laxray/<header>>` against the installed include folder only; rc, stderr
function(probe header)
  string(MAKE_C_IDENTIFIER "${header}" id)
  file(WRITE ${WORK}/${id}.cpp "#include <laxray/${header}>\n")
  execute_process(COMMAND ${CXX} -std=c++17 -fsyntax-only -I${WORK}/prefix/include
                          ${WORK}/${id}.cpp
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(probe_rc ${rc} PARENT_SCOPE)
  set(probe_err "${out}${err}" PARENT_SCOPE)
endfunction()

# the positive controls: what a user includes compiles from the prefix
foreach(h perception/perception.hpp policies/policy.hpp bench/bench_api.hpp)
  probe(${h})
  if(NOT probe_rc EQUAL 0)
    message(FATAL_ERROR "install_probe: the control <laxray/${h}> does not compile:\n${probe_err}")
  endif()
endforeach()

# the internals, one per layer that has some: the FCN's input, the oracle's incremental update,
# the renderer, io's JSON, the harness's rollout
foreach(h perception/net_input.hpp perception/consistency_update.hpp engine/renderer.hpp
          io/json_util.hpp bench/rollout.hpp)
  probe(${h})
  string(REPLACE "." "\\." pattern "laxray/${h}")
  if(probe_rc EQUAL 0)
    message(FATAL_ERROR "install_probe: <laxray/${h}> compiled from the install: it is installed")
  endif()
  # gcc: "laxray/x.hpp: No such file or directory", clang: "'laxray/x.hpp' file not found"
  if(NOT probe_err MATCHES "${pattern}'?:? (No such file or directory|file not found)")
    message(FATAL_ERROR "install_probe: <laxray/${h}> failed, but not as a missing header:\n"
                        "${probe_err}")
  endif()
  message(STATUS "install_probe: <laxray/${h}> is not installed")
endforeach()
file(REMOVE_RECURSE ${WORK})
message("install_probe ok")
