# The Python package cpmsim (pybind11): build/python/cpmsim holds it importable
# (PYTHONPATH=build/python), cmake --install puts it in CPMSIM_PYTHON_INSTALL_DIR.
#
# Python is Debian's /usr/bin/python3 when it exists (python3-dev, python3-numpy, pybind11-dev
# are built for it; a python3 earlier on the PATH, e.g. pyenv's, may lack numpy), else the first
# one with the Development.Module and NumPy components. Set Python3_EXECUTABLE to choose.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python of the bindings")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
set(_cpmsim_python_found OFF)
if(Python3_FOUND AND pybind11_FOUND)
  set(_cpmsim_python_found ON)
endif()
# A sanitized build (scripts/sanitize.sh, the fuzzers) leaves the bindings out by default: an
# extension built with AddressSanitizer cannot load into Debian's uninstrumented Python (ASan's
# runtime must come first), so its tests could only fail there.
set(_cpmsim_python_default ${_cpmsim_python_found})
if(CPMSIM_SANITIZE OR CPMSIM_BUILD_FUZZERS)
  set(_cpmsim_python_default OFF)
endif()
option(CPMSIM_WITH_PYTHON "Build the Python bindings (default: ON when pybind11 and Python 3 with numpy are found, OFF in a sanitized build)"
       ${_cpmsim_python_default})
message(STATUS "cpmsim: CPMSIM_WITH_PYTHON=${CPMSIM_WITH_PYTHON} (Python ${Python3_VERSION} "
               "${Python3_EXECUTABLE}, numpy ${Python3_NumPy_VERSION}, pybind11 ${pybind11_VERSION})")
if(NOT CPMSIM_WITH_PYTHON)
  return()
endif()
if(NOT _cpmsim_python_found)
  message(FATAL_ERROR "CPMSIM_WITH_PYTHON=ON but pybind11 or Python 3 with numpy was not found "
                      "(apt-get install pybind11-dev python3-dev python3-numpy)")
endif()

set(CPMSIM_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/cpmsim)
pybind11_add_module(cpmsim_python
  src/module.cpp
  src/bind_model.cpp
  src/bind_simulation.cpp
  src/bind_studies.cpp
  src/bind_sweeps.cpp
  src/scenario_text.cpp)
target_link_libraries(cpmsim_python PRIVATE cpmsim::cpmsim fmt::fmt tomlplusplus::tomlplusplus)
target_compile_options(cpmsim_python PRIVATE -Wall -Wextra)
set_target_properties(cpmsim_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${CPMSIM_PYTHON_PACKAGE_DIR})
# The package's Python files beside the module (copied again when they change).
set(CPMSIM_PYTHON_FILES cpmsim/__init__.py cpmsim/results.py cpmsim/py.typed)
foreach(file IN LISTS CPMSIM_PYTHON_FILES)
  configure_file(${file} ${CMAKE_BINARY_DIR}/python/${file} COPYONLY)
endforeach()
# The module's type stubs, cpmsim/_core.pyi, made by mypy's stubgen from the built module (its
# pybind11 signatures) after each build; with py.typed, type checkers read them.
find_program(CPMSIM_STUBGEN stubgen DOC "mypy's stubgen, which writes cpmsim/_core.pyi")
if(CPMSIM_STUBGEN)
  add_custom_command(TARGET cpmsim_python POST_BUILD
                     COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python
                             ${CPMSIM_STUBGEN} -q -m cpmsim._core -o ${CMAKE_BINARY_DIR}/python
                     COMMENT "stubgen: python/cpmsim/_core.pyi" VERBATIM)
  set(_cpmsim_python_stubs ${CPMSIM_PYTHON_PACKAGE_DIR}/_core.pyi)
else()
  message(STATUS "cpmsim: no stubgen (apt-get install mypy): the Python package has no type stubs")
endif()

# Installed for the Debian layout: <prefix>/lib/python3/dist-packages for prefix /usr (Debian's
# own packages), else <prefix>/lib/python3.X/dist-packages (on Debian's sys.path for /usr/local).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_cpmsim_python_dir lib/python3/dist-packages)
else()
  set(_cpmsim_python_dir lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(CPMSIM_PYTHON_INSTALL_DIR ${_cpmsim_python_dir} CACHE STRING
    "Where cmake --install puts the Python package cpmsim (relative to the prefix)")
install(TARGETS cpmsim_python LIBRARY DESTINATION ${CPMSIM_PYTHON_INSTALL_DIR}/cpmsim)
install(FILES ${CPMSIM_PYTHON_FILES} ${_cpmsim_python_stubs}
        DESTINATION ${CPMSIM_PYTHON_INSTALL_DIR}/cpmsim)

# pytest (test/python) and the examples (examples/python), with the build's package.
if(CPMSIM_BUILD_TESTS)
  # The tests compare with the CLI's JSON (CPMSIM_CLI) when it is built.
  set(_cpmsim_python_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "MPLBACKEND=Agg"
      "CPMSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "CPMSIM_BUILD_DIR=${CMAKE_BINARY_DIR}"
      "CPMSIM_PYTHON_INSTALL_DIR=${CPMSIM_PYTHON_INSTALL_DIR}")
  if(TARGET cpmsim_cli)
    list(APPEND _cpmsim_python_env "CPMSIM_CLI=$<TARGET_FILE:cpmsim_cli>")
  endif()
  add_test(NAME python_pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/test/python)
  add_test(NAME python_example_table3
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/01_table3_figures.py
                   --out ${CMAKE_BINARY_DIR}/python-examples)
  add_test(NAME python_example_payload
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/02_payload_sweep.py
                   --out ${CMAKE_BINARY_DIR}/python-examples)
  set_tests_properties(python_pytest python_example_table3 python_example_payload PROPERTIES
                       ENVIRONMENT "${_cpmsim_python_env}" TIMEOUT 600
                       LABELS python)
  # pip install and the wheel from this checkout, offline, reusing this build (test/python/
  # package_test.sh); mypy on the examples against the stubs. Needs stubgen, mypy, the CLI.
  if(TARGET cpmsim_cli AND CPMSIM_STUBGEN)
    add_test(NAME python_package
             COMMAND bash ${PROJECT_SOURCE_DIR}/test/python/package_test.sh ${PROJECT_SOURCE_DIR}
                     ${CMAKE_BINARY_DIR} $<TARGET_FILE:cpmsim_cli>)
    # Its `cmake --build --target cpmsim_python` in this build folder relinks _core.so when a
    # source changed since the build (an edit during a ctest run): the module's other users then
    # read a half-written file ("file too short"). The lock keeps them apart.
    set_tests_properties(python_package PROPERTIES TIMEOUT 300 LABELS python)
    set_tests_properties(python_package python_pytest python_example_table3 python_example_payload
                         PROPERTIES RESOURCE_LOCK cpmsim_python_module)
  endif()
endif()
