# cmake --install: the layer libraries, their headers under include/laxray/<layer>/, the
# `laxray` command, and a package config so that find_package(laxray) gives laxray::laxray
# (and laxray::base ... laxray::tools, one per layer).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(LAXRAY_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/laxray)
install(TARGETS laxray_base laxray_engine laxray_policies laxray_io laxray_harness laxray_tools
                laxray_sdk
        EXPORT laxrayTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS laxray RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(layer base engine policies io bench tools)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${layer} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/laxray
          FILES_MATCHING PATTERN "*.hpp" PATTERN "perf" EXCLUDE)
endforeach()
install(EXPORT laxrayTargets NAMESPACE laxray:: DESTINATION ${LAXRAY_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/laxrayConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/laxrayConfig.cmake
                              INSTALL_DESTINATION ${LAXRAY_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/laxrayConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/laxrayConfig.cmake
              ${PROJECT_BINARY_DIR}/laxrayConfigVersion.cmake
        DESTINATION ${LAXRAY_CMAKE_DIR})
