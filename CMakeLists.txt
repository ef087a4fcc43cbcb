cmake_minimum_required(VERSION 3.18)
project(laxray VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# results are the same on every machine (docs/determinism.md): no fused multiply-add that a
# compiler may or may not form (GCC contracts by default where the target has FMA, as aarch64
# does), no fast-math
add_compile_options(-ffp-contract=off)

option(LAXRAY_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(LAXRAY_BENCHMARKS "Build the Google Benchmark suite" ON)
if(LAXRAY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets (tests/fuzz, run by scripts/fuzz): clang only; everything is instrumented
# for coverage + ASan + UBSan, the targets link libFuzzer's main
option(LAXRAY_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
if(LAXRAY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LAXRAY_FUZZ needs clang (scripts/fuzz configures it)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# the Python module (python/, pybind11): every layer is then position-independent code so the
# module can link the static libraries; off in the fuzzing build (in the sanitizer build only
# the misuse tests run, python/CMakeLists.txt)
option(LAXRAY_PYTHON "Build the Python module laxray (python/, pybind11 + NumPy)" ON)
if(LAXRAY_FUZZ)
  set(LAXRAY_PYTHON OFF)
endif()
if(LAXRAY_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  # Debian's interpreter has pybind11, NumPy and pytest; the PATH's first python3 may not
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
endif()

find_package(embree 3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(ZLIB REQUIRED)
# OpenCV DNN is the ONNX runtime of the learned perception. Debian's -dev packages of the
# modules used (libopencv-{core,dnn,imgproc}-dev) ship no CMake config (libopencv-dev, which
# does, pulls every module), so the headers and libraries are found directly.
find_path(OPENCV_INCLUDE_DIR opencv2/dnn.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(OPENCV_CORE_LIBRARY opencv_core REQUIRED)
find_library(OPENCV_DNN_LIBRARY opencv_dnn REQUIRED)
find_library(OPENCV_IMGPROC_LIBRARY opencv_imgproc REQUIRED)

# One static library per layer, each linking only the layers below it. A layer's headers are
# reachable only through its target (include roots under build/include/<target>/ that hold a
# link to the one folder), so an include the graph does not allow fails to build:
#   laxray_base      base/      shared types: geometry, shelf, camera, observation, rng, error
#   laxray_engine    engine/    the simulator (base; Embree private); no file I/O, no JSON
#   laxray_perception perception/ P_t from observations: the oracle, the FCN, segmentation,
#                    pose fitting, DER's predicted observation (base; OpenCV private)
#   laxray_policies  policies/  decisions from observations and P_t, the registry (perception)
#   laxray_io        io/        file formats and JSON (engine, policies; nlohmann::json)
#   laxray_privileged privileged/ what reads the hidden state: the optimum, the reference oracle,
#                    the true-state ablation hooks (engine, policies)
#   laxray_harness   bench/     rollout loop, Table I runner, statistics, merge (io, privileged)
#   laxray_tools     tools/     dataset, plan, report, plots (harness); tools/cli = `laxray`
include(cmake/laxray_layers.cmake)
laxray_layer(laxray_base base)
laxray_layer(laxray_engine engine)
target_link_libraries(laxray_engine PUBLIC laxray_base PRIVATE embree OpenMP::OpenMP_CXX)
# one imported target for the three libraries: an installed laxray::perception then names it, and
# laxrayConfig.cmake defines it again on the user's machine (no absolute paths exported)
add_library(LaxrayOpenCV::opencv INTERFACE IMPORTED)
set_target_properties(LaxrayOpenCV::opencv PROPERTIES INTERFACE_LINK_LIBRARIES
  "${OPENCV_DNN_LIBRARY};${OPENCV_IMGPROC_LIBRARY};${OPENCV_CORE_LIBRARY}")
laxray_layer(laxray_perception perception)
target_link_libraries(laxray_perception PUBLIC laxray_base PRIVATE LaxrayOpenCV::opencv)
laxray_layer(laxray_policies policies)
target_link_libraries(laxray_policies PUBLIC laxray_perception laxray_base)
target_include_directories(laxray_perception SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
laxray_layer(laxray_io io)
target_link_libraries(laxray_io PUBLIC laxray_engine laxray_policies nlohmann_json::nlohmann_json
                      PRIVATE ZLIB::ZLIB)
# the privileged references: the optimum, the reference oracle, the true-state ablation hooks
# (they read the simulator's hidden state; no policy can link them)
laxray_layer(laxray_privileged privileged)
target_link_libraries(laxray_privileged PUBLIC laxray_engine laxray_policies)
laxray_layer(laxray_harness bench)
target_link_libraries(laxray_harness PUBLIC laxray_io laxray_privileged PRIVATE OpenMP::OpenMP_CXX)

# the report page (tools/report_assets/) is compiled into the library: a report needs no
# source tree; regenerated at build time whenever one of its files changes
set(LAXRAY_REPORT_ASSETS index.html report.css report.js)
set(LAXRAY_REPORT_ASSETS_CPP ${CMAKE_BINARY_DIR}/generated/report_assets.cpp)
list(TRANSFORM LAXRAY_REPORT_ASSETS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/tools/report_assets/
     OUTPUT_VARIABLE LAXRAY_REPORT_ASSET_FILES)
string(REPLACE ";" "," LAXRAY_REPORT_ASSET_NAMES "${LAXRAY_REPORT_ASSETS}")
add_custom_command(
  OUTPUT ${LAXRAY_REPORT_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${LAXRAY_REPORT_ASSETS_CPP}
          -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/tools/report_assets
          -DFILES=${LAXRAY_REPORT_ASSET_NAMES}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/report_assets/embed.cmake
  DEPENDS ${LAXRAY_REPORT_ASSET_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/tools/report_assets/embed.cmake
  COMMENT "Embedding the report page")
laxray_layer(laxray_tools tools ${LAXRAY_REPORT_ASSETS_CPP})
# CGAL (header-only; GMP and MPFR) in one translation unit: tools/random_footprints.cpp
find_package(CGAL REQUIRED)
target_link_libraries(laxray_tools PUBLIC laxray_harness PRIVATE OpenMP::OpenMP_CXX CGAL::CGAL)

# the command-line tool: build/laxray
file(GLOB LAXRAY_CLI_SOURCES CONFIGURE_DEPENDS tools/cli/*.cpp)
add_executable(laxray ${LAXRAY_CLI_SOURCES})
target_link_libraries(laxray PRIVATE laxray_tools)
target_compile_options(laxray PRIVATE -Wall -Wextra)
set_target_properties(laxray PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# the whole library as one target for outside projects: laxray::laxray (find_package(laxray))
add_library(laxray_sdk INTERFACE)
target_link_libraries(laxray_sdk INTERFACE laxray_tools)
set_target_properties(laxray_base PROPERTIES EXPORT_NAME base)
set_target_properties(laxray_engine PROPERTIES EXPORT_NAME engine)
set_target_properties(laxray_perception PROPERTIES EXPORT_NAME perception)
set_target_properties(laxray_policies PROPERTIES EXPORT_NAME policies)
set_target_properties(laxray_io PROPERTIES EXPORT_NAME io)
set_target_properties(laxray_privileged PROPERTIES EXPORT_NAME privileged)
set_target_properties(laxray_harness PROPERTIES EXPORT_NAME harness)
set_target_properties(laxray_tools PROPERTIES EXPORT_NAME tools)
set_target_properties(laxray_sdk PROPERTIES EXPORT_NAME laxray)
include(cmake/laxray_install.cmake)

enable_testing()
if(LAXRAY_PYTHON)
  add_subdirectory(python)
endif()
add_subdirectory(tests)
if(LAXRAY_BENCHMARKS)
  add_subdirectory(bench/perf)
endif()
if(LAXRAY_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
