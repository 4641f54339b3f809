cmake_minimum_required(VERSION 3.16)
project(cpmsim VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Model, control and simulation of the 3-PRRR Cartesian Parallel Manipulator")

option(CPMSIM_BUILD_TESTS "Build the tests" ON)
option(CPMSIM_BUILD_EXAMPLES "Build the examples" ON)
option(CPMSIM_BUILD_CLI "Build the cpmsim command-line tool" ON)
option(CPMSIM_BUILD_BENCHMARKS "Build the Google Benchmark suite (bench/)" ON)
option(CPMSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (scripts/sanitize.sh)" OFF)
option(CPMSIM_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/, sanitized; needs clang (scripts/fuzz.sh)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)

# Instrumented builds: every target compiled and linked with ASan + UBSan (UB aborts); fuzzer
# builds add libFuzzer's coverage instrumentation.
if(CPMSIM_SANITIZE OR CPMSIM_BUILD_FUZZERS)
  set(CPMSIM_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
                             -fno-omit-frame-pointer)
  add_compile_options(${CPMSIM_SANITIZER_FLAGS})
  add_link_options(${CPMSIM_SANITIZER_FLAGS})
  # They compile the TOML parser from its headers instead of linking Debian's shared
  # libtomlplusplus, so that the sanitizers and the fuzzer see into it; find_package keeps an
  # existing target of this name. Its internal asserts are off, as in the Release library
  # (toml++ 3.3.0 asserts on some malformed headers, e.g. "[\x0e]", that it then reports as parse
  # errors; its NDEBUG form, __builtin_assume under clang, would make them undefined behaviour).
  add_library(tomlplusplus::tomlplusplus INTERFACE IMPORTED)
  target_compile_definitions(tomlplusplus::tomlplusplus INTERFACE TOML_HEADER_ONLY=1)
  target_compile_options(tomlplusplus::tomlplusplus INTERFACE "-DTOML_ASSERT(expr)=(void)0")
endif()
if(CPMSIM_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CPMSIM_BUILD_FUZZERS needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(NLopt REQUIRED)
find_package(Threads REQUIRED)
# MuJoCo (Debian: libmujoco-dev) for `cpmsim validate` and `--plant mujoco`; export-mjcf needs none.
find_package(mujoco QUIET)
if(mujoco_FOUND)
  # Debian's libmujoco-dev 2.2.2 lists /usr/include/libqhull_r/ (package libqhull-dev) among its
  # include folders; without it every target linking MuJoCo fails to generate.
  get_target_property(_cpmsim_mujoco_dirs mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  foreach(_dir IN LISTS _cpmsim_mujoco_dirs)
    if(NOT EXISTS "${_dir}")
      message(WARNING "MuJoCo's include folder ${_dir} is missing (Debian: apt-get install "
                      "libqhull-dev); building without MuJoCo")
      set(mujoco_FOUND FALSE)
    endif()
  endforeach()
endif()
option(CPMSIM_WITH_MUJOCO "Build the MuJoCo cross-validation (default: ON when MuJoCo is found)"
       ${mujoco_FOUND})
message(STATUS "cpmsim: CPMSIM_WITH_MUJOCO=${CPMSIM_WITH_MUJOCO} (MuJoCo ${mujoco_VERSION})")

add_library(cpmsim
  src/model/model.cpp
  src/kinematics/kinematics.cpp
  src/dynamics/dynamics.cpp
  src/trajectory/trajectory.cpp
  src/control/controller.cpp
  src/plant/mjcf.cpp
  src/plant/plant.cpp
  src/sim/simulation.cpp
  src/study/batch.cpp
  src/study/feasibility.cpp
  src/study/paper.cpp
  src/study/tuning.cpp
  src/study/warnings.cpp
  src/io/json.cpp
  src/io/output.cpp
  src/io/report.cpp
  src/io/scenario.cpp)
add_library(cpmsim::cpmsim ALIAS cpmsim)
target_compile_features(cpmsim PUBLIC cxx_std_17)
target_include_directories(cpmsim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cpmsim
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt tomlplusplus::tomlplusplus NLopt::nlopt Threads::Threads)
if(CPMSIM_WITH_MUJOCO)
  if(NOT mujoco_FOUND)
    message(FATAL_ERROR "CPMSIM_WITH_MUJOCO=ON but MuJoCo was not found (apt-get install libmujoco-dev)")
  endif()
  target_sources(cpmsim PRIVATE src/plant/mujoco_plant.cpp src/validation/mujoco_validation.cpp)
  target_link_libraries(cpmsim PRIVATE mujoco::mujoco)
  target_compile_definitions(cpmsim PUBLIC CPMSIM_WITH_MUJOCO=1)
endif()
target_compile_options(cpmsim PRIVATE -Wall -Wextra -Wpedantic)
# The library never reads errno, so sqrt compiles to one instruction without a check for a
# negative argument (the hot path checks its arguments itself).
set(CPMSIM_HOT_PATH_FLAGS -fno-math-errno)
target_compile_options(cpmsim PRIVATE ${CPMSIM_HOT_PATH_FLAGS})
set_target_properties(cpmsim PROPERTIES POSITION_INDEPENDENT_CODE ON)
include(cmake/report.cmake)

if(CPMSIM_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  add_executable(cpmsim_cli app/main.cpp app/commands.cpp app/study_commands.cpp
                            app/mujoco_commands.cpp)
  target_link_libraries(cpmsim_cli PRIVATE cpmsim::cpmsim CLI11::CLI11 fmt::fmt)
  target_compile_options(cpmsim_cli PRIVATE -Wall -Wextra -Wpedantic)
  # The tool is build/cpmsim, beside this file's build folder.
  set_target_properties(cpmsim_cli PROPERTIES OUTPUT_NAME cpmsim
                        RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  install(TARGETS cpmsim_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(CPMSIM_BUILD_EXAMPLES)
  add_executable(example_01_circle_tracking examples/01_circle_tracking.cpp)
  target_link_libraries(example_01_circle_tracking PRIVATE cpmsim::cpmsim)
  add_executable(example_02_custom_control_law examples/02_custom_control_law.cpp)
  target_link_libraries(example_02_custom_control_law PRIVATE cpmsim::cpmsim)
endif()

# Installation as a CMake package: find_package(cpmsim) gives cpmsim::cpmsim.
include(CMakePackageConfigHelpers)
install(TARGETS cpmsim EXPORT cpmsimTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/cpmsim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT cpmsimTargets NAMESPACE cpmsim:: FILE cpmsimTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cpmsim)
configure_package_config_file(cmake/cpmsimConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/cpmsimConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cpmsim)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cpmsimConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cpmsimConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/cpmsimConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cpmsim)

if(CPMSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()

# After the tests: bench/ adds a test of its tools.
if(CPMSIM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(CPMSIM_SANITIZE)
  # An instrumented libcpmsim.a needs the sanitizer runtimes wherever it is linked, installed too.
  target_link_options(cpmsim INTERFACE ${CPMSIM_SANITIZER_FLAGS})
endif()

if(CPMSIM_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
