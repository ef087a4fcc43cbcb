# cmake --install: the layer libraries, the public headers under include/laxray/<layer>/ (the
# list below), the `laxray` command, the models, the Python package (python/CMakeLists.txt),
# and a package config so that find_package(laxray) gives laxray::laxray
# (and laxray::base ... laxray::tools, one per layer).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(LAXRAY_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/laxray)
install(TARGETS laxray_base laxray_engine laxray_perception laxray_policies laxray_io laxray_privileged laxray_harness laxray_tools
                laxray_sdk
        EXPORT laxrayTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS laxray RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The public headers (docs/architecture.md, "The installed headers"): what an outside project
# builds on, each for a reason: the simulator (Env, BatchEnv), the policy interface and its
# registry (and search_memory.hpp, the paper's policies' steps for a new policy), the
# perceptions (the oracle, the FCN and the controlled errors over either; loading the FCN from
# its files, io/fcn_model_card.hpp), and the bench (its configuration and its runner).
set(LAXRAY_PUBLIC_HEADERS
    engine/env.hpp engine/batch_env.hpp
    policies/policy.hpp policies/search_memory.hpp
    perception/perception.hpp perception/fcn_perception.hpp perception/perception_error.hpp
    io/fcn_model_card.hpp
    bench/bench_api.hpp bench/bench_config.hpp)
# ... and only what they include, because they include it (the types of their members and
# arguments: the scene, the option structs of PolicyOptions and BenchConfig, the occupancy
# distribution); not to be built on apart from them. Nothing else of the tree is installed: the
# internals (perception/net_input.hpp, consistency_update.hpp, the renderer, io's JSON, the
# harness) stay inside, their libraries installed and linked.
set(LAXRAY_SUPPORT_HEADERS
    base/action.hpp base/camera.hpp base/empty_depth_cache.hpp base/error.hpp base/geometry.hpp
    base/object_prior.hpp base/observation.hpp base/options.hpp base/rng.hpp base/shelf.hpp
    base/suction.hpp
    bench/step_counting.hpp
    engine/generator.hpp engine/noise.hpp engine/pick_place.hpp engine/push.hpp engine/scene.hpp
    perception/column_coverage.hpp perception/consistency.hpp perception/objects.hpp
    perception/occupancy.hpp perception/pose_grid.hpp
    policies/belief.hpp policies/candidates.hpp policies/policy_gupta.hpp policies/history.hpp
    policies/lookahead.hpp policies/policy_random.hpp policies/policy_optimal.hpp
    policies/unveil.hpp policies/policy_belief.hpp policies/policy_der.hpp policies/policy_unveil.hpp
    policies/policy_darss.hpp policies/policy_mctsss.hpp policies/pick_place_options.hpp)
set(LAXRAY_INSTALLED_HEADERS ${LAXRAY_PUBLIC_HEADERS} ${LAXRAY_SUPPORT_HEADERS})
# the set is closed: an installed header that includes a project header which is not installed
# would not compile in an outside project, so configuring stops here naming both (the
# example_cpp_policy test then compiles each installed header alone against the install)
foreach(h ${LAXRAY_INSTALLED_HEADERS})
  if(NOT EXISTS ${PROJECT_SOURCE_DIR}/${h})
    message(FATAL_ERROR "cmake/laxray_install.cmake lists ${h}, which does not exist")
  endif()
  file(STRINGS ${PROJECT_SOURCE_DIR}/${h} includes REGEX "^#include [<\"]laxray/")
  foreach(line ${includes})
    string(REGEX REPLACE "^#include [<\"]laxray/([^>\"]+)[>\"].*" "\\1" dep "${line}")
    if(NOT dep IN_LIST LAXRAY_INSTALLED_HEADERS)
      message(FATAL_ERROR "installed header ${h} includes laxray/${dep}, which is not installed: "
                          "add it to LAXRAY_SUPPORT_HEADERS (cmake/laxray_install.cmake) or drop "
                          "the include")
    endif()
  endforeach()
endforeach()
foreach(h ${LAXRAY_INSTALLED_HEADERS})
  get_filename_component(dir ${h} DIRECTORY)
  install(FILES ${PROJECT_SOURCE_DIR}/${h} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/laxray/${dir})
endforeach()
# the list the install tests compare the installed tree with (tests/example_cpp_policy.cmake)
string(REPLACE ";" "\n" _laxray_header_lines "${LAXRAY_INSTALLED_HEADERS}")
file(WRITE ${PROJECT_BINARY_DIR}/installed_headers.txt "${_laxray_header_lines}\n")
# the learned perception's model, for FcnModel(path) in outside projects
install(FILES ${PROJECT_SOURCE_DIR}/models/fcn.onnx ${PROJECT_SOURCE_DIR}/models/fcn.json
        DESTINATION ${CMAKE_INSTALL_DATADIR}/laxray/models)
install(EXPORT laxrayTargets NAMESPACE laxray:: DESTINATION ${LAXRAY_CMAKE_DIR})
# laxray_MODELS_DIR in the package: where an outside project finds models/fcn.onnx (and its card)
set(LAXRAY_MODELS_DIR ${CMAKE_INSTALL_DATADIR}/laxray/models)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/laxrayConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/laxrayConfig.cmake
                              INSTALL_DESTINATION ${LAXRAY_CMAKE_DIR}
                              PATH_VARS LAXRAY_MODELS_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/laxrayConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/laxrayConfig.cmake
              ${PROJECT_BINARY_DIR}/laxrayConfigVersion.cmake
        DESTINATION ${LAXRAY_CMAKE_DIR})
