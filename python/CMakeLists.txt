# the Python module: build/laxray.<abi>.so, imported with PYTHONPATH=build
find_package(Python3 REQUIRED COMPONENTS Interpreter Development NumPy)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(laxray_python MODULE NO_EXTRAS laxray_module.cpp py_types.cpp py_env.cpp
                    py_policies.cpp py_bench.cpp)
set_target_properties(laxray_python PROPERTIES OUTPUT_NAME laxray
                                               LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(laxray_python PRIVATE laxray_tools OpenMP::OpenMP_CXX)
target_compile_options(laxray_python PRIVATE -Wall -Wextra)

# pytest (Debian's interpreter): the module, the example policy, the CLI's trace hashes
add_test(NAME python_tests
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/tests)
set_tests_properties(python_tests PROPERTIES
  TIMEOUT 300
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR};LAXRAY_CLI=$<TARGET_FILE:laxray>;LAXRAY_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

# the Python / CLI throughput record (bench/perf/python_batchenv.py), small: it must run and
# give the CLI's rollouts; the recorded ratio is in results/bench_python.md
add_test(NAME python_batchenv_record
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/perf/python_batchenv.py
                 $<TARGET_FILE:laxray> --threads 2 --scenes 3)
set_tests_properties(python_batchenv_record PROPERTIES
  TIMEOUT 120 ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}")
