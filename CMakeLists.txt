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
  # In the libraries (below), Eigen's small functions (coefficient access, expression
  # evaluators) always inlined: grown by the instrumentation, clang leaves them as calls, copying
  # every Vector3d through __asan_memcpy, and the instrumented tests ran 20-30 times slower than
  # in Release. Inlined, the same checks run about twice as fast (inverse dynamics under ASan +
  # UBSan: 83 ms against 159 ms for 2e5 calls, 17 ms in Release). Not in the tests and the tool,
  # where it would add a sixth to the build for little of the run time.
  set(CPMSIM_INSTRUMENTED_LIBRARY_DEFINITIONS "EIGEN_STRONG_INLINE=inline __attribute__((always_inline))")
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
  # On the library files a scenario's reading reaches only (below): the fuzzer needs the coverage
  # of the code it explores, not of the tests, the tool or the studies, which then build and run
  # faster in the same tree (scripts/sanitize.sh).
  set(CPMSIM_FUZZ_COVERAGE_FLAGS -fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(NLopt REQUIRED)
# pagmo's NSGA-II for the design study (study/design); libpagmo-dev.
find_package(pagmo REQUIRED)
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

# Three libraries, one a component of the CMake package (cmake/cpmsimConfig.cmake.in):
#   cpmsim::core    model, kinematics, dynamics, trajectory, control, the actuators, the plant
#                   interface and the analytic plant, the MJCF export and the closed loop
#                   (src/sim); needs Eigen and SLEEF's library (the friction's tanh and exp);
#   cpmsim::mujoco  the MuJoCo plant (MujocoPlant, plant/mujoco_plant.hpp) on top of core; needs
#                   MuJoCo (only when CPMSIM_WITH_MUJOCO);
#   cpmsim::cpmsim  all of it: the plant factory (plant_spec.hpp), studies, scenario files, JSON,
#                   outputs, reports and the MuJoCo validation; adds nlohmann_json, toml++, NLopt
#                   and fmt.
# fmt (messages): core and mujoco compile it from its headers (fmt::fmt-header-only, build
# interface only, about 4 s of compiler time a file), so that their users need neither fmt nor
# find_package(fmt); the whole library and the CLI link the shared libfmt, as before. Both forms
# are the same code of the same fmt (its functions sit in a namespace named after its version,
# fmt::v9 here, so another fmt version in a user's program stays apart).
set(CPMSIM_FMT_HEADER_ONLY $<BUILD_INTERFACE:fmt::fmt-header-only>)
if(CPMSIM_SANITIZE OR CPMSIM_BUILD_FUZZERS)
  # Instrumented, fmt's header-only form costs 9 s of compiler time a file (1 s linked): these
  # builds link the shared libfmt everywhere. Their installed package is no product (its core
  # then asks for fmt), so the package test is left to the Release build (test/CMakeLists.txt).
  set(CPMSIM_FMT_HEADER_ONLY fmt::fmt)
endif()
set(CPMSIM_LIBRARIES cpmsim_core cpmsim)

add_library(cpmsim_core
  src/numeric.cpp
  src/version.cpp
  src/model/model.cpp
  src/kinematics/kinematics.cpp
  src/dynamics/dynamics.cpp
  src/dynamics/joint_forces.cpp
  src/trajectory/trajectory.cpp
  src/control/controller.cpp
  src/control/anfis.cpp
  src/control/adaptive.cpp
  src/control/sliding_mode.cpp
  src/plant/actuators.cpp
  src/plant/analytic_plant.cpp
  src/dynamics/friction.cpp
  src/plant/mjcf.cpp
  src/plant/sensors.cpp
  src/identification/regressor.cpp
  src/sim/simulation.cpp
  src/sim/lanes.cpp
  src/sim/lane_kernel_scalar.cpp
  src/sim/moves.cpp
  src/sim/chattering.cpp
  src/sim/trace_joint_forces.cpp)
add_library(cpmsim::core ALIAS cpmsim_core)
# The lane engine's kernels (sim/lanes.hpp): one source, lane_kernel_impl.hpp, compiled once per
# width. Every kernel file without contraction of a * b + c into an FMA (GCC contracts by default
# once FMA is enabled, and -mavx512f enables it), so that the lanes round as the scalar loop,
# which the baseline flags compile without FMA. On x86-64 the AVX2 and AVX-512F kernels, each
# with its own instruction set alone (lanes.cpp picks one at run time with
# __builtin_cpu_supports); elsewhere the scalar kernel only. xsimd (Debian's libxsimd-dev 8.1) is
# a header-only build dependency of these files alone: the installed package does not need it.
set_property(SOURCE src/sim/lane_kernel_scalar.cpp APPEND PROPERTY COMPILE_OPTIONS -ffp-contract=off)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  find_path(CPMSIM_XSIMD_INCLUDE_DIR xsimd/xsimd.hpp)
  if(NOT CPMSIM_XSIMD_INCLUDE_DIR)
    message(FATAL_ERROR "xsimd not found (apt-get install libxsimd-dev): the lane engine's kernels need it")
  endif()
  target_sources(cpmsim_core PRIVATE src/sim/lane_kernel_avx2.cpp src/sim/lane_kernel_avx512.cpp)
  if(NOT CPMSIM_XSIMD_INCLUDE_DIR IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
    # (A system folder given again as -I would break <cmath>'s #include_next.)
    set_property(SOURCE src/sim/lane_kernel_avx2.cpp src/sim/lane_kernel_avx512.cpp
                 APPEND PROPERTY INCLUDE_DIRECTORIES ${CPMSIM_XSIMD_INCLUDE_DIR})
  endif()
  set_property(SOURCE src/sim/lane_kernel_avx2.cpp APPEND PROPERTY COMPILE_OPTIONS -mavx2 -mfma -ffp-contract=off)
  set_property(SOURCE src/sim/lane_kernel_avx512.cpp APPEND PROPERTY COMPILE_OPTIONS -mavx512f -ffp-contract=off)
  set_property(SOURCE src/sim/lanes.cpp APPEND PROPERTY COMPILE_DEFINITIONS CPMSIM_LANES_X86=1)
  # The AVX2 + FMA form of the Stribeck friction's tanh and exp (SLEEF's; friction.cpp picks it
  # at run time).
  target_sources(cpmsim_core PRIVATE src/dynamics/friction_math_fma.cpp)
  set_property(SOURCE src/dynamics/friction_math_fma.cpp APPEND PROPERTY COMPILE_OPTIONS -mavx2 -mfma -ffp-contract=off)
endif()
# SLEEF (Debian's libsleef-dev 3.5): the Stribeck friction's tanh and exp, the same bits in the
# scalar loop and in every lane width (dynamics/friction.hpp). No CMake package: its header and
# library by name; the installed package's core finds it again (cmake/cpmsimConfig.cmake.in).
find_path(CPMSIM_SLEEF_INCLUDE_DIR sleef.h)
find_library(CPMSIM_SLEEF_LIBRARY sleef)
if(NOT CPMSIM_SLEEF_INCLUDE_DIR OR NOT CPMSIM_SLEEF_LIBRARY)
  message(FATAL_ERROR "SLEEF not found (apt-get install libsleef-dev): the friction models need it")
endif()
if(NOT CPMSIM_SLEEF_INCLUDE_DIR IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
  target_include_directories(cpmsim_core PRIVATE ${CPMSIM_SLEEF_INCLUDE_DIR})
endif()
# By name in the installed package (-lsleef, from the system's library folders).
target_link_libraries(cpmsim_core PRIVATE $<BUILD_INTERFACE:${CPMSIM_SLEEF_LIBRARY}>
                                          $<INSTALL_INTERFACE:sleef>)
# The one place the version is written: project() above.
set_property(SOURCE src/version.cpp APPEND PROPERTY COMPILE_DEFINITIONS CPMSIM_VERSION="${PROJECT_VERSION}")
set_target_properties(cpmsim_core PROPERTIES EXPORT_NAME core)
target_include_directories(cpmsim_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cpmsim_core PUBLIC Eigen3::Eigen PRIVATE ${CPMSIM_FMT_HEADER_ONLY})

add_library(cpmsim
  src/plant/plant.cpp
  src/analysis/stability.cpp
  src/study/batch.cpp
  src/study/progress.cpp
  src/study/feasibility.cpp
  src/study/workspace.cpp
  src/study/design.cpp
  src/study/design_journal.cpp
  src/study/retime.cpp
  src/study/size.cpp
  src/study/stability.cpp
  src/study/health.cpp
  src/study/paper.cpp
  src/study/tuning.cpp
  src/study/warnings.cpp
  src/io/uncertainty.cpp
  src/study/study.cpp
  src/study/journal.cpp
  src/study/compare.cpp
  src/identification/identify.cpp
  src/study/excitation.cpp
  src/study/anfis_training.cpp
  src/control/anfis_model.cpp
  src/io/json.cpp
  src/output/documents.cpp
  src/io/overrides.cpp
  src/io/paper.cpp
  src/io/output.cpp
  src/output/report.cpp
  src/io/scenario.cpp
  src/io/scenario_keys.cpp)
add_library(cpmsim::cpmsim ALIAS cpmsim)
target_link_libraries(cpmsim
  PUBLIC cpmsim::core nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt tomlplusplus::tomlplusplus NLopt::nlopt Pagmo::pagmo Threads::Threads)
if(CPMSIM_WITH_MUJOCO)
  if(NOT mujoco_FOUND)
    message(FATAL_ERROR "CPMSIM_WITH_MUJOCO=ON but MuJoCo was not found (apt-get install libmujoco-dev)")
  endif()
  add_library(cpmsim_mujoco src/plant/mujoco_plant.cpp)
  add_library(cpmsim::mujoco ALIAS cpmsim_mujoco)
  set_target_properties(cpmsim_mujoco PROPERTIES EXPORT_NAME mujoco)
  target_link_libraries(cpmsim_mujoco
    PUBLIC cpmsim::core
    PRIVATE ${CPMSIM_FMT_HEADER_ONLY} mujoco::mujoco Threads::Threads)
  target_compile_definitions(cpmsim_mujoco PUBLIC CPMSIM_WITH_MUJOCO=1)
  # The validation compares against the studies' runs, so it is part of the whole library.
  target_sources(cpmsim PRIVATE src/validation/mujoco_validation.cpp)
  target_link_libraries(cpmsim PUBLIC cpmsim::mujoco)
  list(APPEND CPMSIM_LIBRARIES cpmsim_mujoco)
endif()
# The library never reads errno, so sqrt compiles to one instruction without a check for a
# negative argument (the hot path checks its arguments itself).
set(CPMSIM_HOT_PATH_FLAGS -fno-math-errno)
foreach(lib IN LISTS CPMSIM_LIBRARIES)
  target_compile_features(${lib} PUBLIC cxx_std_17)
  target_compile_options(${lib} PRIVATE -Wall -Wextra -Wpedantic ${CPMSIM_HOT_PATH_FLAGS})
  target_compile_definitions(${lib} PRIVATE ${CPMSIM_INSTRUMENTED_LIBRARY_DEFINITIONS})
  set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()
# The libraries compile as unity sources (CMake's UNITY_BUILD: 8 files a source), since most of a
# file's compile time is the headers its neighbours include too (Eigen, nlohmann-json, fmt,
# toml++): 8 study files took 9.5 s as one source against 37 s one by one. CMake leaves out of
# them the files with options of their own (the lane kernels, lanes.cpp, version.cpp), and the
# files may not define the same names in their anonymous namespaces. The floating-point results
# are the same bits either way (the golden test holds them): the flags allow no contraction
# into FMA and no reassociation, so which functions are inlined cannot change a rounding.
option(CPMSIM_UNITY_BUILD "Compile the libraries as unity sources (faster; same code)" ON)
# The fuzzer's coverage (CPMSIM_BUILD_FUZZERS): on the files a scenario's reading reaches (the
# reader, its overrides and [uncertainty], and the checks it calls in the model, trajectory,
# kinematics, laws and plant parts), not on the studies, the analysis, identification, the
# outputs or the loop, which the fuzzer never runs: coverage makes a file a quarter slower to
# compile, and the tests sharing the tree run those files (scripts/sanitize.sh).
set(CPMSIM_FUZZED_SOURCES
    src/numeric.cpp src/model/model.cpp src/trajectory/trajectory.cpp
    src/kinematics/kinematics.cpp src/dynamics/friction.cpp src/control/controller.cpp
    src/control/adaptive.cpp src/control/sliding_mode.cpp src/control/anfis.cpp
    src/control/anfis_model.cpp src/plant/actuators.cpp src/plant/sensors.cpp
    src/plant/plant.cpp src/io/scenario.cpp src/io/scenario_keys.cpp src/io/overrides.cpp
    src/io/uncertainty.cpp src/io/paper.cpp src/io/json.cpp)
# cpmsim_unity_groups(TARGET PREFIX FILE...): FILE... of TARGET into unity sources of up to 8,
# named unity_PREFIX<n>_cxx.cxx (CMake's UNITY_BUILD_MODE GROUP).
function(cpmsim_unity_groups target prefix)
  set(n 0)
  set(i 0)
  foreach(f IN LISTS ARGN)
    set_property(SOURCE ${f} PROPERTY UNITY_GROUP "${prefix}${n}")
    math(EXPR i "${i} + 1")
    if(i EQUAL 8)
      set(i 0)
      math(EXPR n "${n} + 1")
    endif()
  endforeach()
endfunction()
if(CPMSIM_FUZZ_COVERAGE_FLAGS)
  # A source's coverage comes from the flags of the source the compiler is given, and a unity
  # source holds several files: the fuzzed files get unity sources of their own (unity_fuzzed_*),
  # and the coverage, given to the whole libraries, is allowed in those only (clang's
  # -fsanitize-coverage-allowlist matches the compiled source's name).
  set(allowlist "${PROJECT_BINARY_DIR}/fuzz-coverage-allowlist.txt")
  if(CPMSIM_UNITY_BUILD)
    file(WRITE "${allowlist}" "src:*/unity_fuzzed_*_cxx.cxx\nfun:*\n")
  else()
    set(patterns "")
    foreach(f IN LISTS CPMSIM_FUZZED_SOURCES)
      string(APPEND patterns "src:*/${f}\n")
    endforeach()
    file(WRITE "${allowlist}" "${patterns}fun:*\n")
  endif()
  foreach(lib IN LISTS CPMSIM_LIBRARIES)
    target_compile_options(${lib} PRIVATE ${CPMSIM_FUZZ_COVERAGE_FLAGS}
                                          -fsanitize-coverage-allowlist=${allowlist})
  endforeach()
endif()
if(CPMSIM_UNITY_BUILD)
  foreach(lib IN LISTS CPMSIM_LIBRARIES)
    set_target_properties(${lib} PROPERTIES UNITY_BUILD ON)
    if(CPMSIM_FUZZ_COVERAGE_FLAGS)
      get_target_property(sources ${lib} SOURCES)
      set(fuzzed)
      set(rest)
      foreach(f IN LISTS sources)
        get_source_file_property(own_options ${f} COMPILE_OPTIONS)
        get_source_file_property(own_definitions ${f} COMPILE_DEFINITIONS)
        if(f IN_LIST CPMSIM_FUZZED_SOURCES)
          list(APPEND fuzzed ${f})
        elseif(NOT own_options AND NOT own_definitions AND f MATCHES "[.]cpp$")
          list(APPEND rest ${f})
        endif()
      endforeach()
      set_target_properties(${lib} PROPERTIES UNITY_BUILD_MODE GROUP)
      cpmsim_unity_groups(${lib} fuzzed_${lib}_ ${fuzzed})
      cpmsim_unity_groups(${lib} ${lib}_ ${rest})
    endif()
  endforeach()
endif()
include(cmake/report.cmake)

if(CPMSIM_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  add_executable(cpmsim_cli app/main.cpp app/commands.cpp app/study_commands.cpp
                            app/mujoco_commands.cpp app/sweep_commands.cpp app/mpi_study.cpp
                            app/identify_commands.cpp app/compare_commands.cpp
                            app/anfis_commands.cpp app/provenance.cpp)
  target_link_libraries(cpmsim_cli PRIVATE cpmsim::cpmsim CLI11::CLI11 fmt::fmt)
  # MPI (Debian: openmpi-bin, libopenmpi-dev) for `mpirun -np N cpmsim sweep|montecarlo`; only
  # the CLI links it (app/mpi_study.cpp), the library stays free of it.
  find_package(MPI COMPONENTS CXX QUIET)
  option(CPMSIM_WITH_MPI "Distribute sweep and montecarlo over MPI ranks (default: ON when MPI is found)"
         ${MPI_CXX_FOUND})
  message(STATUS "cpmsim: CPMSIM_WITH_MPI=${CPMSIM_WITH_MPI}")
  if(CPMSIM_WITH_MPI)
    if(NOT MPI_CXX_FOUND)
      message(FATAL_ERROR "CPMSIM_WITH_MPI=ON but MPI was not found (apt-get install libopenmpi-dev openmpi-bin)")
    endif()
    # mpirun (Debian: openmpi-bin) runs the tool on ranks, in the MPI test too (test/cli/mpi_cli_test.sh).
    if(NOT MPIEXEC_EXECUTABLE)
      message(FATAL_ERROR "CPMSIM_WITH_MPI=ON but mpirun was not found (apt-get install openmpi-bin)")
    endif()
    target_link_libraries(cpmsim_cli PRIVATE MPI::MPI_CXX)
    target_compile_definitions(cpmsim_cli PRIVATE CPMSIM_WITH_MPI=1)
  endif()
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

# Installation as a CMake package with one component per library (cmake/cpmsimConfig.cmake.in):
# find_package(cpmsim) gives all of them, find_package(cpmsim COMPONENTS core) cpmsim::core
# alone and looks for nothing but Eigen. Each library has its own export file, so that a
# component's file names only the targets its own dependencies define.
include(CMakePackageConfigHelpers)
set(CPMSIM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/cpmsim)
function(cpmsim_install_library target export)
  install(TARGETS ${target} EXPORT ${export}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT ${export} NAMESPACE cpmsim:: FILE ${export}.cmake DESTINATION ${CPMSIM_CMAKE_DIR})
endfunction()
cpmsim_install_library(cpmsim_core cpmsimCoreTargets)
if(CPMSIM_WITH_MUJOCO)
  cpmsim_install_library(cpmsim_mujoco cpmsimMujocoTargets)
endif()
cpmsim_install_library(cpmsim cpmsimTargets)
install(DIRECTORY include/cpmsim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
configure_package_config_file(cmake/cpmsimConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/cpmsimConfig.cmake
  INSTALL_DESTINATION ${CPMSIM_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cpmsimConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cpmsimConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/cpmsimConfigVersion.cmake
        DESTINATION ${CPMSIM_CMAKE_DIR})

if(CPMSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()

# After the tests: bench/ adds a test of its tools.
if(CPMSIM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The Python bindings (option CPMSIM_WITH_PYTHON, defined there), after the tests: they add theirs.
add_subdirectory(python)

# The README's counted figures (test counts, seeds, cases) against scripts/readme_figures.py, in
# the configuration that scripts/test.sh builds and the README describes (the counts depend on it).
if(CPMSIM_BUILD_TESTS AND TARGET cpmsim_cli AND NOT CPMSIM_SANITIZE AND NOT CPMSIM_BUILD_FUZZERS
   AND CMAKE_BUILD_TYPE STREQUAL "Release" AND CPMSIM_WITH_MUJOCO AND CPMSIM_WITH_PYTHON
   AND CPMSIM_WITH_MPI AND CPMSIM_BUILD_BENCHMARKS)
  add_test(NAME readme_figures
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/readme_figures.py --check
                   --build ${PROJECT_BINARY_DIR})
  set_tests_properties(readme_figures PROPERTIES LABELS docs)
  # docs/cli.md, the command-line reference, against the tool's --help (scripts/cli_reference.py).
  add_test(NAME cli_reference
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/cli_reference.py --check
                   --cli $<TARGET_FILE:cpmsim_cli>)
  set_tests_properties(cli_reference PROPERTIES LABELS docs)
  # docs/scenario.md's key tables against the reader's own (scripts/scenario_reference.py).
  add_test(NAME scenario_reference
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/scenario_reference.py --check
                   --cli $<TARGET_FILE:cpmsim_cli>)
  set_tests_properties(scenario_reference PROPERTIES LABELS docs)
endif()

if(CPMSIM_SANITIZE)
  # An instrumented library needs the sanitizer runtimes wherever it is linked, installed too.
  foreach(lib IN LISTS CPMSIM_LIBRARIES)
    target_link_options(${lib} INTERFACE ${CPMSIM_SANITIZER_FLAGS})
  endforeach()
endif()

if(CPMSIM_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
