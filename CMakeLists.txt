cmake_minimum_required(VERSION 3.18)
project(laxray VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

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

# Policies and perception decide from observations only: they may use the engine's geometry,
# camera and image code but never the simulator's state, pushes, renderer or generator.
file(GLOB_RECURSE LAXRAY_POLICY_FILES CONFIGURE_DEPENDS policies/*.hpp policies/*.cpp)
foreach(f ${LAXRAY_POLICY_FILES})
  file(STRINGS ${f} forbidden REGEX "#include \"engine/(scene|scene_io|push|renderer|generator|rollout)[.]hpp\"")
  if(forbidden)
    message(FATAL_ERROR "${f} includes simulator state (${forbidden}): policies see observations only")
  endif()
endforeach()

# engine + policies: one static library; every .cpp below engine/ (except the CLI) and policies/
file(GLOB LAXRAY_CORE_SOURCES CONFIGURE_DEPENDS engine/*.cpp policies/*.cpp)
list(FILTER LAXRAY_CORE_SOURCES EXCLUDE REGEX ".*_cgal\\.cpp$")
# the report page (engine/report_assets/) is compiled into the library: a report needs no
# source tree; regenerated at build time whenever one of its files changes
set(LAXRAY_REPORT_ASSETS index.html report.css report.js)
set(LAXRAY_REPORT_ASSETS_CPP ${CMAKE_BINARY_DIR}/generated/report_assets.cpp)
list(TRANSFORM LAXRAY_REPORT_ASSETS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/engine/report_assets/
     OUTPUT_VARIABLE LAXRAY_REPORT_ASSET_FILES)
string(REPLACE ";" "," LAXRAY_REPORT_ASSET_NAMES "${LAXRAY_REPORT_ASSETS}")
add_custom_command(
  OUTPUT ${LAXRAY_REPORT_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${LAXRAY_REPORT_ASSETS_CPP}
          -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/engine/report_assets
          -DFILES=${LAXRAY_REPORT_ASSET_NAMES}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/engine/report_assets/embed.cmake
  DEPENDS ${LAXRAY_REPORT_ASSET_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/engine/report_assets/embed.cmake
  COMMENT "Embedding the report page")
list(APPEND LAXRAY_CORE_SOURCES ${LAXRAY_REPORT_ASSETS_CPP})

add_library(laxray_core STATIC ${LAXRAY_CORE_SOURCES})
target_include_directories(laxray_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(laxray_core PUBLIC LAXRAY_VERSION="${PROJECT_VERSION}")
target_link_libraries(laxray_core PUBLIC embree Eigen3::Eigen nlohmann_json::nlohmann_json
                                         OpenMP::OpenMP_CXX ZLIB::ZLIB ${OPENCV_DNN_LIBRARY}
                                         ${OPENCV_IMGPROC_LIBRARY} ${OPENCV_CORE_LIBRARY})
target_include_directories(laxray_core SYSTEM PUBLIC ${OPENCV_INCLUDE_DIR})
target_compile_options(laxray_core PRIVATE -Wall -Wextra)

# the command-line tool: build/laxray
file(GLOB LAXRAY_CLI_SOURCES CONFIGURE_DEPENDS engine/cli/*.cpp)
add_executable(laxray ${LAXRAY_CLI_SOURCES})
target_link_libraries(laxray PRIVATE laxray_core)
target_compile_options(laxray PRIVATE -Wall -Wextra)
set_target_properties(laxray PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

enable_testing()
add_subdirectory(tests)
if(LAXRAY_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(LAXRAY_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
