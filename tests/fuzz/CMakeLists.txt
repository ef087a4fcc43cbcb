# libFuzzer targets (LAXRAY_FUZZ=ON, clang only): every layer is built with
# -fsanitize=fuzzer-no-link,address,undefined (top-level CMakeLists.txt), each target links
# -fsanitize=fuzzer. Run them with scripts/fuzz; the seed corpora are in corpus/<target>/.
foreach(target fuzz_scene fuzz_png fuzz_npy fuzz_result fuzz_scenario)
  add_executable(${target} ${target}.cpp)
  # the result and scenario loaders are the harness's (bench/)
  if(target MATCHES "fuzz_result|fuzz_scenario")
    target_link_libraries(${target} PRIVATE laxray_harness)
  else()
    target_link_libraries(${target} PRIVATE laxray_io)
  endif()
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer -Wall -Wextra)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
