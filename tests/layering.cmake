# The layer graph is the build's: a translation unit of a layer, compiled with exactly what
# that layer's target links, cannot include a header of a layer it does not link. Each probe
# is one include in a library outside `all`; CTest builds it and expects the compiler's "not
# found" (the positive controls: a build that succeeds).
function(laxray_layer_probe layer header expect)
  string(MAKE_C_IDENTIFIER "${layer}_${header}" id)
  set(src ${PROJECT_BINARY_DIR}/layering/${id}.cpp)
  file(WRITE ${src} "#include \"${header}\"\nint laxray_probe_${id}() { return 0; }\n")
  add_library(probe_${id} OBJECT EXCLUDE_FROM_ALL ${src})
  target_link_libraries(probe_${id} PRIVATE $<TARGET_PROPERTY:laxray_${layer},LINK_LIBRARIES>)
  target_include_directories(probe_${id}
                             PRIVATE $<TARGET_PROPERTY:laxray_${layer},INCLUDE_DIRECTORIES>)
  set(name layering_${layer}_${expect}_include_${id})
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target probe_${id})
  # one build of the tree at a time (the probes and the install of example_cpp_policy)
  set_tests_properties(${name} PROPERTIES RESOURCE_LOCK build_tree)
  if(expect STREQUAL "cannot")
    # gcc: "x.hpp: No such file or directory", clang: "'x.hpp' file not found"
    set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION
                                            "${header}'?:? (No such file or directory|file not found)")
  endif()
endfunction()

laxray_layer_probe(policies laxray/engine/scene.hpp cannot)
laxray_layer_probe(policies laxray/engine/renderer.hpp cannot)
laxray_layer_probe(policies laxray/io/json_util.hpp cannot)
laxray_layer_probe(policies laxray/bench/rollout.hpp cannot)
laxray_layer_probe(engine laxray/policies/policy.hpp cannot)
laxray_layer_probe(engine laxray/io/scene_io.hpp cannot)
laxray_layer_probe(base laxray/engine/scene.hpp cannot)
laxray_layer_probe(io laxray/bench/bench.hpp cannot)
laxray_layer_probe(harness laxray/tools/plan.hpp cannot)
laxray_layer_probe(perception laxray/policies/policy.hpp cannot)
laxray_layer_probe(perception laxray/policies/candidates.hpp cannot)
laxray_layer_probe(perception laxray/engine/scene.hpp cannot)
laxray_layer_probe(perception laxray/io/json_util.hpp cannot)
laxray_layer_probe(base laxray/perception/occupancy.hpp cannot)
laxray_layer_probe(engine laxray/perception/perception.hpp cannot)
laxray_layer_probe(policies laxray/base/observation.hpp can)
laxray_layer_probe(policies laxray/perception/occupancy.hpp can)
laxray_layer_probe(perception laxray/base/observation.hpp can)
laxray_layer_probe(harness laxray/engine/env.hpp can)
laxray_layer_probe(policies laxray/privileged/optimal.hpp cannot)
laxray_layer_probe(privileged laxray/bench/rollout.hpp cannot)
laxray_layer_probe(harness laxray/privileged/optimal.hpp can)
