# cmake --install: the layer libraries, their public headers under include/laxray/<layer>/,
# the `laxray` command, the models, the Python package (python/CMakeLists.txt), and a package config so that find_package(laxray) gives laxray::laxray
# (and laxray::base ... laxray::tools, one per layer).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(LAXRAY_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/laxray)
install(TARGETS laxray_base laxray_engine laxray_perception laxray_policies laxray_io laxray_privileged laxray_harness laxray_tools
                laxray_sdk
        EXPORT laxrayTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS laxray RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The public headers, under include/laxray/<layer>/: base, engine, perception and policies whole
# (but the engine-internal *_detail.hpp, which include Embree, and the built-in policies' own
# policy_common.hpp; an outside policy builds on search_memory.hpp), and the
# bench's configuration and runner. None of them includes a third-party header (nlohmann,
# CLI11, Embree, OpenCV; the install_headers test checks each one); the io, harness and tools
# headers, whose interfaces are JSON, stay inside (their libraries are installed and linked).
foreach(layer base engine perception policies)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${layer} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/laxray
          FILES_MATCHING PATTERN "*.hpp" PATTERN "*_detail.hpp" EXCLUDE
          PATTERN "policy_common.hpp" EXCLUDE)
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/bench/bench_config.hpp ${PROJECT_SOURCE_DIR}/bench/bench_api.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/laxray/bench)
# the learned perception's model, for FcnModel(path) in outside projects
install(FILES ${PROJECT_SOURCE_DIR}/models/fcn.onnx ${PROJECT_SOURCE_DIR}/models/fcn.json
        DESTINATION ${CMAKE_INSTALL_DATADIR}/laxray/models)
install(EXPORT laxrayTargets NAMESPACE laxray:: DESTINATION ${LAXRAY_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/laxrayConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/laxrayConfig.cmake
                              INSTALL_DESTINATION ${LAXRAY_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/laxrayConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/laxrayConfig.cmake
              ${PROJECT_BINARY_DIR}/laxrayConfigVersion.cmake
        DESTINATION ${LAXRAY_CMAKE_DIR})
