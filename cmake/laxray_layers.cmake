# laxray_layer(<target> <folder> [extra sources...]): a static library of <folder>/*.cpp whose
# headers other targets reach only by linking it. Its include root build/include/<target>/
# holds one link, laxray/<folder> -> the source folder, so "laxray/<folder>/x.hpp" resolves
# there and nowhere else (the source root itself is on no layer's include path). Installed, the
# headers keep that path: <prefix>/include/laxray/<folder>/x.hpp.
function(laxray_layer target folder)
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${folder}/*.cpp)
  add_library(${target} STATIC ${sources} ${ARGN})
  set(root ${PROJECT_BINARY_DIR}/include/${target})
  file(MAKE_DIRECTORY ${root}/laxray)
  if(NOT EXISTS ${root}/laxray/${folder})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${root}/laxray/${folder} SYMBOLIC)
  endif()
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${root}>
                                              $<INSTALL_INTERFACE:include>)
  target_compile_definitions(${target} PUBLIC LAXRAY_VERSION="${PROJECT_VERSION}"
                             PRIVATE LAXRAY_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
  target_compile_options(${target} PRIVATE -Wall -Wextra)
endfunction()
