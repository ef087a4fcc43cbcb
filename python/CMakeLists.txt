# The Python package `laxray` (python/laxray/*.py over the compiled core laxray._core), laid out
# in the build tree as an importable package: PYTHONPATH=build/python. `cmake --install` and
# `pip install .` (setup.py drives this file) install the same folder.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development NumPy)
find_package(pybind11 CONFIG REQUIRED)
set(LAXRAY_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/laxray)
file(GLOB py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(laxray_python MODULE NO_EXTRAS ${py_sources})
set_target_properties(laxray_python PROPERTIES OUTPUT_NAME _core
                                               LIBRARY_OUTPUT_DIRECTORY ${LAXRAY_PACKAGE_DIR})
target_link_libraries(laxray_python PRIVATE laxray_tools OpenMP::OpenMP_CXX)
target_compile_options(laxray_python PRIVATE -Wall -Wextra)

# the package's Python files, stubs and the bundled model, copied beside the core (copied again
# whenever one of them changes: configure_file makes each a configure dependency)
file(GLOB py_package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/laxray/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/laxray/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/laxray/py.typed)
set(py_package_outputs)
foreach(f ${py_package_files})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${LAXRAY_PACKAGE_DIR}/${name} COPYONLY)
  list(APPEND py_package_outputs ${LAXRAY_PACKAGE_DIR}/${name})
endforeach()
foreach(f fcn.onnx fcn.json)
  configure_file(${PROJECT_SOURCE_DIR}/models/${f} ${LAXRAY_PACKAGE_DIR}/models/${f} COPYONLY)
endforeach()

# installed: <prefix>/<LAXRAY_PYTHON_INSTALL_DIR>/laxray (component "python"; setup.py installs
# only this component into its build folder)
set(LAXRAY_PYTHON_INSTALL_DIR
    ${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages
    CACHE STRING "where cmake --install puts the Python package (relative: under the prefix)")
install(TARGETS laxray_python LIBRARY DESTINATION ${LAXRAY_PYTHON_INSTALL_DIR}/laxray
        COMPONENT python)
install(FILES ${py_package_outputs} DESTINATION ${LAXRAY_PYTHON_INSTALL_DIR}/laxray
        COMPONENT python)
install(DIRECTORY ${LAXRAY_PACKAGE_DIR}/models DESTINATION ${LAXRAY_PYTHON_INSTALL_DIR}/laxray
        COMPONENT python)

# Under AddressSanitizer (scripts/test-sanitize) the misuse cases only: the interpreter is not
# instrumented, so the ASan runtime is preloaded, with libstdc++ (ASan's __cxa_throw interceptor
# needs it loaded first, or the first C++ exception aborts), and Python's own allocations are
# not leaks
if(LAXRAY_SANITIZE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE asan_lib OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                  OUTPUT_VARIABLE stdcxx_lib OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(asan_runtime "${asan_lib}:${stdcxx_lib}")
  add_test(NAME python_misuse_asan
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_misuse.py)
  set_tests_properties(python_misuse_asan PROPERTIES
    TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;LAXRAY_SOURCE_DIR=${PROJECT_SOURCE_DIR};LD_PRELOAD=${asan_runtime};ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  return()
endif()

# pytest (Debian's interpreter): the module, the example policy, the CLI's trace hashes
add_test(NAME python_tests
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/tests)
set_tests_properties(python_tests PROPERTIES
  TIMEOUT 300
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;LAXRAY_CLI=$<TARGET_FILE:laxray>;LAXRAY_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

# the Python / CLI throughput record (bench/perf/python_batchenv.py), small: it must run and
# give the CLI's rollouts; the recorded ratio is in results/bench_python.md
add_test(NAME python_batchenv_record
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/perf/python_batchenv.py
                 $<TARGET_FILE:laxray> --threads 2 --scenes 3)
set_tests_properties(python_batchenv_record PROPERTIES
  TIMEOUT 120 ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")

# pip install into a fresh virtual environment, then the package from another folder
add_test(NAME python_pip_install
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/pip_install.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${Python3_EXECUTABLE})
set_tests_properties(python_pip_install PROPERTIES TIMEOUT 300 RESOURCE_LOCK build_tree
                     PASS_REGULAR_EXPRESSION "pip install ok")
