# libFuzzer targets (LAXRAY_FUZZ=ON, clang only): every layer is built with
# -fsanitize=fuzzer-no-link,address,undefined (top-level CMakeLists.txt), each target links
# -fsanitize=fuzzer. Run them with scripts/fuzz; the seed corpora are in corpus/<target>/.
foreach(target fuzz_scene fuzz_png fuzz_npy)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE laxray_io)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer -Wall -Wextra)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
